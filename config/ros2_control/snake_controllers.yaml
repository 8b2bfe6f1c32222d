# ros2_control controllers for the 18-module SEA snake, driven by the shape controller:
# joint_state_broadcaster publishes /joint_states (position, velocity and, where the
# <ros2_control> block declares an effort state interface, effort) from the hardware
# interface; forward_position_controller takes the shape controller's ~/commands
# (std_msgs/Float64MultiArray, one position per joint in joint_names order) on
# forward_position_controller/commands (relative: a namespace moves it, and the '/**/'
# sections follow the nodes into it). The joints are the controller's joint_names in
# config/controllers/fig2_whole_body.yaml, in that order, and the simulator's
# (test/system/test_ros2_control_config.py).
#
#   ros2 launch shape_compliance robot.launch.py controller_config:=fig2_whole_body \
#       description:=my_snake.urdf ros2_control:=true robot:=snake
/**/controller_manager:
  ros__parameters:
    update_rate: 200  # Hz, the shape controller's rate

    joint_state_broadcaster:
      type: joint_state_broadcaster/JointStateBroadcaster

    forward_position_controller:
      type: forward_command_controller/ForwardCommandController

/**/forward_position_controller:
  ros__parameters:
    joints:
      - joint_01
      - joint_02
      - joint_03
      - joint_04
      - joint_05
      - joint_06
      - joint_07
      - joint_08
      - joint_09
      - joint_10
      - joint_11
      - joint_12
      - joint_13
      - joint_14
      - joint_15
      - joint_16
      - joint_17
      - joint_18
    interface_name: position
