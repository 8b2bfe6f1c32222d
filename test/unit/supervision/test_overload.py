"""The overload rule: behind or not from counts and clocks, the time split only once behind."""

import pytest

from shape_compliance.supervision.overload import OverloadMonitor


def test_a_loop_that_keeps_up_is_only_counted():
    monitor = OverloadMonitor(rate=1000.0)
    assert monitor.report(0.0, 100.0, 0, 0) == ''   # the first report opens a window
    assert monitor.report(1.0, 101.0, 1000, 1000) == '' and not monitor.profiling
    values = dict(monitor.values)
    assert values == {'achieved_rate_hz': '1000.0', 'joint_state_rate_hz': '1000.0',
                      'real_time_factor': '1.000'}
    # On a timer, joint states at twice the control rate are not owed a tick each.
    assert monitor.report(2.0, 102.0, 1990, 3000) == ''


def test_a_loop_that_was_not_running_is_no_evidence():
    monitor = OverloadMonitor(rate=1000.0)
    monitor.report(0.0, 0.0, 0, 0, running=False)
    assert monitor.report(1.0, 1.0, 0, 0, running=False) == ''   # waiting for joint states
    assert monitor.report(2.0, 2.0, 1000, 1000) == ''


def test_fewer_ticks_than_joint_states_is_behind_then_the_time_is_split():
    monitor = OverloadMonitor(rate=1000.0, lockstep=True)
    monitor.report(0.0, 0.0, 0, 0)
    line = monitor.report(1.0, 1.0, 825, 1000)
    assert line.startswith('behind: 825 ticks of 1000 due in 1.00 s (825 Hz of 1000')
    assert 'wall time' not in line   # nothing was timed in that window
    assert monitor.profiling and monitor.behind == line
    # The loop times its parts while profiling: 0.3 s callbacks, 0.4 s ticks, 0.1 s publish.
    for part, seconds in (('callback', 0.3), ('tick', 0.4), ('publish', 0.1)):
        monitor.add(part, seconds)
    line = monitor.report(2.0, 2.0, 1650, 2000)
    assert 'wall time: callback 30 %, tick 40 %, publish 10 %, outside 20 %' in line
    shares = {k: float(v) for k, v in monitor.values if k.startswith('time_')}
    assert shares == pytest.approx({'time_callback_share': 0.3, 'time_tick_share': 0.4,
                                    'time_publish_share': 0.1, 'time_outside_share': 0.2})
    # Keeping up again: no more timing.
    assert monitor.report(3.0, 3.0, 2650, 3000) == '' and not monitor.profiling
    # A paused source owes nothing in lockstep.
    assert monitor.report(4.0, 4.0, 2650, 3000) == ''


def test_missed_ticks_on_sim_time_count_against_the_node_clock():
    # Sim time at half of real time: 0.5 sim s per wall s, 500 ticks due and run.
    monitor = OverloadMonitor(rate=1000.0)
    monitor.report(0.0, 0.0, 0, 0)
    assert monitor.report(0.5, 1.0, 500, 500) == ''
    assert dict(monitor.values)['real_time_factor'] == '0.500'
    # Ticks missed while no joint state came at all (a timer loop starved of CPU).
    assert monitor.report(1.0, 2.0, 700, 500).startswith('behind: 200 ticks of 500 due')


def test_a_clock_that_went_back_is_no_window():
    monitor = OverloadMonitor(rate=200.0)
    monitor.report(50.0, 10.0, 10_000, 10_000)
    assert monitor.report(0.1, 11.0, 10_020, 10_020) == ''   # the bridge restarted
    assert monitor.values == [] and not monitor.profiling
    assert monitor.report(1.1, 12.0, 10_220, 10_220) == ''
