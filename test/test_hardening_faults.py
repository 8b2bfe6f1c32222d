"""Faults survived, bridge and controller in their own processes, as next to a robot.

For each fault: no crash, no non-finite or out-of-limit command, and back to normal (fresh
feedback, the shape within a band of nominal, commands flowing) within 1 s of the fault
ending. The controller runs on its timer; it uses sim time only for the clock-jump case.
"""

import signal

import numpy as np
import pytest
from ros_probe import CONFIG, Probe
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from shape_compliance.experiments.launch import executable, ProcessGroup
from shape_compliance.factory import build_controller

LIMIT = 1.57
BAND = 0.25          # |sigma_d - sigma_0| of normal running on the ground [rad]
NOMINAL = [float(v) for v in build_controller(
    {'amplitude': 0.8, 'temporal_frequency': 0.0}).nominal_command()]


class Run:
    """Bridge, controller and a probe on one private domain."""

    def __init__(self, env, tmp_path, bridge_args=(), controller_args=(), sim_time=False):
        self.group = ProcessGroup(env, tmp_path)
        self.bridge_args = ['-p', 'mode:=realtime', '-p', f'initial_joint_positions:={NOMINAL}',
                            '-p', 'snake.friction:=0.05', *bridge_args]
        self.controller_args = ['-p', 'temporal_frequency:=0.5', '-p', 'rate:=200.0',
                                '-p', 'diagnostics_period:=0.2', *controller_args]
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

    def start(self):
        self.start_bridge()
        self.start_controller()
        # Both running: the controller's states flow, and so do the bridge's joint states (the
        # controller runs on its timer without them, so its states alone do not say it).
        assert self.probe.wait_for(lambda: len(self.probe.states) > 100 and
                                   len(self.joint_states) > 100, 30.0), \
            self.group.log('controller') + self.group.log('sim_bridge')

    def spin(self, seconds):
        self.probe.spin(seconds)

    def check_commands(self):
        positions = np.array([c.position for c in self.probe.commands])
        assert np.all(np.isfinite(positions)), 'non-finite command'
        assert np.all(np.abs(positions) <= LIMIT + 1e-12), 'command out of limits'

    def normal_after(self, window=0.5):
        """Back to normal: the last `window` s of ticks are fresh, in band and flowing."""
        self.spin(window)
        recent = self.probe.states[-int(200 * window * 0.6):]
        assert len(recent) > 40, 'commands are not flowing'
        for state in recent:
            assert not state.feedback_stale, 'feedback still stale'
            deviation = np.max(np.abs(np.subtract(state.desired, state.nominal)))
            assert deviation < BAND, f'shape {deviation:.3f} rad off nominal'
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
    bridge.send_signal(signal.SIGSTOP)           # a driver that hangs for a second
    run.spin(1.0)
    bridge.send_signal(signal.SIGCONT)
    assert any(s.feedback_stale for s in run.probe.states[-150:]), 'watchdog did not trip'
    run.spin(1.0)
    run.normal_after()


def test_bridge_restart_mid_run(run):
    run.start()
    assert run.group.stop(['sim_bridge'])['sim_bridge'] == 0
    run.spin(0.5)
    before = len(run.joint_states)
    run.start_bridge()
    # The new bridge's joint states flowing (those of the old one do not count) and taken.
    assert run.probe.wait_for(lambda: len(run.joint_states) > before + 100 and
                              not run.probe.states[-1].feedback_stale, 20.0)
    run.spin(1.0)
    run.normal_after()


def test_controller_restart_mid_run_bridge_holds_position(run):
    run.start()
    last = np.array(run.probe.commands[-1].position)
    assert run.group.stop(['controller'])['controller'] == 0
    count = len(run.joint_states)
    run.spin(1.0)
    held = np.array([m.position for m in run.joint_states[count:]])
    assert held.size, 'the bridge stopped publishing'
    # Without commands the SEA motors hold the last one (less the springs' deflection).
    assert np.max(np.abs(held[-1] - last)) < 0.15
    n_commands = len(run.probe.commands)
    seen = {}

    def commands_again():
        # The posture the new controller starts from: the joint state just before its first
        # command (the body keeps settling on its springs while the process starts).
        if len(run.probe.commands) > n_commands and 'states' not in seen:
            seen['states'] = len(run.joint_states)
        return len(run.probe.commands) > n_commands + 5

    run.start_controller()
    assert run.probe.wait_for(commands_again, 20.0)
    first = np.array(run.probe.commands[n_commands].position)
    measured = np.array(run.joint_states[seen['states'] - 1].position)
    # The new controller starts from the measured posture: no jump.
    assert np.max(np.abs(first - measured)) < 6.0 * 0.005 * 2 + 0.02
    run.spin(1.0)
    run.normal_after()


@pytest.mark.parametrize('run', [{'sim_time': True,
                                  'bridge_args': ['-p', 'fault.restart_at:=2.0']}],
                         indirect=True)
def test_clock_jump_backwards_resets_the_integrator(run):
    run.start()
    assert run.probe.wait_for(
        lambda: 'clock jumped backwards' in run.group.log('controller'), 20.0), \
        run.group.log('controller')
    run.spin(1.0)
    run.normal_after()


@pytest.mark.parametrize('run', [{'bridge_args': [
    '-p', 'sea.effort_spike_probability:=0.002', '-p', 'sea.effort_spike_magnitude:=30.0']}],
    indirect=True)
def test_torque_spikes(run):
    run.start()
    count = len(run.probe.states)
    run.spin(3.0)
    run.check_commands()
    deviations = np.array([np.max(np.abs(np.subtract(s.desired, s.nominal)))
                           for s in run.probe.states[count:]])
    assert np.all(np.isfinite(deviations))
    # A spike is one tick long: the shape twitches and settles; most of the time it is normal.
    assert np.median(deviations) < BAND
    assert np.mean(deviations < BAND) > 0.9
