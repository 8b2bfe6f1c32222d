"""The graph's nodes run as described: in a namespace, remapped, fed by a best-effort driver.

Started with the venv's process launcher from :mod:`shape_compliance.graph` entries, the same
the launch files turn into launch_ros Nodes.
"""

import dataclasses

from rcl_interfaces.srv import GetParameters
from rclpy.parameter import parameter_value_to_python
from rclpy.qos import QoSProfile, ReliabilityPolicy
from ros_probe import good_state, SpunNode
from sensor_msgs.msg import JointState
from shape_compliance_msgs.msg import ShapeState
from std_msgs.msg import Float64MultiArray

from shape_compliance import graph
from shape_compliance.configuration import SCHEMA
from shape_compliance.experiments.configs import config_dir
from shape_compliance.experiments.launch import ProcessGroup
from shape_compliance.parameter_files import read_parameter_file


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
    shipped = read_parameter_file(config_dir() / 'fig9_hexapod.yaml')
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
            future = client.call_async(GetParameters.Request(names=names))
            assert probe.wait_for(future.done, 30.0), group.log('controller')
        got = [parameter_value_to_python(v) for v in future.result().values]
        assert got == [shipped[name] for name in names]
    finally:
        probe.close()


def _controller(driver, qos_override):
    entry = graph.robot_graph('fig2_whole_body', joint_states=driver,
                              commands='/fpc/commands')[0]
    if qos_override:
        entry = dataclasses.replace(entry, parameters={
            f'qos_overrides.{driver}.subscription.reliability': 'best_effort'})
    return entry


def test_a_best_effort_driver_feeds_the_controller_through_a_qos_override(ros_env, tmp_path):
    driver = '/driver/joint_states'
    listener = Listener({'/fpc/commands': Float64MultiArray}, driver,
                        ReliabilityPolicy.BEST_EFFORT)
    arrays = listener.got['/fpc/commands']
    try:
        # Without the override the reliable subscription does not match the driver.
        with ProcessGroup(ros_env, tmp_path / 'plain') as group:
            group.start_entry(_controller(driver, False))
            assert listener.wait_for(
                lambda: listener.node.count_publishers('/fpc/commands') > 0, 30.0), \
                group.log('controller')
            listener.wait_for(lambda: False, 1.5, publish=True)
            assert listener.pub.get_subscription_count() == 0 and arrays == []
        listener.wait_for(lambda: listener.node.count_publishers('/fpc/commands') == 0, 10.0)
        with ProcessGroup(ros_env, tmp_path / 'override') as group:
            group.start_entry(_controller(driver, True))
            ok = listener.wait_for(lambda: len(arrays) > 5, 30.0, publish=True)
            assert ok, group.log('controller')
        assert len(arrays[-1].data) == 18
    finally:
        listener.close()
