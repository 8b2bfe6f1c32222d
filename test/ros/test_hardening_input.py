"""Malformed and hostile messages at the running controller over ROS: the wiring.

The gate's and the envelope's rules are tested in-process, ten thousand messages included
(test_supervision). Here each kind goes through the node once, many times over: the node
stays up, no command leaves the limits, and every rejection is counted in /diagnostics.
"""

import math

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
    yield JointState(name=NAMES, position=z, effort=[1e300] * 18)
    yield JointState(name=NAMES, position=z, effort=z[:5])
    yield JointState(name=NAMES[:9], position=z[:9], effort=z[:9])
    yield JointState(name=NAMES[:-1] + ['joint_99'], position=z, effort=z)
    yield JointState(name=NAMES[:-1] + NAMES[:1], position=z, effort=z)


def hostile_goals():
    """Goals the envelope must reject."""
    yield GaitGoal(amplitude=NAN, spatial_frequency=1.5)
    yield GaitGoal(amplitude=0.5, spatial_frequency=1.5, temporal_frequency=1e300)
    yield GaitGoal(amplitude=0.5, spatial_frequency=1.5, shape_family='hexapod_legs')


def test_hostile_messages_are_rejected_and_counted(ros_env, tmp_path):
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
            assert probe.wait_for(lambda: len(probe.states) > 20, 60.0,
                                  lambda: pub.publish(good_state())), group.log('controller')
            sent_states = 0
            for burst in range(20):
                for msg in bad_states:
                    pub.publish(msg)
                    sent_states += 1
                pub.publish(good_state(0.2))
                probe.spin(0.02)
            for goal in bad_goals:
                probe.goals.publish(goal)
            assert probe.wait_for(lambda: len(probe.status) >= len(bad_goals), 60.0,
                                  lambda: pub.publish(good_state(0.2))), group.log('controller')

            def rejected_states(values) -> int:
                return sum(int(v) for k, v in values.items()
                           if k.startswith('rejected_') and
                           k not in ('rejected_total', 'rejected_goal', 'rejected_commands'))

            def report():
                # The loop's report (a loaded controller also says how far behind it is).
                return next((diagnostic_values(d) for d in reversed(probe.diagnostics)
                             if 'rejected_goal' in diagnostic_values(d)), None)

            # Until a report counts every rejection. DDS may drop a few states on a loaded
            # machine (KEEP_LAST queues): not more than 2 %, or this bound is reached.
            assert probe.wait_for(lambda: report() is not None and rejected_states(
                report()) >= 0.98 * sent_states and
                int(report()['rejected_goal']) == len(bad_goals),
                60.0, lambda: pub.publish(good_state(0.2))), (sent_states, report())
            assert group.procs['controller'].poll() is None, 'the controller died'
            values = report()
            # Each joint state taken off the wire is accepted or counted as rejected.
            received = int(values['joint_states_received'])
            assert received - rejected_states(values) == int(values['joint_states_accepted']), \
                values
            for reason in ('non_finite', 'bad_length', 'missing_names', 'unknown_names',
                           'duplicate_names'):
                assert int(values[f'rejected_{reason}']) > 0, values
            assert int(values['rejected_goal']) == len(bad_goals)
            assert int(values['rejected_total']) == rejected_states(values) + len(bad_goals)
            assert [s.accepted for s in probe.status] == [False] * len(bad_goals)
            positions = np.array([c.position for c in probe.commands])
            assert np.all(np.isfinite(positions)) and np.all(np.abs(positions) <= 1.57)
            assert int(values['rejected_commands']) == 0
        finally:
            probe.close()
