# ros2_control controllers for the SEA hexapod (Snake Monster), driven by the shape controller:
# joint_state_broadcaster publishes /joint_states (position, velocity and, where the
# <ros2_control> block declares an effort state interface, effort) from the hardware
# interface; forward_position_controller takes the shape controller's ~/commands
# (std_msgs/Float64MultiArray, one position per joint in joint_names order) on
# forward_position_controller/commands (relative: a namespace moves it, and the '/**/'
# sections follow the nodes into it). The joints are the controller's joint_names in
# config/controllers/fig9_hexapod.yaml, in that order, and the simulator's (test/system/test_ros2_control_config.py).
#
#   ros2 launch shape_compliance robot.launch.py controller_config:=fig9_hexapod \
#       description:=my_hexapod.urdf ros2_control:=true robot:=hexapod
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
      - leg1_yaw
      - leg1_pitch1
      - leg1_pitch2
      - leg2_yaw
      - leg2_pitch1
      - leg2_pitch2
      - leg3_yaw
      - leg3_pitch1
      - leg3_pitch2
      - leg4_yaw
      - leg4_pitch1
      - leg4_pitch2
      - leg5_yaw
      - leg5_pitch1
      - leg5_pitch2
      - leg6_yaw
      - leg6_pitch1
      - leg6_pitch2
    interface_name: position
