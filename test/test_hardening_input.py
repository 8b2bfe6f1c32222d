"""10,000 malformed or hostile messages at the running controller over ROS.

The node stays up, no command ever holds a non-finite value or leaves the limits, and every
rejection is counted in /diagnostics.
"""

import math
import time

import numpy as np
from ros_probe import CONFIG, diagnostic_values, good_state, NAMES, Probe
from sensor_msgs.msg import JointState
from shape_compliance_msgs.msg import GaitGoal

from shape_compliance.experiments.launch import executable, ProcessGroup

INF, NAN = math.inf, math.nan


def hostile_joint_states():
    """One of each kind of bad joint state (all must be rejected)."""
    z = [0.0] * 18
    yield JointState(name=NAMES, position=z, effort=[NAN] * 18)
    yield JointState(name=NAMES, position=z, effort=[INF] + z[1:])
    yield JointState(name=NAMES, position=z, effort=[-INF] * 18)
    yield JointState(name=NAMES, position=z, effort=[1e300] * 18)
    yield JointState(name=NAMES, position=z, effort=[])
    yield JointState(name=[], position=[], effort=[])
    yield JointState(name=NAMES, position=z, effort=z[:5])
    yield JointState(name=NAMES[:9], position=z[:9], effort=z[:9])
    yield JointState(name=NAMES[:-1] + ['joint_99'], position=z, effort=z)
    yield JointState(name=NAMES[:-1] + NAMES[:1], position=z, effort=z)
    yield JointState(name=['x'] * 18, position=z, effort=z)


def hostile_goals():
    """Goals the envelope must reject."""
    yield GaitGoal(amplitude=NAN, spatial_frequency=1.5)
    yield GaitGoal(amplitude=0.5, spatial_frequency=INF)
    yield GaitGoal(amplitude=0.5, spatial_frequency=1.5, temporal_frequency=-1e9)
    yield GaitGoal(amplitude=0.5, spatial_frequency=1.5, temporal_frequency=1e300)
    yield GaitGoal(amplitude=-0.5, spatial_frequency=1.5)
    yield GaitGoal(amplitude=0.5, spatial_frequency=-1.5)
    yield GaitGoal(amplitude=1e6, spatial_frequency=1.5)
    yield GaitGoal(amplitude=0.5, spatial_frequency=1.5, offset=5.0)
    yield GaitGoal(amplitude=0.5, spatial_frequency=1.5, shape_family='hexapod_legs')
    yield GaitGoal(amplitude=0.5, spatial_frequency=1.5, window_amplitudes=[0.5, 0.5])


def test_ten_thousand_hostile_messages(ros_env, tmp_path):
    bad_states = list(hostile_joint_states())
    bad_goals = list(hostile_goals())
    with ProcessGroup(ros_env, tmp_path) as group:
        group.start('controller', [executable('controller'), '--ros-args',
                                   '--params-file', CONFIG, '-p', 'rate:=200.0',
                                   '-p', 'diagnostics_period:=0.2',
                                   '-p', 'feedback_timeout_periods:=1000'])
        probe = Probe()
        try:
            pub = probe.joints
            assert probe.wait_for(lambda: len(probe.states) > 20, 20.0,
                                  lambda: pub.publish(good_state())), group.log('controller')
            sent_states = sent_goals = 0
            # Bursts at 10x the control rate (2 kHz), good states in between so the loop runs.
            for burst in range(100):
                start = time.perf_counter()
                for k in range(100):
                    while time.perf_counter() < start + k / 2000.0:
                        pass
                    pub.publish(bad_states[(burst * 100 + k) % len(bad_states)])
                    sent_states += 1
                probe.goals.publish(bad_goals[burst % len(bad_goals)])
                sent_goals += 1
                pub.publish(good_state(0.2))
                probe.spin(0.05)
            assert sent_states + sent_goals >= 10_000
            probe.wait_for(lambda: len(probe.status) >= sent_goals, 10.0,
                           lambda: pub.publish(good_state(0.2)))
            probe.spin(0.5, lambda: pub.publish(good_state(0.2)))
            assert group.procs['controller'].poll() is None, 'the controller died'
            values = diagnostic_values(probe.diagnostics[-1])
            # Each joint state taken off the wire is accepted or counted as rejected. DDS may
            # drop a few under a burst on a loaded machine (KEEP_LAST queues): not more than 2 %.
            received = int(values['joint_states_received'])
            rejected_states = sum(int(v) for k, v in values.items()
                                  if k.startswith('rejected_') and
                                  k not in ('rejected_total', 'rejected_goal',
                                            'rejected_commands'))
            good = received - rejected_states
            assert good == int(values['joint_states_accepted']), values
            assert received - good >= 0.98 * sent_states, (received, sent_states)
            assert int(values['rejected_total']) == rejected_states + sent_goals
            assert int(values['rejected_goal']) == sent_goals
            assert all(not s.accepted for s in probe.status)
            positions = np.array([c.position for c in probe.commands])
            assert np.all(np.isfinite(positions)) and np.all(np.abs(positions) <= 1.57)
            stamps = np.array([c.header.stamp.sec * 10 ** 9 + c.header.stamp.nanosec
                               for c in probe.commands])
            # joint_velocity_limit is 6 rad/s; dt is the measured period, at most 5 periods.
            steps = np.max(np.abs(np.diff(positions, axis=0)), axis=1)
            allowed = 6.0 * np.minimum(np.diff(stamps) * 1e-9, 5 * 0.005) + 1e-9
            assert np.all(steps <= allowed)
            for state in probe.states:
                assert np.all(np.isfinite(state.desired))
            assert int(values['rejected_commands']) == 0
        finally:
            probe.close()
