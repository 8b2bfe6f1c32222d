"""Fault injection: effort noise and spikes, stalls, dropped and delayed joint states, restart."""

import math
import os
from pathlib import Path
import subprocess
import sys
import time

import numpy as np
import pytest

from sim_bridge.faults import (BridgeFaults, bridge_faults_from_config, FAULT_STREAM, Stall,
                               stalls_from_config, StallSchedule)
from sim_bridge.sea import SEAParams, SeriesElasticActuators
from sim_bridge.simulator import SimConfig, SnakeSimulator

CONFIG = Path(__file__).resolve().parents[1] / 'config'


# ----------------------------------------------------------------------------- in process
def test_effort_spikes_are_seeded_with_the_given_rate_and_size():
    p = SEAParams(effort_spike_probability=0.1, effort_spike_magnitude=3.0, effort_noise_std=0.0)
    q = np.zeros(18)
    a = SeriesElasticActuators(18, p, seed=5)
    b = SeriesElasticActuators(18, p, seed=5)
    ea = np.array([a.measured_effort(q) for _ in range(500)])
    eb = np.array([b.measured_effort(q) for _ in range(500)])
    assert np.array_equal(ea, eb)
    assert set(np.unique(ea)) == {-3.0, 0.0, 3.0}
    assert np.mean(ea != 0.0) == pytest.approx(0.1, abs=0.015)
    assert np.mean(ea[ea != 0.0] > 0) == pytest.approx(0.5, abs=0.08)
    # Off by default, and no draw from the noise generator when off.
    off = SeriesElasticActuators(18, SEAParams(effort_noise_std=0.0), seed=5)
    assert np.array_equal(off.measured_effort(q), np.zeros(18))
    with pytest.raises(ValueError):
        SEAParams(effort_spike_probability=1.5)


def test_effort_noise_std():
    sea = SeriesElasticActuators(18, SEAParams(effort_noise_std=0.1), seed=1)
    e = np.array([sea.measured_effort(np.zeros(18)) for _ in range(300)])
    assert e.std() == pytest.approx(0.1, rel=0.05) and abs(e.mean()) < 0.005


def test_stalled_joint_stops_following_commands_then_recovers():
    stall = Stall(joint=2, start=0.2, end=0.6)
    with SnakeSimulator(SimConfig(stalls=[stall])) as sim:
        cmd = np.full(18, 0.4)
        sim.set_command(cmd)
        sim.step(200)
        frozen = sim.sea.motor_positions
        assert 0.0 < frozen[2] < 0.4  # on its way when it seizes
        sim.step(350)
        motor = sim.sea.motor_positions
        assert motor[2] == frozen[2] and sim.sea.stalled[2] and sim.sea.stalled.sum() == 1
        assert sim.joint_state()[0][0] > 0.3  # the others went on
        sim.step(600)
        assert not sim.sea.stalled.any()
        assert sim.joint_state()[0][2] == pytest.approx(0.4, abs=0.05)
        # reset() forgets the stall state and starts the schedule again.
        sim.reset()
        sim.set_command(cmd)
        sim.step(300)
        assert sim.sea.stalled[2]


def test_fault_configuration_is_checked():
    assert not BridgeFaults().any and BridgeFaults(delay_ticks=2).any
    for bad in ({'drop_probability': -0.1}, {'delay_ticks': -1}, {'restart_at': math.nan},
                {'nope': 1}):
        with pytest.raises(ValueError):
            bridge_faults_from_config(bad)
    assert stalls_from_config([{'joint': 'b', 'start': 1.0}], ['a', 'b'])[0].joint == 1
    for bad in ([{'joint': 'x', 'start': 0}], [{'joint': 0, 'start': 2, 'end': 1}],
                [{'joint': 0}], [{'joint': 0, 'start': 0, 'when': 1}]):
        with pytest.raises(ValueError):
            stalls_from_config(bad, ['a'])
    with pytest.raises(ValueError):
        StallSchedule([Stall(18, 0.0)], 18)
    with pytest.raises(ValueError):
        SimConfig(stalls=[Stall(18, 0.0)])


# ----------------------------------------------------------------------------- over ROS
rclpy = pytest.importorskip('rclpy')
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from shape_compliance.experiments.launch import executable, ProcessGroup  # noqa: E402

NAMES = [f'joint_{i:02d}' for i in range(1, 19)]


@pytest.fixture
def probe(ros_env):
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(ros_env['ROS_DOMAIN_ID']))
    node = rclpy.create_node('fault_probe', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    yield node, executor
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)


def _ns(msg) -> int:
    return msg.header.stamp.sec * 10 ** 9 + msg.header.stamp.nanosec


def run_bridge(ros_env, probe, params, target=None, timeout=25.0):
    """Lockstep bridge answered by the probe (command = target, stamped like each state)."""
    node, executor = probe
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    pub = node.create_publisher(JointState, '/shape_controller/joint_commands', qos)
    states, clocks = [], []
    target = [0.0] * 18 if target is None else list(target)

    def on_state(msg):
        states.append(msg)
        cmd = JointState(name=NAMES, position=target)
        cmd.header.stamp = msg.header.stamp
        pub.publish(cmd)

    node.create_subscription(JointState, '/joint_states', on_state, qos)
    node.create_subscription(Clock, '/clock', lambda m: clocks.append(m.clock), qos)
    args = [sys.executable, '-m', 'sim_bridge.bridge_node', '--ros-args',
            '-p', 'mode:=lockstep', '-p', 'publish_rate:=100.0', '-p', 'lockstep_timeout:=5.0',
            '-p', 'wait_for_subscribers:=1']
    for p in params:
        args += ['-p', p]
    proc = subprocess.Popen(args, env=dict(os.environ, **ros_env), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        end = time.monotonic() + timeout
        while time.monotonic() < end and proc.poll() is None:
            executor.spin_once(timeout_sec=0.01)
        for _ in range(10):
            executor.spin_once(timeout_sec=0.01)
    finally:
        if proc.poll() is None:
            proc.kill()
        out, _ = proc.communicate(timeout=5)
    assert proc.returncode == 0, out
    return states, clocks, out


def test_dropped_joint_states_follow_the_seed_and_lockstep_does_not_wait(ros_env, probe):
    started = time.monotonic()
    states, clocks, out = run_bridge(ros_env, probe, [
        'duration:=0.4', 'seed:=7', 'fault.drop_probability:=0.3',
        'sea.effort_spike_probability:=0.05', 'sea.effort_spike_magnitude:=4.0'])
    # 0.4 s at 10 ms with a 5 s timeout: any wait for a dropped tick would show.
    assert time.monotonic() - started < 20.0
    rng = np.random.default_rng([7, FAULT_STREAM])
    expected = [k * 10_000_000 for k in range(41) if not rng.random() < 0.3]
    got = sorted({_ns(s) for s in states})
    assert got == expected[:len(got)] and len(got) >= len(expected) - 1
    assert 6 <= 41 - len(expected) <= 20
    assert '0 lockstep misses' in out and f'{41 - len(expected)} joint states dropped' in out
    ticks = sorted({c.sec * 10 ** 9 + c.nanosec for c in clocks})
    assert ticks[-1] == 400_000_000 and len(ticks) >= 39  # /clock is never dropped
    spikes = np.abs(np.array([s.effort for s in states])) > 3.0
    assert 0.01 < spikes.mean() < 0.12


def test_delayed_joint_states_and_a_stalled_joint(ros_env, probe):
    target = [0.3] * 18
    states, clocks, out = run_bridge(ros_env, probe, [
        'duration:=0.5', 'fault.delay_ticks:=3', 'fault.stall_joint:=joint_03',
        'fault.stall_start:=0.0'], target=target)
    stamps = sorted({_ns(s) for s in states})
    # Measured at 0 .. 0.47 s, received 3 ticks late; /clock reached 0.5 s.
    assert stamps == [k * 10_000_000 for k in range(48)], stamps
    assert max(c.sec * 10 ** 9 + c.nanosec for c in clocks) == 500_000_000
    assert '0 lockstep misses' in out
    last = states[-1]
    # The motor angle is what the encoders give: joint angle + spring deflection.
    motor = np.array(last.position) + np.array(last.effort) / SEAParams().stiffness
    assert 0.2 < last.position[0] < 0.31 and 0.2 < last.position[1] < 0.31
    assert abs(motor[2]) < 0.01  # joint 3's motor never moved (sensor noise aside)
    assert abs(last.position[2]) > 0.01  # though its neighbours drag the joint along


def test_restart_makes_time_jump_back_and_the_controller_resets(ros_env, tmp_path, probe):
    node, executor = probe
    states = []
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    node.create_subscription(JointState, '/joint_states', states.append, qos)
    with ProcessGroup(ros_env, tmp_path) as group:
        group.start('controller', [executable('controller'), '--ros-args', '--params-file',
                                   str(CONFIG / 'fig10_single_amplitude.yaml'),
                                   '-p', 'use_sim_time:=true', '-p', 'trigger:=joint_states'])
        group.start('sim_bridge', [executable('sim_bridge'), '--ros-args', '-p',
                                   'mode:=lockstep', '-p', 'publish_rate:=100.0', '-p',
                                   'lockstep_timeout:=5.0', '-p', 'wait_for_subscribers:=2',
                                   '-p', 'duration:=0.2', '-p', 'fault.restart_at:=0.3'])
        end = time.monotonic() + 25.0
        while time.monotonic() < end and group.procs['sim_bridge'].poll() is None:
            executor.spin_once(timeout_sec=0.01)
        code = group.procs['sim_bridge'].poll()
        group.stop(['controller'])
        bridge, controller = group.log('sim_bridge'), group.log('controller')
    assert code == 0, bridge
    assert 'restarting the simulation at t = 0.300 s' in bridge and '1 restarts' in bridge
    assert '0 lockstep misses' in bridge, bridge
    assert 'clock jumped backwards' in controller, controller
    stamps = [_ns(s) for s in states]
    jump = next(i for i in range(1, len(stamps)) if stamps[i] < stamps[i - 1])
    assert stamps[jump - 1] == 290_000_000 and stamps[jump] == 0
    assert stamps[-1] == 200_000_000
    before, after = states[jump - 1], states[jump]
    assert np.ptp(before.position) > 0.1  # the wave was on
    assert np.allclose(after.position, 0.0, atol=1e-9)  # back at the start pose
