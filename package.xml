<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>shape_compliance</name>
  <version>0.1.0</version>
  <description>
    Shape-based compliant control for articulated robots (Travers et al.): shape functions,
    shape-space admittance and DMP controllers, a PyBullet series-elastic robot bridge and
    MCAP recording.
  </description>
  <maintainer email="maintainers@shape-compliance.invalid">shape_compliance maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Every ROS package the code imports (test/test_packaging.py checks it). -->
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>rosidl_runtime_py</exec_depend>
  <exec_depend>shape_compliance_msgs</exec_depend>
  <!-- The launch files. -->
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <!-- Started by robot.launch.py given description:=. ros2_control (ros2_control:=true) is
       not a dependency: it is started only where it is installed (README recipe). -->
  <exec_depend>robot_state_publisher</exec_depend>
  <!-- rosdep keys of rosdistro's rosdep/python.yaml (test/data/rosdep_keys.yaml). The pip
       keys need PIP_BREAK_SYSTEM_PACKAGES=1 on Ubuntu 24.04 (README). mcap-ros2-support
       brings mcap; dask and distributed (experiment engine dask) and foxglove-sdk (the live
       view) have no key: pip, where they are wanted, as for mujoco (physics engine mujoco,
       requirements.txt). -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-pybullet-pip</exec_depend>
  <exec_depend>mcap-ros2-support</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
