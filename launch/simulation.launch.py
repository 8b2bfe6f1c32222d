"""Simulation: PyBullet bridge and shape controller, optionally recorder and gait planner.

    ros2 launch shape_compliance simulation.launch.py robot:=hexapod record:=true

Arguments and nodes come from shape_compliance.ros_common.graph (simulation_graph), the same
description the venv's process launcher runs: ``ros2 launch --show-args`` lists them.
"""

from shape_compliance.ros_common.graph import SIMULATION_ARGUMENTS, simulation_graph
from shape_compliance.ros_common.launch_actions import generate


def generate_launch_description():
    """Return the simulation's launch description."""
    return generate(SIMULATION_ARGUMENTS, simulation_graph)
