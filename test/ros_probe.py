"""A test-side rclpy node that feeds the controller and records what it publishes."""

import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.node import Node
from sensor_msgs.msg import JointState
from shape_compliance_msgs.msg import GaitGoal, GaitGoalStatus, ShapeState
from std_msgs.msg import Float64MultiArray

NAMES = [f'joint_{i:02d}' for i in range(1, 19)]
CONFIG = 'config/controllers/fig2_whole_body.yaml'
PUBLISH_PERIOD = 0.005   # s between calls of a wait's publish: a 200 Hz driver
RESEND_AFTER = 5.0   # s without an answer before a repeatable request is sent again


class SpunNode:
    """A test-side node in a context of its own, spun by hand in the test's thread."""

    def __init__(self, name):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = Node(name, context=self.context)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin(self, seconds, publish=None):
        """Spin for `seconds`, calling `publish` every PUBLISH_PERIOD."""
        end = time.monotonic() + seconds
        self.wait_for(lambda: time.monotonic() >= end, seconds + 1.0, publish)

    def wait_for(self, predicate, timeout, publish=None):
        """Spin until `predicate` holds or `timeout` seconds pass, calling `publish` at a
        driver's pace (every PUBLISH_PERIOD): a loop that published on every turn would
        flood the node under test as fast as this process runs, and on a loaded machine
        starve its control loop, which is not what a test is about."""
        end = time.monotonic() + timeout
        due = 0.0
        while time.monotonic() < end and not predicate():
            if publish is not None and time.monotonic() >= due:
                due = time.monotonic() + PUBLISH_PERIOD
                publish()
            self.executor.spin_once(timeout_sec=0.005)
        return predicate()

    def call(self, client, request, timeout=60.0, repeatable=False):
        """A service's answer to `request`, within `timeout` seconds.

        A server may drop its answer to a client whose response reader it has not discovered
        yet (the client has already seen the server: wait_for_service is one-sided), which a
        loaded machine makes likely on a node's first call. A `repeatable` request (one that
        reads, or sets what it set before) is then sent again every few seconds.
        """
        end = time.monotonic() + timeout
        assert client.wait_for_service(timeout_sec=timeout), 'service not available'
        while True:
            future = client.call_async(request)
            attempt = min(end, time.monotonic() + (RESEND_AFTER if repeatable else timeout))
            while time.monotonic() < attempt and not future.done():
                self.executor.spin_once(timeout_sec=0.005)
            if future.done():
                return future.result()
            client.remove_pending_request(future)
            assert time.monotonic() < end, f'no answer from {client.srv_name} in {timeout} s'

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


class Probe(SpunNode):
    """A test-side node that feeds the controller and records what it says."""

    def __init__(self):
        super().__init__('probe')
        self.commands, self.arrays, self.states, self.status = [], [], [], []
        #: How many command publishers and joint-state subscribers were ever matched: a
        #: started controller's messages reach the probe only once both have grown.
        self.matched = {'commands': 0, 'joint_states': 0}
        n = self.node
        n.create_subscription(
            JointState, '/shape_controller/joint_commands', self.commands.append, 100,
            event_callbacks=SubscriptionEventCallbacks(matched=self._counter('commands')))
        n.create_subscription(Float64MultiArray, '/shape_controller/commands',
                              self.arrays.append, 100)
        n.create_subscription(ShapeState, '/shape_controller/shape_state', self.states.append, 100)
        n.create_subscription(GaitGoalStatus, '/shape_controller/gait_goal_status',
                              self.status.append, 10)
        self.diagnostics = []
        n.create_subscription(DiagnosticArray, '/diagnostics', self.diagnostics.append, 10)
        self.joints = n.create_publisher(
            JointState, '/joint_states', 100,
            event_callbacks=PublisherEventCallbacks(matched=self._counter('joint_states')))
        self.goals = n.create_publisher(GaitGoal, '/shape_controller/gait_goal', 10)

    def _counter(self, key):
        def count(info):
            self.matched[key] = info.total_count
        return count


def diagnostic_values(array):
    """The key-value pairs of the first status of a DiagnosticArray."""
    return {kv.key: kv.value for kv in array.status[0].values}


def stamp_ns(stamp) -> int:
    """A message stamp in nanoseconds."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def good_state(effort=0.0):
    return JointState(name=NAMES, position=[0.0] * 18, velocity=[0.0] * 18,
                      effort=[float(effort)] * 18)
