"""The controller node across processes: commands, bad input, goals, clean exit."""

import numpy as np
import pytest
from ros_probe import CONFIG, good_state, NAMES, Probe, stamp_ns
from sensor_msgs.msg import JointState
from shape_compliance_msgs.msg import GaitGoal

from shape_compliance.experiments.launch import executable, ProcessGroup


@pytest.fixture
def controller(ros_env, tmp_path):
    with ProcessGroup(ros_env, tmp_path) as group:
        group.start('controller', [executable('controller'), '--ros-args',
                                   '--params-file', CONFIG, '-p', 'rate:=200.0'])
        probe = Probe()
        try:
            yield group, probe
        finally:
            probe.close()


def test_commands_follow_the_shape_and_bad_input_is_rejected(controller):
    group, probe = controller
    pub = probe.joints
    assert probe.wait_for(lambda: len(probe.states) > 20, 60.0,
                          lambda: pub.publish(good_state())), group.log('controller')
    first = probe.commands[-1]
    assert list(first.name) == NAMES
    assert len(probe.arrays[-1].data) == 18
    nominal = np.asarray(probe.states[-1].nominal)

    bad = [JointState(name=NAMES[:-1], position=[0.0] * 17, velocity=[0.0] * 17,
                      effort=[5.0] * 17),                                      # missing name
           JointState(name=NAMES[:-1] + ['intruder'], position=[0.0] * 18,
                      velocity=[0.0] * 18, effort=[5.0] * 18),                 # unknown name
           JointState(name=NAMES, position=[0.0] * 18, effort=[5.0] * 17),    # lengths
           JointState(name=NAMES[:1] * 18, position=[0.0] * 18, effort=[5.0] * 18),
           JointState(name=NAMES, position=[0.0] * 18, effort=[float('nan')] * 18),
           JointState(name=NAMES, position=[0.0] * 18, effort=[float('inf')] * 18)]
    count = len(probe.states)

    def publish_bad():
        for msg in bad:
            pub.publish(msg)

    # Still running: it keeps publishing while the bad messages keep coming.
    assert probe.wait_for(lambda: len(probe.states) > count + 50, 60.0, publish_bad), \
        group.log('controller')
    for state in probe.states[count:]:
        assert np.allclose(state.desired, nominal, atol=1e-9), 'a bad message was integrated'
    for cmd in probe.commands:
        assert np.all(np.isfinite(cmd.position)) and np.all(np.abs(cmd.position) <= 1.57)
    assert 'rejected joint state' in group.log('controller')

    # A real torque pattern is integrated: the amplitude falls under a flattening load.
    count = len(probe.states)
    basis = np.sin(1.5 * np.linspace(0, 2 * np.pi, 18))
    load = JointState(name=NAMES, position=[0.0] * 18, velocity=[0.0] * 18,
                      effort=list(2.0 * basis))
    flattened = np.hypot(nominal[1], nominal[2]) - 0.05
    assert probe.wait_for(
        lambda: len(probe.states) > count and
        np.hypot(*probe.states[-1].desired[1:3]) < flattened,
        60.0, lambda: pub.publish(load)), group.log('controller')


def test_goals_are_checked_against_the_envelope(controller):
    group, probe = controller
    pub = probe.joints
    assert probe.wait_for(lambda: len(probe.states) > 5, 60.0, lambda: pub.publish(good_state()))
    probe.goals.publish(GaitGoal(amplitude=5.0, spatial_frequency=1.5))
    assert probe.wait_for(lambda: len(probe.status) == 1, 60.0, lambda: pub.publish(good_state()))
    assert not probe.status[0].accepted and 'amplitude' in probe.status[0].reason
    probe.goals.publish(GaitGoal(amplitude=float('nan'), spatial_frequency=1.5))
    probe.goals.publish(GaitGoal(amplitude=0.5, spatial_frequency=1.5, shape_family='windows'))
    probe.goals.publish(GaitGoal(amplitude=0.5, spatial_frequency=1.5, temporal_frequency=50.0))
    probe.goals.publish(GaitGoal(amplitude=0.5, spatial_frequency=1.5))
    assert probe.wait_for(lambda: len(probe.status) == 5, 60.0, lambda: pub.publish(good_state()))
    verdicts = [(s.accepted, s.reason) for s in probe.status]
    assert [v[0] for v in verdicts] == [False, False, False, False, True], verdicts
    assert 'non-finite' in verdicts[1][1] and 'family' in verdicts[2][1]
    assert 'temporal_frequency' in verdicts[3][1]
    # The accepted goal is ramped to (0.5 rad at 0.5 rad/s from 0.8 takes 0.6 s).
    assert probe.wait_for(lambda: abs(np.hypot(*probe.states[-1].nominal[1:]) - 0.5) < 1e-6,
                          60.0, lambda: pub.publish(good_state())), group.log('controller')
    assert 'rejected gait goal' in group.log('controller')


@pytest.mark.parametrize('sig', ['SIGINT', 'SIGTERM'])
def test_clean_exit_on_signal(controller, sig):
    import signal
    group, probe = controller
    assert probe.wait_for(lambda: len(probe.states) > 5, 60.0,
                          lambda: probe.joints.publish(good_state()))
    proc = group.procs['controller']
    proc.send_signal(getattr(signal, sig))
    # A bound on the wait, not a timing claim: a hung executor never exits.
    code = proc.wait(timeout=60.0)
    assert code == 0, group.log('controller')


def test_misconfiguration_fails_at_start_naming_the_parameter(ros_env, tmp_path):
    with ProcessGroup(ros_env, tmp_path) as group:
        group.start('controller', [executable('controller'), '--ros-args',
                                   '-p', 'shape_family:=nonsense'])
        assert group.wait('controller', 60.0) == 2
        assert "parameter 'shape_family'" in group.log('controller')


def test_deadline_thread_commands_decimates_telemetry_and_exits_cleanly(ros_env, tmp_path):
    import signal
    with ProcessGroup(ros_env, tmp_path) as group:
        group.start('controller', [executable('controller'), '--ros-args',
                                   '--params-file', CONFIG, '-p', 'rate:=200.0',
                                   '-p', 'trigger:=deadline', '-p', 'shape_state_decimation:=4',
                                   '-p', 'commands_array_decimation:=0',
                                   '-p', 'command_history_depth:=100'])
        probe = Probe()
        try:
            assert probe.wait_for(lambda: len(probe.states) > 12, 60.0,
                                  lambda: probe.joints.publish(good_state())), \
                group.log('controller')
            # The two topics arrive on their own: until the commands have caught up with the
            # newest state taken here.
            newest = stamp_ns(probe.states[-1].header.stamp)
            assert probe.wait_for(lambda: probe.commands and max(
                stamp_ns(c.header.stamp) for c in probe.commands) >= newest, 60.0), \
                group.log('controller')
            assert not probe.arrays
            commands = [stamp_ns(c.header.stamp) for c in probe.commands]
            states = [stamp_ns(s.header.stamp) for s in probe.states if
                      commands[0] < stamp_ns(s.header.stamp) <= newest]
            assert set(states) <= set(commands)
            # Every fourth tick's state, and every tick commanded in between.
            between = [sum(1 for c in commands if a < c <= b)
                       for a, b in zip(states, states[1:])]
            assert between and set(between) == {4}, between
            assert all(np.all(np.isfinite(c.position)) for c in probe.commands)
            proc = group.procs['controller']
            proc.send_signal(signal.SIGTERM)
            assert proc.wait(timeout=60.0) == 0, group.log('controller')
            assert 'trigger deadline' in group.log('controller')
        finally:
            probe.close()


@pytest.mark.parametrize('arguments, message', [
    (['use_sim_time:=true'], "parameter 'trigger': 'deadline' runs on the steady clock"),
    (['rate:=1000.0', 'deadline_spin_us:=1000'],
     "parameter 'deadline_spin_us': must be less than one period (1000 us at rate 1000 Hz)")])
def test_a_deadline_thread_refuses_sim_time_and_a_whole_period_of_spin(
        ros_env, tmp_path, arguments, message):
    with ProcessGroup(ros_env, tmp_path) as group:
        group.start('controller', [executable('controller'), '--ros-args', '-p',
                                   'trigger:=deadline',
                                   *[arg for value in arguments for arg in ('-p', value)]])
        assert group.wait('controller', 60.0) == 2
        assert message in group.log('controller')
