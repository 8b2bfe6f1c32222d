"""The one description of the node graph names only things that exist.

``launch`` is not importable in the venv, so the launch files cannot be loaded here; what they
start is :mod:`shape_compliance.ros_common.graph`'s, and that is checked: every executable of
ours is a console script of setup.py (installed where ``ros2 run`` looks, test_colcon_build), every
parameter file exists and fits its node's schema, every remapped topic is one the node uses.
The graph the experiments' nodes mode runs is the same function's (test_experiments_nodes).
"""

import ast
import itertools
from pathlib import Path
import re

import pytest
import yaml

from repo_facts import console_scripts, SCHEMAS
from shape_compliance.ros_common import graph
from shape_compliance.ros_common.resources import config_dir
from shape_compliance.experiments.launch import entry_command
from shape_compliance.nodes import controller_runtime
from shape_compliance.params.files import ALL_NODES, read_parameter_file
from shape_compliance.params.schema import flat_parameters
from sim_bridge import bridge_node

REPO = Path(__file__).resolve().parents[3]
CONFIG = REPO / 'config'
#: The names each executable's node uses for its topics (what a remapping may name).
TOPICS = {'controller': {name for _, name, _, _ in controller_runtime.TOPICS},
          'sim_bridge': {name for _, name, _, _ in bridge_node.TOPICS}}
TOPICS['controller_lifecycle'] = TOPICS['controller']


def every_graph():
    """Every graph the launch files can build, over their boolean and robot arguments."""
    plan = str(REPO / 'test' / 'data' / 'plan.yaml')
    for robot, sim_time, record, lockstep, composed in itertools.product(
            graph.ROBOTS, (True, False), (True, False), (True, False), (True, False)):
        yield (f'simulation-{robot}-{sim_time}-{record}-{lockstep}-{composed}',
               graph.simulation_graph(robot=robot, use_sim_time=sim_time, record=record,
                                      lockstep=lockstep, planner_plan=plan, bag='/tmp/bag',
                                      composed=composed))
    for robot, lifecycle, ros2_control in itertools.product(
            graph.CONTROLLERS_FILES, (True, False), (True, False)):
        controller = graph.ROBOTS[robot][1]
        yield f'robot-{robot}-{lifecycle}-{ros2_control}', graph.robot_graph(
            controller, lifecycle=lifecycle, ros2_control=ros2_control, robot=robot,
            joint_states='/driver/joint_states', joint_commands='/robot/joint_commands',
            namespace='robot1')


def flat(entries):
    """The entries, each container followed by the nodes it holds."""
    for entry in entries:
        yield entry
        yield from entry.composed


GRAPHS = dict(every_graph())
ENTRIES = [(name, e) for name, entries in GRAPHS.items() for e in entries]


@pytest.mark.parametrize('name', sorted(GRAPHS))
def test_every_executable_of_ours_is_a_console_script(name):
    scripts = console_scripts()
    for entry in flat(GRAPHS[name]):
        if entry.package == graph.PACKAGE:
            assert entry.executable in scripts, f'{entry.executable} is not in setup.py'
            assert not entry.optional
        else:
            # Another package's node is started only where that package is installed.
            assert entry.optional, f'{entry.key} of {entry.package} must be optional'


@pytest.mark.parametrize('name', sorted(GRAPHS))
def test_every_parameter_file_exists_and_fits_its_nodes_schema(name):
    for entry in flat(GRAPHS[name]):
        if entry.composed:
            assert not entry.parameter_files and not entry.parameters
            continue
        for path in entry.parameter_paths(CONFIG):
            assert Path(path).is_file(), f'{entry.key}: {path} does not exist'
            if entry.package != graph.PACKAGE:
                continue    # the controller manager's file (test_ros2_control_config)
            SCHEMAS[entry.executable].validate(flat_parameters(read_parameter_file(path)))
        if entry.package == graph.PACKAGE:
            SCHEMAS[entry.executable].validate(
                {k: v for k, v in entry.parameters.items() if k != 'use_sim_time'})


@pytest.mark.parametrize('name', sorted(GRAPHS))
def test_every_remapped_topic_is_one_the_node_uses(name):
    for entry in flat(GRAPHS[name]):
        if entry.package != graph.PACKAGE:
            continue
        for source, _ in entry.remappings:
            assert source in TOPICS[entry.executable], \
                f'{entry.key} remaps {source!r}, which it does not use'


def test_the_robot_graph_remaps_what_it_is_asked_to():
    entries = graph.robot_graph('fig2_whole_body', joint_states='/driver/joint_states',
                                ros2_control=True)
    controller = entries[0]
    assert dict(controller.remappings) == {'joint_states': '/driver/joint_states',
                                           '~/commands': graph.FORWARD_COMMANDS}
    assert [e.key for e in entries] == ['controller', 'ros2_control_node',
                                        'spawner_joint_state_broadcaster',
                                        f'spawner_{graph.FORWARD_CONTROLLER}']
    assert graph.robot_graph('fig2_whole_body')[0].remappings == ()
    with pytest.raises(ValueError, match='controller_config'):
        graph.robot_graph('')


def test_a_description_adds_robot_state_publisher(tmp_path):
    urdf = tmp_path / 'r.urdf'
    urdf.write_text('<robot name="r"><link name="base_link"/></robot>')
    entries = graph.robot_graph('fig2_whole_body', description=str(urdf))
    rsp = entries[1]
    assert rsp.package == 'robot_state_publisher' and rsp.optional
    assert rsp.parameters['robot_description'] == urdf.read_text()
    with pytest.raises(OSError):
        graph.robot_graph('fig2_whole_body', description=str(tmp_path / 'missing.urdf'))


def test_launch_arguments_are_checked():
    args = graph.parse_arguments(graph.SIMULATION_ARGUMENTS,
                                 {'robot': 'hexapod', 'record': 'True'})
    assert args['robot'] == 'hexapod' and args['record'] is True and args['lockstep'] is False
    with pytest.raises(ValueError, match="'robot' must be one of snake, hexapod"):
        graph.parse_arguments(graph.SIMULATION_ARGUMENTS, {'robot': 'worm'})
    with pytest.raises(ValueError, match="unknown launch argument 'recrod'"):
        graph.parse_arguments(graph.SIMULATION_ARGUMENTS, {'recrod': 'true'})
    with pytest.raises(ValueError, match='must be one of true, false'):
        graph.parse_arguments(graph.SIMULATION_ARGUMENTS, {'record': 'yes'})
    # Every argument of a launch file is a keyword of its graph builder.
    for specs, build in ((graph.SIMULATION_ARGUMENTS, graph.simulation_graph),
                         (graph.ROBOT_ARGUMENTS, graph.robot_graph)):
        build(**{**graph.parse_arguments(specs, {}), 'controller_config': 'fig2_whole_body'})


def test_the_command_line_says_what_the_entry_says(tmp_path):
    entry = graph.simulation_graph(record=True, bag='/tmp/b c', lockstep=True,
                                   record_topics=['/joint_states', '/clock'],
                                   control_rate=500, wait_for_topics=['/clock'])
    commands = {e.key: entry_command(e, config_dir()) for e in entry}
    recorder = commands['recorder']
    assert recorder[1:4] == ['--ros-args', '-r', '__node:=recorder']
    values = dict(a.split(':=', 1) for a in recorder if ':=' in a)
    # ROS reads a -p value as YAML: what the entry holds comes back.
    assert yaml.safe_load(values['output']) == '/tmp/b c'
    assert yaml.safe_load(values['topics']) == ['/joint_states', '/clock']
    assert yaml.safe_load(values['use_sim_time']) is True
    controller = commands['controller']
    assert controller[controller.index('--params-file') + 1] == \
        str(config_dir() / 'controllers/fig2_whole_body.yaml')
    assert 'trigger:=feedback' in controller and 'rate:=500.0' in controller
    bridge = commands['sim_bridge']
    assert 'mode:=lockstep' in bridge and 'wait_for_subscribers:=2' in bridge
    assert 'wait_for_topics:=/clock' in bridge


def test_a_namespaced_node_gets_the_shipped_file_itself():
    # The file is keyed /** (it reaches the node under any namespace): nothing is rewritten.
    entry = graph.simulation_graph(namespace='robot1')[0]
    command = entry_command(entry, config_dir())
    assert '__ns:=/robot1' in command
    assert command[command.index('--params-file') + 1] == \
        str(config_dir() / 'controllers/fig2_whole_body.yaml')
    shipped = CONFIG / 'controllers' / 'fig2_whole_body.yaml'
    assert list(yaml.safe_load(shipped.read_text())) == [ALL_NODES]


def test_composed_puts_controller_and_bridge_in_one_container_entry():
    apart = graph.simulation_graph(record=True, lockstep=True)
    together = graph.simulation_graph(record=True, lockstep=True, composed=True)
    assert [e.key for e in apart] == ['recorder', 'controller', 'sim_bridge']
    assert [e.key for e in together] == ['recorder', graph.COMPOSED]
    container = together[1]
    assert container.executable == graph.CONTAINER
    # The same nodes with the same arguments, the controller first.
    assert container.composed == tuple(apart[1:])
    assert set(graph.COMPONENTS) >= {e.executable for e in container.composed}
    args = graph.parse_arguments(graph.SIMULATION_ARGUMENTS, {'composed': 'true'})
    assert args['composed'] is True


def test_the_container_names_each_executables_node_class():
    # A container loads a node class by name: the graph's names are classes of the
    # executables' own modules (the console script's module).
    import importlib
    scripts = console_scripts()
    for exe, name in graph.COMPONENTS.items():
        module, cls = name.split(':')
        assert scripts[exe].split(':')[0] == module
        assert hasattr(importlib.import_module(module), cls)


def test_the_launch_files_build_the_graphs():
    # Where launch is not importable: each launch file hands the graph's arguments and builder
    # to launch_actions.generate, and nothing else.
    files = sorted((REPO / 'launch').glob('*.launch.py'))
    assert [f.name for f in files] == ['robot.launch.py', 'simulation.launch.py']
    for path in files:
        source = path.read_text(encoding='utf-8')
        stem = path.name.split('.')[0].upper()
        assert re.search(rf'return generate\({stem}_ARGUMENTS, {stem.lower()}_graph\)',
                         source), path
        tree = ast.parse(source)
        imported = {alias.name for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
                    for alias in node.names}
        assert imported == {f'{stem}_ARGUMENTS', f'{stem.lower()}_graph', 'generate'}
        assert all(hasattr(graph, name) for name in imported - {'generate'})
