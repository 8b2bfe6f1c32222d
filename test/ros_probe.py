"""A test-side rclpy node that feeds the controller and records what it publishes."""

import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from sensor_msgs.msg import JointState
from shape_compliance_msgs.msg import GaitGoal, GaitGoalStatus, ShapeState
from std_msgs.msg import Float64MultiArray

NAMES = [f'joint_{i:02d}' for i in range(1, 19)]
CONFIG = 'config/fig2_whole_body.yaml'


class SpunNode:
    """A test-side node in a context of its own, spun by hand in the test's thread."""

    def __init__(self, name):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = Node(name, context=self.context)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin(self, seconds, publish=None):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if publish is not None:
                publish()
            self.executor.spin_once(timeout_sec=0.005)

    def wait_for(self, predicate, timeout, publish=None):
        end = time.monotonic() + timeout
        while time.monotonic() < end and not predicate():
            if publish is not None:
                publish()
            self.executor.spin_once(timeout_sec=0.005)
        return predicate()

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


class Probe(SpunNode):
    """A test-side node that feeds the controller and records what it says."""

    def __init__(self):
        super().__init__('probe')
        self.commands, self.arrays, self.states, self.status = [], [], [], []
        n = self.node
        n.create_subscription(JointState, '/shape_controller/joint_commands',
                              self.commands.append, 100)
        n.create_subscription(Float64MultiArray, '/shape_controller/commands',
                              self.arrays.append, 100)
        n.create_subscription(ShapeState, '/shape_controller/shape_state', self.states.append, 100)
        n.create_subscription(GaitGoalStatus, '/shape_controller/gait_goal_status',
                              self.status.append, 10)
        self.diagnostics = []
        n.create_subscription(DiagnosticArray, '/diagnostics', self.diagnostics.append, 10)
        self.joints = n.create_publisher(JointState, '/joint_states', 100)
        self.goals = n.create_publisher(GaitGoal, '/shape_controller/gait_goal', 10)


def diagnostic_values(array):
    """The key-value pairs of the first status of a DiagnosticArray."""
    return {kv.key: kv.value for kv in array.status[0].values}


def stamp_ns(stamp) -> int:
    """A message stamp in nanoseconds."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def good_state(effort=0.0):
    return JointState(name=NAMES, position=[0.0] * 18, velocity=[0.0] * 18,
                      effort=[float(effort)] * 18)
