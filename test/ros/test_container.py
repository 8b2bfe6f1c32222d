"""node_container: nodes loaded by name, each with its own ROS arguments, in one process.

The command line is split without ROS; two controllers in one container keep their own
names, namespaces and parameters, answer on their own topics, and stop together on a signal
with exit code 0; a bad parameter of one of them ends the start with code 2, naming it. That
a composed lockstep run gives the ticks of two processes is test_experiments_nodes' (fig2).
"""

import signal

import pytest
from ros_probe import CONFIG, good_state, Probe

from shape_compliance.ros_common import graph
from shape_compliance.ros_common.resources import config_dir
from shape_compliance.experiments.launch import entry_command, executable, ProcessGroup
from shape_compliance.ros_common.container import load_class, parse_command_line

CONTROLLER = graph.COMPONENTS['controller']


def test_the_command_line_is_split_into_each_nodes_arguments():
    own, nodes = parse_command_line(
        ['--ros-args', '--log-level', 'warn', '--node', 'a.b:C', '--ros-args', '-p', 'x:=1',
         '--node', 'd:E'])
    assert own == ['--ros-args', '--log-level', 'warn']
    assert nodes == [('a.b:C', ['--ros-args', '-p', 'x:=1']), ('d:E', [])]
    for bad, match in ((['--node'], 'needs MODULE:CLASS'), (['--node', 'a.b'], 'MODULE:CLASS'),
                       (['--node', ':C'], 'MODULE:CLASS'), (['-p', 'x'], 'no node')):
        with pytest.raises(ValueError, match=match):
            parse_command_line(bad)


def test_only_node_classes_are_loaded():
    assert load_class(CONTROLLER).__name__ == 'ControllerNode'
    with pytest.raises(ValueError, match='no Node class'):
        load_class('shape_compliance.ros_common.graph:NodeEntry')
    with pytest.raises(ValueError, match='cannot load'):
        load_class('shape_compliance.no_such_module:X')


def test_a_container_entry_runs_each_node_with_its_own_arguments():
    entries = graph.simulation_graph(lockstep=True, namespace='robot1', composed=True)
    assert [e.key for e in entries] == [graph.COMPOSED]
    command = entry_command(entries[0], config_dir())
    assert command[0] == executable(graph.CONTAINER)
    starts = [i for i, arg in enumerate(command) if arg == '--node']
    assert [command[i + 1] for i in starts] == [CONTROLLER, graph.COMPONENTS['sim_bridge']]
    controller, bridge = command[starts[0]:starts[1]], command[starts[1]:]
    assert '__node:=shape_controller' in controller and '__ns:=/robot1' in controller
    assert 'trigger:=feedback' in controller and 'mode:=lockstep' not in controller
    assert '__node:=sim_bridge' in bridge and 'mode:=lockstep' in bridge
    # Each node's own shipped file, as it is (keyed /**, it reaches a namespaced node).
    files = [command[i + 1] for i, arg in enumerate(command) if arg == '--params-file']
    assert files == [str(config_dir() / 'controllers/fig2_whole_body.yaml'),
                     str(config_dir() / 'bridge/sim_snake.yaml')]
    assert files[0] in controller and files[1] in bridge
    with pytest.raises(ValueError, match='a container holds only'):
        graph.compose(graph.simulation_graph(record=True)[:1])


def test_composition_is_an_option_of_nodes_mode():
    from shape_compliance.experiments.runner import main
    with pytest.raises(SystemExit) as refused:
        main(['fig2', '--composed'])      # fast mode has no nodes to compose
    assert refused.value.code == 2


def _container(*nodes):
    command = [executable(graph.CONTAINER)]
    for name, args in nodes:
        command += ['--node', CONTROLLER, '--ros-args', '-r', f'__node:={name}', *args]
    return command


def test_two_nodes_in_one_process_keep_their_own_arguments_and_stop_together(ros_env,
                                                                             tmp_path):
    with ProcessGroup(ros_env, tmp_path) as group:
        group.start('container', _container(
            ('shape_controller', ['--params-file', CONFIG, '-p', 'rate:=200.0']),
            ('other', ['-r', '__ns:=/two', '--params-file', CONFIG, '-p', 'rate:=100.0',
                       '-r', 'joint_states:=/nowhere'])))
        probe = Probe()
        try:
            # The first one takes /joint_states and answers on its own topics.
            assert probe.wait_for(lambda: len(probe.commands) > 5, 60.0,
                                  lambda: probe.joints.publish(good_state())), \
                group.log('container')
        finally:
            probe.close()
        log = group.log('container')
        lines = {line.split(']: ')[0].rsplit('[', 1)[-1]: line for line in log.splitlines()
                 if 'serpenoid shape controller' in line}
        assert '200 Hz' in lines['shape_controller'] and '100 Hz' in lines['two.other'], log
        proc = group.procs['container']
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=60.0) == 0, group.log('container')


def test_a_bad_parameter_of_one_node_stops_the_start_naming_it(ros_env, tmp_path):
    with ProcessGroup(ros_env, tmp_path) as group:
        group.start('container', _container(
            ('shape_controller', ['--params-file', CONFIG]),
            ('other', ['-p', 'shape_family:=nonsense'])))
        assert group.wait('container', 60.0) == 2
        log = group.log('container')
        assert "parameter 'shape_family'" in log and 'Traceback' not in log
