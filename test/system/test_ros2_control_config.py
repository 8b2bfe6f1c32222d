"""The ros2_control controllers files fit the controller and the simulated robots.

forward_position_controller takes one position per joint in its ``joints`` order on
``/forward_position_controller/commands``; the shape controller publishes its ``~/commands``
in ``joint_names`` order. So the two lists must be equal, name for name and in order, and the
robot graph's ros2_control remapping must point at that controller's topic.
"""

from pathlib import Path
import re
import subprocess

import pytest
import yaml

from shape_compliance.ros_common import graph
from shape_compliance.params.configuration import SCHEMA
from shape_compliance.experiments.configs import controller_parameters
from shape_compliance.nodes.controller_runtime import TOPICS
from sim_bridge.plant.description import TOPIC_BASED_MIN_VERSION, TOPIC_BASED_PLUGIN
from sim_bridge.plant.hexapod import joint_names as hexapod_joints
from sim_bridge.plant.snake import joint_names as snake_joints

REPO = Path(__file__).resolve().parents[2]
#: A ros2_control hardware plugin's name: its package, a slash, a class ending in System.
PLUGIN_NAME = re.compile(r'\b[a-z][a-z0-9_]*/[A-Z]\w*System\b')
TEXT_SUFFIXES = ('.py', '.md', '.rst', '.yaml', '.xml', '.urdf', '.txt')
SIMULATED = {'snake': snake_joints(18), 'hexapod': hexapod_joints()}


def controller_joints(config):
    params = controller_parameters(REPO / 'config' / config)
    return list(params.get('joint_names', SCHEMA.spec('joint_names').default))


@pytest.mark.parametrize('robot', sorted(graph.CONTROLLERS_FILES))
def test_forward_controller_joints_are_the_controllers_and_the_robots(robot):
    data = yaml.safe_load((REPO / 'config' / graph.CONTROLLERS_FILES[robot]).read_text())
    # Keyed /**/<node>: the sections reach the nodes under any namespace (rclcpp matches it).
    assert sorted(data) == ['/**/controller_manager', f'/**/{graph.FORWARD_CONTROLLER}']
    manager = data['/**/controller_manager']['ros__parameters']
    assert manager['joint_state_broadcaster']['type'] == \
        'joint_state_broadcaster/JointStateBroadcaster'
    assert manager[graph.FORWARD_CONTROLLER]['type'] == \
        'forward_command_controller/ForwardCommandController'
    forward = data[f'/**/{graph.FORWARD_CONTROLLER}']['ros__parameters']
    assert forward['interface_name'] == 'position'
    joints = list(forward['joints'])
    assert joints == controller_joints(graph.ROBOTS[robot][1])
    assert joints == list(SIMULATED[robot])
    # The controller's rate: one command per controller manager update.
    rate = controller_parameters(REPO / 'config' / graph.ROBOTS[robot][1]).get(
        'rate', SCHEMA.spec('rate').default)
    assert manager['update_rate'] == rate


def test_the_remapping_reaches_the_forward_controllers_topic():
    commands = {name: kind for _, name, kind, _ in TOPICS}
    assert commands[graph.CONTROLLER_COMMANDS] == 'std_msgs/Float64MultiArray'
    # Relative: under a namespace the controller still finds the forward controller's topic.
    assert graph.FORWARD_COMMANDS == f'{graph.FORWARD_CONTROLLER}/commands'
    entry = graph.robot_graph('fig9_hexapod', ros2_control=True, robot='hexapod',
                              namespace='robot1')
    assert (graph.CONTROLLER_COMMANDS, graph.FORWARD_COMMANDS) in entry[0].remappings
    manager = entry[1]
    # The whole file, and no remapping: Jazzy's controller manager subscribes the relative
    # robot_description that robot_state_publisher publishes beside it.
    assert manager.parameter_files == (graph.CONTROLLERS_FILES['hexapod'],)
    assert manager.remappings == () and manager.namespace == 'robot1'


def test_the_recipe_names_these_files_and_topics():
    recipe = (REPO / 'docs' / 'ros2_control.md').read_text(encoding='utf-8')
    for text in ('config/ros2_control/snake_controllers.yaml', graph.FORWARD_COMMANDS,
                 'joint_state_topic_hardware_interface/JointStateTopicSystem',
                 'ros2_control:=true', '<state_interface name="effort"/>'):
        assert text in recipe, text


def test_one_hardware_plugin_name_across_code_docs_and_tests():
    listed = subprocess.run(['git', 'ls-files', '-z', '--cached', '--others',
                             '--exclude-standard'], cwd=REPO, capture_output=True, check=True)
    named = {}
    for name in filter(None, listed.stdout.decode().split('\0')):
        path = REPO / name
        if not path.is_file() or path.suffix not in TEXT_SUFFIXES:
            continue
        for found in PLUGIN_NAME.findall(path.read_text(encoding='utf-8', errors='replace')):
            named.setdefault(found, []).append(name)
    assert set(named) == {TOPIC_BASED_PLUGIN}, named
    assert TOPIC_BASED_PLUGIN == 'joint_state_topic_hardware_interface/JointStateTopicSystem'
    recipe = (REPO / 'docs' / 'ros2_control.md').read_text(encoding='utf-8')
    assert f'{TOPIC_BASED_MIN_VERSION} or later' in recipe
