"""The graph's nodes run as described: in a namespace, remapped, fed by a best-effort driver.

Started with the venv's process launcher from :mod:`shape_compliance.ros_common.graph` entries,
the same the launch files turn into launch_ros Nodes.
"""

import dataclasses

from rcl_interfaces.srv import GetParameters
from rclpy.parameter import parameter_value_to_python
import rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from ros_probe import good_state, SpunNode
from sensor_msgs.msg import JointState
from shape_compliance_msgs.msg import ShapeState
from std_msgs.msg import Float64MultiArray

from shape_compliance.ros_common import graph
from shape_compliance.params.configuration import SCHEMA
from shape_compliance.ros_common.resources import config_dir
from shape_compliance.experiments.launch import ProcessGroup
from shape_compliance.nodes.controller_node import ControllerNode
from shape_compliance.params.files import read_parameter_file


class Listener(SpunNode):
    """A test-side node: subscriptions on given topics, one joint-state publisher."""

    def __init__(self, topics, publish_topic=None, reliability=ReliabilityPolicy.RELIABLE):
        super().__init__('listener')
        self.got = {topic: [] for topic in topics}
        for topic, kind in topics.items():
            self.node.create_subscription(kind, topic, self.got[topic].append, 50)
        self.pub = None if publish_topic is None else self.node.create_publisher(
            JointState, publish_topic, QoSProfile(depth=10, reliability=reliability))

    def wait_for(self, predicate, timeout, publish=False):
        """:meth:`SpunNode.wait_for`; `publish` sends a good joint state every spin."""
        send = (lambda: self.pub.publish(good_state())) if publish else None
        return super().wait_for(predicate, timeout, send)


def test_the_simulation_runs_in_a_namespace_with_its_files(ros_env, tmp_path):
    entries = graph.simulation_graph(robot='hexapod', namespace='robot1')
    topics = {'/robot1/shape_controller/shape_state': ShapeState,
              '/robot1/shape_controller/joint_commands': JointState,
              '/robot1/joint_states': JointState, '/joint_states': JointState}
    listener = Listener(topics)
    try:
        with ProcessGroup(ros_env, tmp_path) as group:
            for entry in entries:
                if entry.key == 'sim_bridge':
                    entry = dataclasses.replace(entry, parameters={'duration': 30.0})
                group.start_entry(entry)
            got = listener.got
            # The bridge's joint states too: the controller runs on its timer without them,
            # and the bridge (loadURDF) can still be starting when the controller's flow.
            ok = listener.wait_for(lambda: len(got['/robot1/shape_controller/shape_state']) > 5
                                   and len(got['/robot1/shape_controller/joint_commands']) > 5
                                   and len(got['/robot1/joint_states']) > 0, 60.0)
            logs = {k: group.log(k)[-1500:] for k in group.procs}
        assert ok, logs
        # The controller's file section reached the namespaced node: the hexapod's family.
        assert got['/robot1/shape_controller/shape_state'][-1].shape_family == 'hexapod_legs'
        assert list(got['/robot1/joint_states'][-1].name[:2]) == ['leg1_yaw', 'leg1_pitch1']
        assert got['/joint_states'] == [], 'a topic left the namespace'
    finally:
        listener.close()


def test_a_shipped_file_reaches_the_controller_under_a_pushed_namespace(ros_env, tmp_path):
    # A parent launch file's PushRosNamespace gives the node a namespace that this package's
    # arguments know nothing of; the shipped file is passed as it is, and must still count.
    entry = dataclasses.replace(graph.robot_graph('fig9_hexapod')[0], namespace='fleet/robot7')
    shipped = read_parameter_file(config_dir() / 'controllers/fig9_hexapod.yaml')
    names = ['shape_family', 'joint_names']
    for name in names:
        assert shipped[name] != SCHEMA.spec(name).default, name
    probe = SpunNode('parameter_probe')
    client = probe.node.create_client(GetParameters,
                                      '/fleet/robot7/shape_controller/get_parameters')
    try:
        with ProcessGroup(ros_env, tmp_path) as group:
            group.start_entry(entry)
            assert probe.wait_for(lambda: client.service_is_ready(), 60.0), \
                group.log('controller')
            answer = probe.call(client, GetParameters.Request(names=names), repeatable=True)
        got = [parameter_value_to_python(v) for v in answer.values]
        assert got == [shipped[name] for name in names]
    finally:
        probe.close()


def _controller_qos(*ros_args):
    """{topic: QoS} of an in-process controller's publishers and subscriptions."""
    rclpy.init()    # the node's default context; the test's domain is in the environment
    try:
        node = ControllerNode(cli_args=['--ros-args', '--params-file',
                                        str(config_dir() / 'controllers' /
                                            'fig2_whole_body.yaml'), *ros_args])
        try:
            return {e.topic_name: e.qos_profile for e in [*node.publishers, *node.subscriptions]}
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown()


def test_joint_states_are_sensor_data_and_commands_keep_a_short_history(ros_env):
    qos = _controller_qos()
    states = qos['/joint_states']
    assert states.reliability == ReliabilityPolicy.BEST_EFFORT
    assert states.durability == DurabilityPolicy.VOLATILE
    assert states.depth == SCHEMA.spec('input_queue_depth').default
    for topic in ('/shape_controller/joint_commands', '/shape_controller/commands'):
        assert qos[topic].reliability == ReliabilityPolicy.RELIABLE, topic
        assert qos[topic].depth == SCHEMA.spec('command_history_depth').default == 1, topic
    recorded = _controller_qos('-p', 'joint_states_qos:=reliable',
                               '-p', f'command_history_depth:={graph.RECORDED_COMMAND_HISTORY}')
    assert recorded['/joint_states'].reliability == ReliabilityPolicy.RELIABLE
    assert recorded['/shape_controller/joint_commands'].depth == graph.RECORDED_COMMAND_HISTORY


def _controller(driver, **parameters):
    entry = graph.robot_graph('fig2_whole_body', joint_states=driver,
                              commands='/fpc/commands')[0]
    return dataclasses.replace(entry, parameters=parameters)


def test_a_best_effort_driver_feeds_the_controller_unless_reliable_is_asked(ros_env, tmp_path):
    driver = '/driver/joint_states'
    listener = Listener({'/fpc/commands': Float64MultiArray}, driver,
                        ReliabilityPolicy.BEST_EFFORT)
    arrays = listener.got['/fpc/commands']
    override = {f'qos_overrides.{driver}.subscription.reliability': 'best_effort'}
    # The one that must see nothing first: a later run cannot be sure that no command of the
    # one before is still on its way.
    runs = (('reliable', {'joint_states_qos': 'reliable'}, False), ('sensor_data', {}, True),
            ('override', {'joint_states_qos': 'reliable', **override}, True))
    try:
        for name, parameters, matches in runs:
            arrays.clear()
            with ProcessGroup(ros_env, tmp_path / name) as group:
                group.start_entry(_controller(driver, **parameters))
                assert listener.wait_for(
                    lambda: listener.node.count_publishers('/fpc/commands') > 0, 60.0), \
                    group.log('controller')
                if matches:
                    # REP 2003: joint states subscribed as sensor data (best effort) by default.
                    ok = listener.wait_for(lambda: len(arrays) > 5, 60.0, publish=True)
                    assert ok, (name, group.log('controller'))
                    assert len(arrays[-1].data) == 18
                else:
                    # A reliable subscription does not match a best-effort driver.
                    listener.wait_for(lambda: False, 1.5, publish=True)
                    assert listener.pub.get_subscription_count() == 0 and arrays == [], name
            listener.wait_for(lambda: listener.node.count_publishers('/fpc/commands') == 0,
                              60.0)
    finally:
        listener.close()
