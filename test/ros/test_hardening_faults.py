"""Faults survived, bridge and controller in their own processes, as next to a robot.

For each fault: no crash, no non-finite or out-of-limit command, and back to normal (fresh
feedback, the shape within a band of nominal, commands flowing) after the fault ends. How soon
is a benchmark's figure, not a test's: on a loaded machine the realtime bridge falls behind,
so each wait here is a bound on a hang. The controller runs on its timer; it uses sim time
only for the clock-jump case.
"""

import signal

import numpy as np
import pytest
from ros_probe import CONFIG, Probe, stamp_ns
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from shape_compliance.experiments.launch import executable, ProcessGroup
from shape_compliance.control.factory import build_controller

LIMIT = 1.57
VELOCITY_LIMIT = 6.0   # rad/s, joint_velocity_limit of CONFIG
BAND = 0.25          # |sigma_d - sigma_0| of normal running on the ground [rad]
NOMINAL = [float(v) for v in build_controller(
    {'amplitude': 0.8, 'temporal_frequency': 0.0}).nominal_command()]


class Run:
    """Bridge, controller and a probe on one private domain."""

    def __init__(self, env, tmp_path, bridge_args=(), controller_args=(), sim_time=False):
        self.group = ProcessGroup(env, tmp_path)
        self.bridge_args = ['-p', 'mode:=realtime', '-p', f'initial_joint_positions:={NOMINAL}',
                            '-p', 'snake.friction:=0.05', *bridge_args]
        # 40 periods (200 ms): a realtime bridge starved of CPU on a loaded 2-core machine
        # leaves gaps of tens of ms between joint states, which are not the faults tested.
        self.controller_args = ['-p', 'temporal_frequency:=0.5', '-p', 'rate:=200.0',
                                '-p', 'diagnostics_period:=0.2',
                                '-p', 'feedback_timeout_periods:=40', *controller_args]
        if sim_time:
            self.controller_args += ['-p', 'use_sim_time:=true']
        self.probe = Probe()
        self.joint_states = []
        self.clock = []
        node = self.probe.node
        node.create_subscription(JointState, '/joint_states', self.joint_states.append, 100)
        node.create_subscription(Clock, '/clock', self.clock.append, 100)

    def start_bridge(self):
        self.group.start('sim_bridge', [executable('sim_bridge'), '--ros-args',
                                        '-r', 'joint_commands:=shape_controller/joint_commands',
                                        *self.bridge_args])

    def start_controller(self):
        self.group.start('controller', [executable('controller'), '--ros-args',
                                        '--params-file', CONFIG, *self.controller_args])

    def start(self, controller_first=False):
        if controller_first:
            # On sim time it ticks only on the bridge's clock: subscribed before the bridge
            # starts, it sees every simulated second (a fault at a sim time is not missed
            # while it is still starting on a loaded machine).
            self.start_controller()
            self.wait_for(lambda: self.probe.node.count_subscribers('/clock') > 1,
                          "the controller's /clock subscription")
            self.start_bridge()
        else:
            self.start_bridge()
            self.start_controller()
        # Both running: the controller's states flow, and so do the bridge's joint states (the
        # controller runs on its timer without them, so its states alone do not say it).
        assert self.probe.wait_for(lambda: len(self.probe.states) > 100 and
                                   len(self.joint_states) > 100, 60.0), \
            self.group.log('controller') + self.group.log('sim_bridge')

    def wait_for(self, predicate, what):
        """Spin until `predicate` holds; fail naming `what` (with the logs) at the bound."""
        assert self.probe.wait_for(predicate, 60.0), \
            what + '\n' + self.group.log('controller') + self.group.log('sim_bridge')

    def check_commands(self):
        positions = np.array([c.position for c in self.probe.commands])
        assert np.all(np.isfinite(positions)), 'non-finite command'
        assert np.all(np.abs(positions) <= LIMIT + 1e-12), 'command out of limits'

    def normal_after(self, ticks=60):
        """Back to normal: `ticks` new ticks in a row fresh and in band, then the rest holds."""
        def normal(state) -> bool:
            deviation = np.max(np.abs(np.subtract(state.desired, state.nominal)))
            return not state.feedback_stale and deviation < BAND

        start = len(self.probe.states)
        self.wait_for(lambda: len(self.probe.states) >= start + ticks and
                      all(normal(s) for s in self.probe.states[-ticks:]),
                      f'{ticks} ticks in a row fresh and within {BAND} rad of nominal')
        for name in ('controller', 'sim_bridge'):
            assert self.group.procs[name].poll() is None, f'{name} died'
        self.check_commands()

    def close(self):
        self.probe.close()
        self.group.stop(grace=2.0)


@pytest.fixture
def run(ros_env, tmp_path, request):
    kwargs = getattr(request, 'param', {})
    r = Run(ros_env, tmp_path, **kwargs)
    yield r
    r.close()


def test_feedback_loss_trips_the_watchdog_and_recovers(run):
    run.start()
    bridge = run.group.procs['sim_bridge']
    count = len(run.probe.states)
    bridge.send_signal(signal.SIGSTOP)           # a driver that hangs
    try:
        run.wait_for(lambda: any(s.feedback_stale for s in run.probe.states[count:]),
                     'watchdog did not trip')
    finally:
        bridge.send_signal(signal.SIGCONT)
    run.normal_after()


def test_bridge_restart_mid_run(run):
    run.start()
    assert run.group.stop(['sim_bridge'])['sim_bridge'] == 0, run.group.log('sim_bridge')
    before = len(run.joint_states)
    run.start_bridge()
    # The new bridge's joint states flowing (those of the old one do not count) and taken.
    run.wait_for(lambda: len(run.joint_states) > before + 100 and
                 not run.probe.states[-1].feedback_stale, "the new bridge's states taken")
    run.normal_after()


def test_controller_restart_mid_run_bridge_holds_position(run):
    run.start()
    assert run.group.stop(['controller'])['controller'] == 0, run.group.log('controller')
    count = len(run.joint_states)
    run.wait_for(lambda: len(run.joint_states) > count + 100, 'the bridge stopped publishing')
    # The old controller's last command: by now every one of them has reached the probe.
    last = np.array(max(run.probe.commands, key=lambda c: stamp_ns(c.header.stamp)).position)
    held = np.array([m.position for m in run.joint_states[count:]])
    # Without commands the SEA motors hold the last one (less the springs' deflection).
    assert np.max(np.abs(held[-1] - last)) < 0.15
    # The new controller's commands are those stamped after it started (commands of the old
    # one may still be on their way to the probe on a loaded machine). Its first command
    # follows its first joint state; a command sent before the probe has matched the new
    # publisher is lost, so the bridge is held (SIGSTOP: no joint states) until it has.
    started = run.probe.node.get_clock().now().nanoseconds
    matched = run.probe.matched['commands']
    bridge = run.group.procs['sim_bridge']
    bridge.send_signal(signal.SIGSTOP)
    try:
        run.start_controller()
        run.wait_for(lambda: run.probe.matched['commands'] > matched,
                     "the probe matching the new controller's commands")
        states_before = len(run.joint_states)
    finally:
        bridge.send_signal(signal.SIGCONT)

    def new_commands():
        return [c for c in run.probe.commands if stamp_ns(c.header.stamp) > started]

    run.wait_for(lambda: new_commands(), 'the new controller does not command')
    first = min(new_commands(), key=lambda c: stamp_ns(c.header.stamp))
    # The postures it may have started from: the joint states since the bridge went on.
    measured = np.array([m.position for m in run.joint_states[states_before:]])
    assert measured.size, 'no joint state after the restart'
    jump = np.min(np.max(np.abs(measured - np.array(first.position)), axis=1))
    # One period at the velocity limit (its first tick), and slack for a posture the probe
    # did not hear (the body settles on its springs between samples).
    allowed = VELOCITY_LIMIT * 0.005 + 0.02
    assert jump < allowed, (f'first command {jump:.3f} rad from any posture ({allowed:.3f})\n'
                            + run.group.log('controller'))
    run.normal_after()


@pytest.mark.parametrize('run', [{'sim_time': True,
                                  'bridge_args': ['-p', 'fault.restart_at:=4.0']}],
                         indirect=True)
def test_clock_jump_backwards_resets_the_integrator(run):
    run.start(controller_first=True)
    run.wait_for(lambda: 'clock jumped backwards' in run.group.log('controller'),
                 'no clock jump seen')
    run.normal_after()


@pytest.mark.parametrize('run', [{'bridge_args': [
    '-p', 'sea.effort_spike_probability:=0.002', '-p', 'sea.effort_spike_magnitude:=30.0']}],
    indirect=True)
def test_torque_spikes(run):
    run.start()
    count = len(run.probe.states)
    run.wait_for(lambda: len(run.probe.states) > count + 600, '600 ticks under spikes')
    run.check_commands()
    deviations = np.array([np.max(np.abs(np.subtract(s.desired, s.nominal)))
                           for s in run.probe.states[count:]])
    assert np.all(np.isfinite(deviations))
    # A spike is one tick long: the shape twitches and settles; most of the time it is normal.
    assert np.median(deviations) < BAND
    assert np.mean(deviations < BAND) > 0.9
