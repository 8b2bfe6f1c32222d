"""What operators rely on, across processes: watchdog, lifecycle, live tuning, smooth goals,
diagnostics."""

import numpy as np
import pytest
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from ros_probe import CONFIG, diagnostic_values, good_state, NAMES, Probe, stamp_ns
from sensor_msgs.msg import JointState
from shape_compliance_msgs.msg import GaitGoal

from shape_compliance.experiments.launch import executable, ProcessGroup

BASIS = np.sin(1.5 * np.linspace(0, 2 * np.pi, 18))


def load(scale):
    return JointState(name=NAMES, position=[0.0] * 18, velocity=[0.0] * 18,
                      effort=list(scale * BASIS))


def amplitude(state):
    return float(np.hypot(state.desired[1], state.desired[2]))


def start(group, *args, exe='controller'):
    group.start('controller', [executable(exe), '--ros-args', '--params-file', CONFIG,
                               '-p', 'rate:=200.0', '-p', 'diagnostics_period:=0.2', *args])


def _step_per_tick(commands, per_command=False):
    """The largest change of a joint between commands, per 5 ms tick of their stamps."""
    positions = np.array([c.position for c in commands])
    stamps = np.array([stamp_ns(c.header.stamp) for c in commands], dtype=float)
    ticks = np.maximum(np.round(np.diff(stamps) / 5e6), 1.0)
    steps = np.max(np.abs(np.diff(positions, axis=0)), axis=1) / ticks
    return steps if per_command else float(np.max(steps))


# The watchdog's rule (trip, nominal or hold, recover) is tested in-process in
# test_supervision; 'nominal' across processes in test_hardening_faults. This is 'hold'.
@pytest.mark.parametrize('action', ['hold'])
def test_watchdog_trips_and_recovers(ros_env, tmp_path, action):
    with ProcessGroup(ros_env, tmp_path) as group:
        # 40 periods (200 ms): a stall of this test's own publishing loop on a loaded 2-core
        # machine must not count as an outage (at 10 periods it did, once in three CI runs).
        start(group, '-p', f'watchdog_action:={action}', '-p', 'feedback_timeout_periods:=40')
        probe = Probe()
        try:
            pub = probe.joints
            assert probe.wait_for(lambda: len(probe.states) > 100, 60.0,
                                  lambda: pub.publish(load(2.0))), group.log('controller')
            pushed = amplitude(probe.states[-1])
            assert pushed < 0.75
            assert probe.wait_for(lambda: probe.diagnostics, 60.0, lambda: pub.publish(load(2.0)))
            before = int(diagnostic_values(probe.diagnostics[-1])['watchdog_trips'])
            # Feedback stops: after 40 periods (200 ms) the watchdog trips.
            reports = len(probe.diagnostics)

            def trip():
                return next((d for d in probe.diagnostics[reports:]
                             if diagnostic_values(d).get('watchdog') == 'tripped'), None)

            assert probe.wait_for(lambda: trip() is not None, 60.0), 'watchdog did not trip'
            # The commands after the report that said so (the probe may still be taking
            # earlier ones on a loaded machine).
            tripped = stamp_ns(trip().header.stamp)

            def after():
                return [c for c in probe.commands if stamp_ns(c.header.stamp) > tripped]

            assert probe.wait_for(lambda: len(after()) > 20, 60.0), group.log('controller')
            if action == 'nominal':
                assert amplitude(probe.states[-1]) == pytest.approx(0.8, abs=0.01)
            else:
                held = after()
                assert len({tuple(c.position) for c in held}) == 1, 'hold must freeze commands'
            # Feedback returns: integration resumes and the shape complies again.
            count = len(probe.states)
            assert probe.wait_for(
                lambda: len(probe.states) > count and not probe.states[-1].feedback_stale and
                amplitude(probe.states[-1]) < 0.75 and
                diagnostic_values(probe.diagnostics[-1])['watchdog'] == 'ok',
                60.0, lambda: pub.publish(load(2.0))), group.log('controller')
            trips = int(diagnostic_values(probe.diagnostics[-1])['watchdog_trips'])
            assert trips == before + 1
            assert 'watchdog: joint states are back' in group.log('controller')
        finally:
            probe.close()


def test_lifecycle_transitions(ros_env, tmp_path):
    with ProcessGroup(ros_env, tmp_path) as group:
        start(group, exe='controller_lifecycle')
        probe = Probe()
        try:
            node = probe.node
            change = node.create_client(ChangeState, '/shape_controller/change_state')
            get = node.create_client(GetState, '/shape_controller/get_state')
            pub = probe.joints

            def transition(tid):
                return probe.call(change, ChangeState.Request(transition=Transition(id=tid)))\
                    .success

            def label():
                return probe.call(get, GetState.Request(), repeatable=True).current_state.label

            assert label() == 'unconfigured'
            probe.spin(0.5, lambda: pub.publish(good_state()))
            assert not probe.commands
            assert transition(Transition.TRANSITION_CONFIGURE)
            probe.spin(0.5, lambda: pub.publish(good_state()))
            assert not probe.commands, 'an inactive controller must not command'
            assert transition(Transition.TRANSITION_ACTIVATE)
            assert label() == 'active'
            assert probe.wait_for(lambda: len(probe.commands) > 20, 60.0,
                                  lambda: pub.publish(good_state()))
            assert transition(Transition.TRANSITION_DEACTIVATE)
            # Commands of ticks before the transition may still be on their way; none may be
            # stamped after it was confirmed (one clock: the same machine's).
            confirmed = probe.node.get_clock().now().nanoseconds
            probe.spin(0.5, lambda: pub.publish(good_state()))
            late = [c for c in probe.commands if stamp_ns(c.header.stamp) > confirmed]
            assert not late, 'deactivated controller still commands'
            count = len(probe.commands)
            assert transition(Transition.TRANSITION_CLEANUP)
            assert label() == 'unconfigured'
            assert transition(Transition.TRANSITION_CONFIGURE)
            assert transition(Transition.TRANSITION_ACTIVATE)
            assert probe.wait_for(lambda: len(probe.commands) > count + 20, 60.0,
                                  lambda: pub.publish(good_state()))
        finally:
            probe.close()


def _double_array(name, values):
    return Parameter(name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY,
                                                     double_array_value=values))


def test_live_tuning_is_validated_and_ramped(ros_env, tmp_path):
    with ProcessGroup(ros_env, tmp_path) as group:
        # Every command reaches the probe (as a recorder asks): each step is one tick's.
        start(group, '-p', 'tuning_ramp_time:=0.5', '-p', 'command_history_depth:=100')
        probe = Probe()
        try:
            client = probe.node.create_client(SetParameters, '/shape_controller/set_parameters')
            pub = probe.joints
            assert probe.wait_for(lambda: len(probe.states) > 100, 60.0,
                                  lambda: pub.publish(load(2.0)))
            bad = probe.call(client, SetParameters.Request(parameters=[
                _double_array('stiffness', [-1.0]),
                _double_array('mass', [1.0, 2.0, 3.0, 4.0])]), repeatable=True)
            assert not bad.results[0].successful
            assert 'stiffness' in bad.results[0].reason
            read_only = probe.call(client, SetParameters.Request(parameters=[Parameter(
                name='amplitude', value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                                       double_value=0.3))]))
            assert not read_only.results[0].successful
            before = amplitude(probe.states[-1])
            count = len(probe.commands)
            ok = probe.call(client, SetParameters.Request(parameters=[
                _double_array('stiffness', [40.0])]))
            assert ok.results[0].successful
            # A stiffer shape complies less: the deviation shrinks about 40/12 times.
            assert probe.wait_for(lambda: 0.8 - amplitude(probe.states[-1]) < 0.5 * (0.8 - before),
                                  60.0, lambda: pub.publish(load(2.0))), group.log('controller')
            # Per 5 ms of the commands' own stamps: a command the probe missed, or a late tick
            # on a loaded machine, spans more than one period.
            step = _step_per_tick(probe.commands[count:])
            assert step < 0.01, f'command jumped by {step} rad a tick while the gain changed'
        finally:
            probe.close()


def test_goal_change_is_smooth_and_diagnostics_report(ros_env, tmp_path):
    with ProcessGroup(ros_env, tmp_path) as group:
        start(group)
        probe = Probe()
        try:
            pub = probe.joints
            assert probe.wait_for(lambda: len(probe.states) > 50, 60.0,
                                  lambda: pub.publish(good_state()))
            count = len(probe.commands)
            probe.goals.publish(GaitGoal(amplitude=0.4, spatial_frequency=2.0,
                                         temporal_frequency=1.5))
            # Until the ramp has reached the new amplitude.
            assert probe.wait_for(
                lambda: probe.status and
                abs(np.hypot(*probe.states[-1].nominal[1:]) - 0.4) < 1e-6,
                60.0, lambda: pub.publish(good_state())), group.log('controller')
            assert probe.status[-1].accepted
            positions = np.array([c.position for c in probe.commands[count:]])
            steps = _step_per_tick(probe.commands[count:], per_command=True)
            # Wave speed A * omega * (1 + eta s / ...) plus the ramps, per 5 ms tick: well
            # below 0.05 rad; a jump of the wave would be ~0.5 rad.
            assert steps.max() < 0.05, steps.max()
            assert np.all(np.abs(positions) <= 1.57)
            values = diagnostic_values(probe.diagnostics[-1])
            for key in ('rate_hz', 'jitter_p99_us', 'compute_p99_us', 'input_age_ms',
                        'watchdog', 'rejected_total'):
                assert key in values, values
            # How fast it ran is the benchmarks' business; here only that it reports a rate.
            assert float(values['rate_hz']) > 0.0
        finally:
            probe.close()


def test_a_lifecycle_controller_has_its_parameters_before_it_is_configured(ros_env):
    # In this process: the node's default context, the test's domain in the environment.
    import rclpy
    from rclpy.lifecycle import TransitionCallbackReturn
    from rclpy.parameter import Parameter as RclpyParameter

    from shape_compliance.nodes.lifecycle_controller_node import LifecycleControllerNode

    rclpy.init(args=['--ros-args', '--params-file', CONFIG, '-p', 'rate:=150.0'])
    try:
        node = LifecycleControllerNode()
        try:
            assert node.runtime is None
            assert node.get_parameter('rate').value == 150.0
            refused = node.set_parameters([RclpyParameter('stiffness', value=[-1.0])])[0]
            assert not refused.successful and 'stiffness' in refused.reason
            assert node.set_parameters([RclpyParameter('stiffness', value=[40.0])])[0] \
                .successful
            assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS
            # Built from the values in force at configure, the one set meanwhile included.
            assert node.runtime.config['rate'] == 150.0
            assert node.runtime.config['stiffness'] == [40.0]
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown()
