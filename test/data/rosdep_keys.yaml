# The rosdep keys that shape_compliance and shape_compliance_msgs depend on, as rosdep
# resolves them for ROS 2 Jazzy: a snapshot of github.com/ros/rosdistro at commit
# 8468e88ccd523427f9131e39d2af0938f1c298b2 (2026-08-22). ROS packages are keys through
# jazzy/distribution.yaml (the repository that releases each, its version there); the others
# are entries of rosdep/python.yaml (what each installs on Ubuntu). test/system/test_packaging.py
# checks every <depend> of both packages against this file.
rosdistro: ros/rosdistro@8468e88ccd523427f9131e39d2af0938f1c298b2
ros_packages:    # jazzy/distribution.yaml: package -> release repository and version
  ament_cmake: {repository: ament_cmake, version: 2.5.6-2}
  ament_flake8: {repository: ament_lint, version: 0.17.5-1}
  ament_index_python: {repository: ament_index, version: 1.8.4-1}
  ament_pep257: {repository: ament_lint, version: 0.17.5-1}
  builtin_interfaces: {repository: rcl_interfaces, version: 2.0.4-1}
  diagnostic_msgs: {repository: common_interfaces, version: 5.3.8-1}
  geometry_msgs: {repository: common_interfaces, version: 5.3.8-1}
  launch: {repository: launch, version: 3.4.11-1}
  launch_ros: {repository: launch_ros, version: 0.26.12-1}
  lifecycle_msgs: {repository: rcl_interfaces, version: 2.0.4-1}
  rcl_interfaces: {repository: rcl_interfaces, version: 2.0.4-1}
  rclpy: {repository: rclpy, version: 7.1.11-1}
  robot_state_publisher: {repository: robot_state_publisher, version: 3.3.4-1}
  rosgraph_msgs: {repository: rcl_interfaces, version: 2.0.4-1}
  rosidl_default_generators: {repository: rosidl_defaults, version: 1.6.1-1}
  rosidl_default_runtime: {repository: rosidl_defaults, version: 1.6.1-1}
  rosidl_runtime_py: {repository: rosidl_runtime_py, version: 0.13.2-1}
  sensor_msgs: {repository: common_interfaces, version: 5.3.8-1}
  std_msgs: {repository: common_interfaces, version: 5.3.8-1}
  tf2_msgs: {repository: geometry2, version: 0.36.22-1}
  visualization_msgs: {repository: common_interfaces, version: 5.3.8-1}
system_keys:     # rosdep/python.yaml: key -> what it installs on Ubuntu
  mcap-ros2-support: {ubuntu: {pip: [mcap-ros2-support]}}
  python3-hypothesis: {ubuntu: {apt: [python3-hypothesis]}}
  python3-matplotlib: {ubuntu: {apt: [python3-matplotlib]}}
  python3-numpy: {ubuntu: {apt: [python3-numpy]}}
  python3-pybullet-pip: {ubuntu: {pip: [pybullet]}}
  python3-pytest: {ubuntu: {apt: [python3-pytest]}}
  python3-yaml: {ubuntu: {apt: [python3-yaml]}}
