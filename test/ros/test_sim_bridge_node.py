"""The bridge node as a separate process, seen from ROS: the wiring of topics and exit.

The run's logic (pacing, faults, commands, peg metrics) is tested in-process in
test_sim_bridge_run.py; these tests check that the node carries it to and from ROS.
"""

import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import time
from typing import Optional

import pytest
import yaml

rclpy = pytest.importorskip('rclpy')
from geometry_msgs.msg import PoseArray  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

pytestmark = pytest.mark.ros

NAMES = [f'joint_{i:02d}' for i in range(1, 19)]
CMD_TOPIC = '/joint_commands'
CONFIG = Path(__file__).resolve().parents[2] / 'config' / 'bridge/sim_snake.yaml'


@pytest.mark.parametrize('param, line', [
    ('physics_rate:=-5.0', "parameter 'physics_rate': must be in [500, 20000]"),
    ('mode:=fast', "parameter 'mode': must be one of 'realtime', 'lockstep'"),
    ('seed:=abc', "parameter 'seed': must be an integer"),
])
def test_a_bad_parameter_ends_the_start_in_one_line_with_exit_code_2(ros_env, param, line):
    proc = start_bridge(param)
    proc.wait(timeout=60)
    out = output(proc)
    assert proc.returncode == 2, out
    errors = [text for text in out.splitlines() if text.startswith('error:')]
    assert len(errors) == 1 and line in errors[0], out
    assert 'Traceback' not in out


@pytest.fixture
def ros(ros_env):
    """An rclpy context of our own on the test's private, localhost-only domain."""
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(ros_env['ROS_DOMAIN_ID']))
    node = rclpy.create_node('sim_bridge_probe', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    yield node, executor
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)


def start_bridge(*params: str, params_file: Optional[Path] = None) -> subprocess.Popen:
    # The ros_env fixture has put this test's private domain into os.environ.
    env = dict(os.environ)
    args = [sys.executable, '-m', 'sim_bridge.bridge_node', '--ros-args']
    if params_file is not None:
        args += ['--params-file', str(params_file)]
    for p in params:
        args += ['-p', p]
    # A file, not a pipe: a bridge that logs more than a pipe holds would block on its next
    # write while the test spins, and never see SIGINT.
    log = tempfile.TemporaryFile('w+')
    proc = subprocess.Popen(args, env=env, stdout=log, stderr=subprocess.STDOUT, text=True)
    proc.log = log
    return proc


def output(proc: subprocess.Popen) -> str:
    """Everything the bridge has printed so far."""
    proc.log.seek(0)
    return proc.log.read()


def stop(proc: subprocess.Popen) -> str:
    """Kill the bridge if it still runs and return its output (safe to call twice)."""
    if proc.poll() is None:
        proc.kill()
        proc.wait(timeout=30)
    return output(proc)


def spin_until(executor, predicate, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        executor.spin_once(timeout_sec=0.02)
    return predicate()


def command(positions, names=None, stamp=None) -> JointState:
    msg = JointState()
    msg.name = list(NAMES if names is None else names)
    msg.position = [float(v) for v in positions]
    if stamp is not None:
        msg.header.stamp = stamp
    return msg


def test_realtime_bridge_follows_commands_survives_garbage_and_exits_cleanly(ros):
    node, executor = ros
    states, clocks, poses = [], [], []
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    node.create_subscription(JointState, '/joint_states', states.append, qos)
    node.create_subscription(Clock, '/clock', clocks.append, qos)
    node.create_subscription(PoseArray, '/sim/body_poses', poses.append, qos)
    pub = node.create_publisher(JointState, CMD_TOPIC, qos)
    proc = start_bridge('publish_rate:=100.0', 'pose_rate:=10.0', params_file=CONFIG)
    try:
        assert spin_until(executor, lambda: len(states) > 3 and poses, 60.0), stop(proc)
        msg = states[-1]
        assert list(msg.name) == NAMES
        for values in (msg.position, msg.velocity, msg.effort):
            assert len(values) == 18 and all(math.isfinite(v) for v in values)
        assert clocks and len(poses[-1].poses) == 19 and poses[-1].header.frame_id == 'world'

        # A subset by name, in another order, with a name the bridge does not know.
        good = command([-0.3, 0.4, 9.0], names=['joint_05', 'joint_01', 'bogus'])

        def reached() -> bool:
            pub.publish(good)
            q = dict(zip(states[-1].name, states[-1].position))
            return abs(q['joint_01'] - 0.4) < 0.05 and abs(q['joint_05'] + 0.3) < 0.05

        assert spin_until(executor, reached, 60.0), stop(proc)
        q = dict(zip(states[-1].name, states[-1].position))
        assert abs(q['joint_03']) < 0.05

        n_before = len(states)
        for bad in (command([math.nan] * 18), command([0.1] * 17),
                    command([math.inf], names=['joint_01']),
                    command([0.2] * 5, names=[])):
            pub.publish(bad)
        assert spin_until(executor, lambda: len(states) > n_before + 20, 60.0), stop(proc)
        assert proc.poll() is None
        q = dict(zip(states[-1].name, states[-1].position))
        assert q['joint_01'] == pytest.approx(0.4, abs=0.05)
        assert all(math.isfinite(v) for v in states[-1].position)

        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=30) == 0
    finally:
        out = stop(proc)
    assert 'rejected' in out and 'non_finite' in out and 'bad_length' in out, out


def test_lockstep_waits_for_stamped_commands_and_exits_at_duration(ros):
    node, executor = ros
    states = []
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    pub = node.create_publisher(JointState, CMD_TOPIC, qos)
    target = [0.0] * 18
    target[0] = 0.2

    def on_state(msg):
        states.append(msg)
        # Act as the controller: answer every state with a command stamped like it.
        pub.publish(command(target, stamp=msg.header.stamp))

    node.create_subscription(JointState, '/joint_states', on_state, qos)
    proc = start_bridge('mode:=lockstep', 'duration:=0.5', 'publish_rate:=100.0',
                        'lockstep_timeout:=10.0')
    try:
        code = None
        end = time.monotonic() + 60.0
        while time.monotonic() < end and code is None:
            executor.spin_once(timeout_sec=0.02)
            code = proc.poll()
        assert code == 0, stop(proc)
    finally:
        out = stop(proc)
    stamps = [s.header.stamp.sec * 10 ** 9 + s.header.stamp.nanosec for s in states]
    ticks = sorted(set(stamps))
    # Every tick from 0 to 0.5 s, 10 ms apart, none skipped, none timed out.
    assert ticks == [k * 10_000_000 for k in range(51)], ticks
    assert '0 lockstep misses' in out, out
    assert states[-1].position[0] == pytest.approx(0.2, abs=0.05)


def test_scenario_left_pegs_topic_and_stop_when_out_of_pegs(ros, tmp_path):
    from rclpy.qos import DurabilityPolicy
    from std_msgs.msg import Bool

    node, executor = ros
    # Pegs ahead of the snake only: its front half is outside their hull from the start.
    scenario = tmp_path / 'ahead.yaml'
    scenario.write_text(yaml.safe_dump({
        'robot': 'snake', 'duration': 30.0, 'stop_when_out_of_pegs': True,
        'terrain': [{'type': 'peg_grid', 'origin': [1.0, -0.3], 'spacing': 0.3,
                     'counts': [3, 3], 'radius': 0.02}]}))
    left = []
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    node.create_subscription(Bool, '/sim/left_pegs', lambda m: left.append(m.data), latched)
    node.create_subscription(JointState, '/joint_states', lambda m: None, 10)
    proc = start_bridge(f'scenario:={scenario}', 'wait_for_subscribers:=1')
    try:
        assert spin_until(executor, lambda: proc.poll() is not None, 60.0), stop(proc)
        assert spin_until(executor, lambda: True in left, 60.0), stop(proc)
        assert proc.returncode == 0
    finally:
        out = stop(proc)
    assert 'the front half left the pegs at t = 0.020 s' in out, out
    assert 'left the pegs: t = 0.020 s' in out and left[-1] is True
