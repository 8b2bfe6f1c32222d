"""The rules around the control loop, in-process with injected time (no ROS).

The input gate, the watchdog, the goal envelope, the tick clock and the loop's health, each
alone; the cross-process tests (test_controller_node, test_hardening_*) keep one case per
behaviour for the wiring.
"""

import dataclasses
import math

import numpy as np
import pytest

from shape_compliance.control.factory import build_controller
from shape_compliance.gait import GaitParameters
from shape_compliance.supervision.goal_envelope import GoalEnvelope
from shape_compliance.supervision.input_gate import JointStateGate
from shape_compliance.supervision.log_throttle import LogThrottle
from shape_compliance.supervision.loop_health import Level, loop_health, LoopSnapshot
from shape_compliance.supervision.tick_clock import TickClock
from shape_compliance.supervision.unanswered import UnansweredRequests
from shape_compliance.supervision.watchdog import FeedbackWatchdog

INF, NAN = math.inf, math.nan
NAMES = [f'joint_{i:02d}' for i in range(1, 19)]
MS = 1_000_000   # ns


def hostile_joint_states():
    """(names, efforts, reason) of every kind of bad joint state."""
    z = [0.0] * 18
    yield NAMES, [NAN] * 18, 'non_finite'
    yield NAMES, [INF] + z[1:], 'non_finite'
    yield NAMES, [-INF] * 18, 'non_finite'
    yield NAMES, [1e300] * 18, 'non_finite'
    yield NAMES, [2e4] * 18, 'non_finite'
    yield NAMES, [], 'bad_length'
    yield NAMES, z[:5], 'bad_length'
    yield [], [], 'missing_names'
    yield NAMES[:9], z[:9], 'missing_names'
    yield NAMES[:-1] + ['joint_99'], z, 'unknown_names'
    yield NAMES[:-1] + NAMES[:1], z, 'duplicate_names'
    yield ['x'] * 18, z, 'duplicate_names'


def test_the_gate_rejects_every_bad_joint_state_and_counts_it_by_reason():
    logged = []
    gate = JointStateGate(NAMES, on_reject=lambda reason, detail: logged.append(reason))
    cases = list(hostile_joint_states())
    for _ in range(10):
        for names, effort, _reason in cases:
            assert gate.admit(names, effort) is None
    expected = {}
    for _names, _effort, reason in cases:
        expected[reason] = expected.get(reason, 0) + 10
    assert gate.rejected == expected
    assert (gate.received, gate.accepted) == (10 * len(cases), 0)
    assert len(logged) == 10 * len(cases)


def test_the_gate_orders_a_permuted_message_by_the_configured_names():
    gate = JointStateGate(NAMES)
    rng = np.random.default_rng(0)
    perm = rng.permutation(18)
    names = [NAMES[i] for i in perm]
    effort = [float(i) for i in perm]             # joint i carries effort i
    values, order = gate.admit(names, effort)
    assert np.array_equal(values, np.arange(18.0))
    positions = gate.start_positions([10.0 + i for i in perm], order, 18)
    assert np.array_equal(positions, 10.0 + np.arange(18.0))
    assert gate.start_positions([NAN] * 18, order, 18) is None
    assert gate.start_positions([0.0] * 17, order, 18) is None
    assert gate.rejected == {'bad_position': 2}
    assert (gate.received, gate.accepted) == (1, 1)


def test_extra_joints_pass_only_when_allowed_and_the_rule_change_is_seen():
    gate = JointStateGate(NAMES)
    names, effort = NAMES + ['gripper'], [1.0] * 18 + [99.0]
    assert gate.admit(names, effort) is None
    gate.allow_extra_joints = True
    values, _ = gate.admit(names, effort)
    assert np.array_equal(values, np.ones(18))
    gate.allow_extra_joints = False              # the cached order is not trusted again
    assert gate.admit(names, effort) is None
    assert gate.rejected == {'unknown_names': 2}


def test_the_watchdog_trips_once_on_stale_feedback_and_recovers():
    period = 0.005
    dog = FeedbackWatchdog(5, 'nominal')
    assert dog.age(0) == INF
    assert dog.update(0, period) is True            # no feedback yet: stale
    dog.feed(10 * MS)
    assert dog.update(10 * MS, period) is False     # fresh again
    assert dog.update(35 * MS, period) is None       # 25 ms old: exactly 5 periods, not stale
    assert dog.update(36 * MS, period) is True
    assert dog.update(100 * MS, period) is None      # still stale: no second trip
    assert (dog.stale, dog.trips, dog.holding) == (True, 2, False)
    assert dog.age(100 * MS) == pytest.approx(0.090)
    dog.action = 'hold'
    assert dog.holding
    dog.feed(101 * MS)
    assert dog.update(102 * MS, period) is False and not dog.holding
    dog.reset()
    assert (dog.trips, dog.stale, dog.feedback_ns) == (0, False, None)
    with pytest.raises(ValueError, match='nominal'):
        dog.action = 'sleep'


def test_the_tick_clock_steps_caps_and_reports_a_jump_backwards():
    clock = TickClock(0.005)
    assert clock.step(1000 * MS) == 0.005            # the first tick takes one period
    assert clock.step(1005 * MS) == pytest.approx(0.005)
    assert clock.step(1005 * MS) is None             # the same time again: no tick
    assert clock.step(2000 * MS) == pytest.approx(0.025)   # capped at five periods
    assert not clock.jumped
    assert clock.step(500 * MS) == 0.005 and clock.jumped
    assert clock.step(505 * MS) == pytest.approx(0.005) and not clock.jumped
    lockstep = TickClock(0.005, lockstep=True)
    lockstep.step(0)
    assert lockstep.step(100 * MS) == pytest.approx(0.1)     # no cap in lockstep


ENVELOPE = GoalEnvelope('serpenoid', 0, max_amplitude=1.2, max_offset=0.8,
                        max_spatial_frequency=4.0, max_temporal_frequency=3.0,
                        position_limit=1.57, velocity_limit=6.0)


@pytest.mark.parametrize('goal, family, words', [
    (GaitParameters(0.0, NAN, 1.5, 0.0), '', 'non-finite'),
    (GaitParameters(0.0, 0.5, INF, 0.0), '', 'non-finite'),
    (GaitParameters(0.0, 0.5, 1.5, -1e9), '', 'temporal_frequency'),
    (GaitParameters(0.0, 0.5, 1.5, 1e300), '', 'temporal_frequency'),
    (GaitParameters(0.0, -0.5, 1.5, 0.0), '', 'amplitude -0.5 not in [0, 1.2]'),
    (GaitParameters(0.0, 0.5, -1.5, 0.0), '', 'spatial_frequency'),
    (GaitParameters(0.0, 1e6, 1.5, 0.0), '', 'amplitude'),
    (GaitParameters(5.0, 0.5, 1.5, 0.0), '', '|offset| 5.0 > 0.8'),
    (GaitParameters(0.0, 0.5, 1.5, 0.0), 'hexapod_legs', "family 'hexapod_legs'"),
    (GaitParameters(0.0, 0.5, 1.5, 0.0, (0.5, 0.5)), '', '2 window amplitudes for 0'),
    (GaitParameters(0.7, 1.0, 1.5, 0.0), '', 'exceeds the joint limit'),
])
def test_the_envelope_rejects_a_goal_with_the_reason(goal, family, words):
    assert words in ENVELOPE.check(goal, family)


def test_the_envelope_accepts_goals_inside_and_reads_its_parameters():
    assert ENVELOPE.check(GaitParameters(0.1, 0.5, 1.5, 1.0), 'serpenoid') == ''
    slow = dataclasses.replace(ENVELOPE, velocity_limit=2.0)
    assert 'peak joint speed 2.900 rad/s exceeds the velocity limit 2.0' in \
        slow.check(GaitParameters(0.0, 1.0, 1.5, 2.9))
    ctl = build_controller({'shape_family': 'windows', 'window_travel': True,
                            'window_count': 3})
    values = {'max_amplitude': 1.2, 'max_offset': 0.8, 'max_spatial_frequency': 4.0,
              'max_temporal_frequency': 3.0}
    env = GoalEnvelope.from_parameters(values, 'windows', ctl.shape.n_windows,
                                       float(np.min(ctl.limits.position_upper)),
                                       float(ctl.limits.velocity))
    assert env.check(GaitParameters(0.0, 0.5, 1.5, 1.0, (0.3, 0.4, 0.5))) == ''
    assert 'window amplitudes must be in' in env.check(
        GaitParameters(0.0, 0.5, 1.5, 1.0, (0.3, 1.4, 0.5)))


def _snapshot(**changes):
    base = dict(family='serpenoid', active=True, started=True, stale=False, input_age=0.002,
                watchdog_trips=0, rejected_commands=0, tuning_running=False, received=10,
                accepted=8, rejected={'non_finite': 2}, timing={'late_share': 0.0})
    base.update(changes)
    return LoopSnapshot(**base)


@pytest.mark.parametrize('changes, level, message', [
    ({}, Level.OK, 'running'),
    ({'active': False}, Level.OK, 'inactive'),
    ({'started': False}, Level.WARN, 'waiting for joint states'),
    ({'stale': True}, Level.WARN, 'joint states stale (watchdog)'),
    ({'timing': {'late_share': 0.01}}, Level.WARN, 'loop late'),
    ({'behind': 'behind: 825 ticks of 1000', 'timing': {'late_share': 0.01}}, Level.WARN,
     'behind: 825 ticks of 1000'),
    ({'rejected_commands': 1, 'stale': True}, Level.ERROR, 'non-finite command held back'),
])
def test_the_loop_health_level_and_message(changes, level, message):
    got_level, got_message, _ = loop_health(_snapshot(**changes))
    assert (got_level, got_message) == (level, message)


def test_the_loop_health_values_count_every_rejection():
    _, _, values = loop_health(_snapshot(rejected={'non_finite': 2, 'goal': 3},
                                         input_age=INF, stale=True, watchdog_trips=1))
    values = dict(values)
    assert values['rejected_non_finite'] == '2' and values['rejected_goal'] == '3'
    assert values['rejected_total'] == '5'
    assert values['late_share'] == '0.000' and values['input_age_ms'] == 'inf'
    assert (values['watchdog'], values['watchdog_trips']) == ('tripped', '1')
    assert (values['joint_states_received'], values['joint_states_accepted']) == ('10', '8')


def test_ten_thousand_hostile_messages_never_reach_the_command():
    """The gate in front of a real controller: only good states are integrated."""
    ctl = build_controller({'joint_velocity_limit': 6.0})
    gate = JointStateGate(NAMES)
    hostile = list(hostile_joint_states())
    rng = np.random.default_rng(1)
    effort = np.zeros(18)
    previous = ctl.step(0.005, effort).command
    for k in range(10_000):
        names, values, _ = hostile[k % len(hostile)]
        assert gate.admit(names, values) is None
        if k % 100 == 0:                              # a good state now and then
            admitted = gate.admit(NAMES, list(rng.normal(0.0, 0.2, 18)))
            effort = admitted[0]
        command = ctl.step(0.005, effort).command
        assert np.all(np.isfinite(command)) and np.all(np.abs(command) <= 1.57)
        assert np.all(np.abs(command - previous) <= 6.0 * 0.005 + 1e-12)
        previous = command
    assert gate.received == 10_100 and gate.accepted == 100
    assert sum(gate.rejected.values()) == 10_000
    assert ctl.rejected_commands == 0


def test_twenty_percent_dropped_joint_states_never_trip_a_ten_period_watchdog():
    rng = np.random.default_rng(0)
    period_ns = 5 * MS
    dog = FeedbackWatchdog(10)
    dog.feed(0)
    for tick in range(1, 20_000):                    # 100 s at 200 Hz, a state per tick
        now = tick * period_ns
        if rng.random() >= 0.2:
            dog.feed(now)
        assert dog.update(now, 0.005) is None, f'tripped at tick {tick}'
    assert dog.trips == 0


def test_a_request_unanswered_past_the_limit_is_handed_back_once():
    calls = UnansweredRequests(2 * 1000 * MS)
    calls.sent('first', 'goal A', 0)
    calls.sent('second', 'goal B', 1000 * MS)
    assert calls.overdue(2000 * MS) == []             # exactly at the limit: still waiting
    assert calls.overdue(2001 * MS) == [('first', 'goal A')]
    assert calls.overdue(2500 * MS) == []             # handed back once, then forgotten
    assert not calls.answered('first')               # a late answer to it is ignored
    calls.sent('first again', 'goal A', 2500 * MS)
    assert calls.answered('second') and len(calls) == 1
    assert calls.overdue(10_000 * MS) == [('first again', 'goal A')]
    assert calls.resent == 2 and len(calls) == 0
    with pytest.raises(ValueError):
        UnansweredRequests(0)


def test_the_log_throttle_lets_one_line_a_period_through_and_counts_the_rest():
    throttle = LogThrottle(2000 * MS)
    assert throttle.admit(0) == 0
    assert [throttle.admit(t * MS) for t in (1, 500, 1999)] == [None, None, None]
    assert throttle.admit(2000 * MS) == 3                # the lines held back since
    assert throttle.admit(2001 * MS) is None
    assert throttle.admit(10_000 * MS) == 1
    with pytest.raises(ValueError):
        LogThrottle(0)
