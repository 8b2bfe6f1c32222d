"""A real robot: the shape controller, and robot_state_publisher when a description is given.

    ros2 launch shape_compliance robot.launch.py controller_config:=/path/my_robot.yaml \
        joint_states:=/my_robot/joint_states commands:=/forward_position_controller/commands

With ``ros2_control:=true`` it also starts ros2_control_node with the controllers file of
config/ros2_control/ and spawns joint_state_broadcaster and forward_position_controller (see
the README's ros2_control recipe). Arguments and nodes come from shape_compliance.ros_common.graph
(robot_graph): ``ros2 launch --show-args`` lists them.
"""

from shape_compliance.ros_common.graph import ROBOT_ARGUMENTS, robot_graph
from shape_compliance.ros_common.launch_actions import generate


def generate_launch_description():
    """Return the real robot's launch description."""
    return generate(ROBOT_ARGUMENTS, robot_graph)
