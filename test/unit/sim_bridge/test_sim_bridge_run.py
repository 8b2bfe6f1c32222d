"""The bridge's run state in-process: pacing, faults, commands and peg metrics, fake clock.

The decisions (:mod:`sim_bridge.pacing`, :class:`FeedbackFaults`, :class:`CommandMatcher`,
:class:`PegCrossing`) are tested alone; :class:`BridgeRun` with the real simulator and a
clock the test moves, answering the joint states itself as the controller would.
"""

import math
from typing import List, Optional

import numpy as np
import pytest
import yaml

from sim_bridge.bridge_run import BridgeRun, TickState
from sim_bridge.commands import CommandMatcher
from sim_bridge.faults import BridgeFaults, FAULT_STREAM, FeedbackFaults
from sim_bridge.metrics import convex_hull, front_half_outside, PegCrossing
from sim_bridge.pacing import Lockstep, LockstepPacer, RealtimePacer
from sim_bridge.plant_config import plant_from_parameters
from sim_bridge.plant.sea import SEAParams

NAMES = [f'joint_{i:02d}' for i in range(1, 19)]
TICK = 10_000_000  # ns at 100 Hz


class FakeClock:
    """Wall time that moves only when the test says so."""

    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


class Output:
    """What a run sends, kept in order (the node publishes the same calls)."""

    def __init__(self) -> None:
        self.states: List[TickState] = []
        self.ticks: List[int] = []
        self.poses = 0
        self.left = 0
        self.lines: List[str] = []

    def joint_state(self, state: TickState) -> None:
        self.states.append(state)

    def tick(self, time_ns: int, poses: bool) -> None:
        self.ticks.append(time_ns)
        self.poses += poses

    def left_pegs(self) -> None:
        self.left += 1

    def log(self, level: str, text: str, throttle: bool = False) -> None:
        self.lines.append(f'{level}: {text}')


def make_run(params, mode='lockstep', clock=None, **kw):
    params = dict(params)
    for key in ('publish_rate', 'pose_rate', 'lockstep_timeout'):
        if key in params:  # the node's, not the plant's
            kw[key] = params.pop(key)
    plant = plant_from_parameters(params)
    out = Output()
    clock = clock or FakeClock()
    run = BridgeRun(plant.make_simulator(), plant, out, mode=mode, clock=clock, **kw)
    return run, out, clock


def answer_all(run, out, target, limit=10_000):
    """Act as a controller in lockstep: answer each new state at once; the clock stands still.

    A run that waited for an answer that never comes (a dropped tick) would stop here with
    the clock standing still: the loop's bound catches that.
    """
    answered = 0
    run.start()
    for _ in range(limit):
        if run.done:
            return
        if answered < len(out.states):
            state = out.states[answered]
            answered += 1
            run.on_command(NAMES, target, state.stamp_ns)
        else:
            run.on_timer()
    raise AssertionError('the run did not finish')


# ----------------------------------------------------------------------------- decisions
def test_realtime_pacer_catches_up_at_most_five_ticks_and_drops_the_rest():
    pacer = RealtimePacer(100.0)
    pacer.start(10.0)
    assert pacer.due(10.005, 0) == (0, 0)
    assert pacer.due(10.031, 0) == (3, 0)
    # A stall of 1 s: 100 ticks due, 5 run, 95 given up for good.
    assert pacer.due(11.031, 3) == (5, 95)
    assert pacer.dropped_ticks == 95
    assert pacer.due(11.031, 8) == (0, 0)
    assert pacer.due(11.041, 8) == (1, 0)


def test_realtime_pacer_measures_the_real_time_factor_over_the_recent_seconds():
    pacer = RealtimePacer(100.0)
    assert pacer.real_time_factor(0.0, 0) == (1.0, 0.0)
    pacer.start(0.0)
    ticks = 0
    # 20 s of a timer late by 0.1 s each time: 5 of the 10 due ticks run, 5 are dropped.
    for k in range(1, 201):
        due, _ = pacer.due(0.1 * k, ticks)
        ticks += due
    factor, window = pacer.real_time_factor(20.0, ticks)
    assert factor == pytest.approx(0.5, abs=0.02) and 5.0 <= window <= 5.6
    # On time again (a call every tick): the factor follows within the window.
    for k in range(2001, 3001):
        due, _ = pacer.due(0.01 * k, ticks)
        ticks += due
    assert pacer.real_time_factor(30.0, ticks)[0] == pytest.approx(1.0, abs=0.02)


def test_lockstep_pacer_decisions():
    pacer = LockstepPacer(timeout=0.5)
    pacer.published(20 * TICK, now=1.0)
    assert pacer.on_timer(1.2, commands_received=0) is Lockstep.REPUBLISH
    assert pacer.on_timer(1.2, commands_received=3) is Lockstep.NOTHING
    assert pacer.on_timer(1.6, commands_received=3) is Lockstep.MISS and pacer.misses == 1
    # A late answer to tick 19 is held as the fallback; a repeat of it is not.
    assert pacer.on_command(19 * TICK, sim_time_ns=20 * TICK) is Lockstep.HOLD
    assert pacer.on_command(19 * TICK, sim_time_ns=20 * TICK) is Lockstep.NOTHING
    assert pacer.on_command(20 * TICK, sim_time_ns=20 * TICK) is Lockstep.ADVANCE
    assert pacer.on_command(21 * TICK, sim_time_ns=20 * TICK) is Lockstep.NOTHING  # future
    pacer.published(None, now=2.0)  # a tick without a state: nobody will answer it
    assert pacer.on_timer(2.0, commands_received=3) is Lockstep.ADVANCE
    pacer.restart()
    pacer.published(0, now=3.0)
    assert pacer.on_command(0, sim_time_ns=0) is Lockstep.ADVANCE


def test_feedback_faults_delay_and_drop_with_the_seed():
    delayed = FeedbackFaults(BridgeFaults(delay_ticks=2), seed=0)
    assert [delayed.send(k) for k in range(5)] == [None, None, 0, 1, 2]
    delayed.restart()
    assert [delayed.send(k) for k in range(3)] == [None, None, 0]
    lossy = FeedbackFaults(BridgeFaults(drop_probability=0.3), seed=7)
    got = [lossy.send(k) for k in range(200)]
    rng = np.random.default_rng([7, FAULT_STREAM])
    assert got == [None if rng.random() < 0.3 else k for k in range(200)]
    assert lossy.dropped == got.count(None) and 40 < lossy.dropped < 80
    assert [FeedbackFaults(BridgeFaults(), 1).send(k) for k in range(3)] == [0, 1, 2]


def test_commands_by_name_and_the_reasons_for_rejecting_one():
    matcher = CommandMatcher(NAMES)
    now = np.zeros(18)
    m = matcher.match(['joint_05', 'joint_01', 'bogus'], [-0.3, 0.4, 9.0], now)
    assert m.command[0] == 0.4 and m.command[4] == -0.3 and np.count_nonzero(m.command) == 2
    assert np.array_equal(matcher.match([], [0.1] * 18, now).command, [0.1] * 18)
    # Every joint in joint order (the controller's commands), then in another order.
    every = [0.01 * k for k in range(18)]
    for _ in range(2):  # the first time, then from the cache
        assert np.array_equal(matcher.match(NAMES, every, now).command, every)
        assert np.array_equal(matcher.match(NAMES[::-1], every, now).command, every[::-1])
    assert matcher.match(NAMES, every[:-1] + [math.nan], now).reason == 'non_finite'
    for names, positions, reason in (([], [math.nan] * 18, 'non_finite'),
                                     ([], [0.1] * 17, 'bad_length'),
                                     (['joint_01'], [math.inf], 'non_finite'),
                                     (['joint_01'], [0.1, 0.2], 'bad_length'),
                                     (['bogus'], [0.1], 'unknown_names'),
                                     (['joint_01'], ['abc'], 'malformed')):
        m = matcher.match(names, positions, now)
        assert m.command is None and m.reason == reason, (names, positions, m)


def test_velocity_and_effort_commands_by_name_nan_or_absent_off():
    matcher = CommandMatcher(NAMES)
    now = np.zeros(18)
    m = matcher.match(NAMES, [0.1] * 18, now, [0.5] * 17 + [math.nan], [])
    assert np.array_equal(m.velocity[:17], [0.5] * 17) and math.isnan(m.velocity[17])
    assert np.all(np.isnan(m.effort))
    assert np.all(np.isnan(matcher.match([], [0.1] * 18, now).velocity))
    # Joints not named keep their velocity and effort commands; named ones take theirs.
    m2 = matcher.match(['joint_02', 'joint_01'], [0.2, 0.3], m.command, [], [1.0, -1.0],
                       m.velocity, m.effort)
    assert math.isnan(m2.velocity[0]) and math.isnan(m2.velocity[1])
    assert np.array_equal(m2.velocity[2:17], [0.5] * 15)
    assert (m2.effort[0], m2.effort[1]) == (-1.0, 1.0) and np.all(np.isnan(m2.effort[2:]))
    for velocities, efforts, reason in (([0.1] * 17, [], 'bad_length'),
                                        ([], [math.inf] * 18, 'non_finite'),
                                        ([-math.inf] * 18, [], 'non_finite')):
        m = matcher.match(NAMES, [0.1] * 18, now, velocities, efforts)
        assert m.command is None and m.reason == reason, (velocities, efforts, m)


def test_a_velocity_command_reaches_the_modules():
    run, _, clock = make_run({'publish_rate': 100.0}, mode='realtime')
    run.start()
    run.on_command(NAMES, [0.0] * 18, 0, [0.2] * 18, [math.nan] * 18)
    assert np.array_equal(run.sim.sea.velocity_command, [0.2] * 18)
    assert np.all(np.isnan(run.sim.sea.effort_command))
    run.on_command(NAMES, [0.0] * 18, 0)
    assert np.all(np.isnan(run.sim.sea.velocity_command))


def test_peg_crossing_decides_as_the_stopping_rule_does():
    # The crossing's own one-point test must agree with front_half_outside (fast mode's rule)
    # everywhere, the hull's edges included.
    rng = np.random.default_rng(3)
    pegs = rng.uniform(-1.0, 1.0, (25, 2))
    hull = convex_hull(pegs)
    bodies = rng.uniform(-0.3, 0.3, (19, 3))
    for offset in list(rng.uniform(-1.5, 1.5, (300, 2))) + [hull[0] - bodies[:9, :2].mean(0)]:
        moved = bodies + [offset[0], offset[1], 0.0]
        crossing = PegCrossing(pegs)
        assert crossing.update(0.0, moved) == front_half_outside(moved, hull)


def test_peg_crossing_front_half_rule_and_head_path():
    crossing = PegCrossing([(0.0, -1.0), (2.0, -1.0), (2.0, 1.0), (0.0, 1.0)])
    body = np.zeros((19, 3))
    body[:, 0] = np.linspace(1.9, 0.1, 19)
    assert not crossing.update(0.0, body)
    body[:, 0] += 0.6  # centroid of modules 1-9 at x = 2.1: out
    assert crossing.update(0.1, body) and crossing.left_at == 0.1
    assert not crossing.update(0.2, body)  # fires once
    assert crossing.head_path == pytest.approx(0.6)
    crossing.restart()
    body[:, 0] -= 3.0
    crossing.update(0.3, body)
    assert crossing.head_path == pytest.approx(0.6)  # the put-back is no travel
    assert not PegCrossing([(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)]).has_pegs  # collinear


# ----------------------------------------------------------------------------- runs
def test_lockstep_waits_for_each_stamped_command_and_ends_at_duration():
    target = [0.2] + [0.0] * 17
    run, out, _ = make_run({'duration': 0.5, 'publish_rate': 100.0})
    answer_all(run, out, target)
    # Every tick from 0 to 0.5 s, 10 ms apart, once each, none timed out.
    assert [s.stamp_ns for s in out.states] == [k * TICK for k in range(51)]
    assert run.misses == 0 and run.ticks == 50 and run.commands_received == 50
    assert out.states[-1].position[0] == pytest.approx(0.2, abs=0.05)
    assert '50 ticks, t = 0.500 s' in run.summary()


def test_lockstep_says_the_first_tick_again_until_answered_then_times_out():
    run, out, clock = make_run({'duration': 0.05, 'publish_rate': 100.0},
                               lockstep_timeout=0.1)
    run.start()
    for _ in range(3):
        clock.now += 0.05
        run.on_timer()
    # Before any command: tick 0 again and again, the very same state (noise drawn once).
    assert [s.stamp_ns for s in out.states] == [0] * 4
    assert all(s is out.states[0] for s in out.states)
    # Only ever answer tick 0: every later tick waits out the timeout, and a repeat of the
    # answer to tick 0 is not applied again.
    run.on_command(NAMES, [0.1] * 18, 0)
    while not run.done:
        run.on_command(NAMES, [0.1] * 18, 0)
        clock.now += 0.05
        run.on_timer()
    assert run.ticks == 5 and run.misses == 4
    assert '5 ticks' in run.summary() and '4 lockstep misses' in run.summary()
    assert any('advancing with the last one' in line for line in out.lines)


def test_realtime_runs_the_due_ticks_on_the_wall_clock():
    run, out, clock = make_run({'publish_rate': 100.0, 'pose_rate': 50.0}, mode='realtime')
    run.start()
    clock.now += 0.0301
    run.on_timer()
    assert run.ticks == 3 and out.ticks[-1] == 3 * TICK
    clock.now += 1.0  # the timer was late by a second: 5 ticks now, the rest dropped
    run.on_timer()
    assert run.ticks == 8 and run.dropped_ticks == 95
    # 3 ticks had run in the 1.03 s since the start: 0.03 times real time.
    assert any('running late: 0.03 times real time over the last 1.0 s, 95 ticks dropped'
               in line for line in out.lines), out.lines
    # Realtime takes any command at once; a bad one changes nothing and is counted.
    run.on_command(['joint_03'], [0.3], 0)
    run.on_command([], [math.nan] * 18, 0)
    assert run.sim.sea.command[2] == pytest.approx(0.3) and run.rejected == {'non_finite': 1}
    assert sum('first command 1.030 s after the first joint state' in line
               for line in out.lines) == 1
    assert out.poses == 2  # published at ticks 0, 3 and 8; poses on the even ones


def test_dropped_joint_states_follow_the_seed_and_lockstep_does_not_wait():
    run, out, _ = make_run({'duration': 0.4, 'seed': 7, 'publish_rate': 100.0,
                            'fault.drop_probability': 0.3,
                            'sea.effort_spike_probability': 0.05,
                            'sea.effort_spike_magnitude': 4.0})
    answer_all(run, out, [0.0] * 18)
    rng = np.random.default_rng([7, FAULT_STREAM])
    expected = [k * TICK for k in range(41) if not rng.random() < 0.3]
    assert [s.stamp_ns for s in out.states] == expected
    assert 6 <= 41 - len(expected) <= 20 and run.misses == 0
    assert f'{41 - len(expected)} joint states dropped' in run.summary()
    assert sorted(set(out.ticks))[-1] == 400_000_000 and len(set(out.ticks)) == 41  # /clock
    spikes = np.abs(np.array([s.effort for s in out.states])) > 3.0
    assert 0.01 < spikes.mean() < 0.12


def test_delayed_joint_states_and_a_stalled_joint():
    run, out, _ = make_run({'duration': 0.5, 'publish_rate': 100.0, 'fault.delay_ticks': 3,
                            'fault.stall_joint': 'joint_03', 'fault.stall_start': 0.0})
    answer_all(run, out, [0.3] * 18)
    # Measured at 0 .. 0.47 s, sent 3 ticks late; /clock reached 0.5 s.
    assert [s.stamp_ns for s in out.states] == [k * TICK for k in range(48)]
    assert out.ticks[-1] == 500_000_000 and run.misses == 0
    last = out.states[-1]
    motor = np.array(last.position) + np.array(last.effort) / SEAParams().stiffness
    assert 0.2 < last.position[0] < 0.31 and 0.2 < last.position[1] < 0.31
    assert abs(motor[2]) < 0.01  # joint 3's motor never moved (sensor noise aside)
    assert abs(last.position[2]) > 0.01  # though its neighbours drag the joint along


def test_restart_makes_time_jump_back_and_the_duration_counts_from_it():
    run, out, _ = make_run({'duration': 0.2, 'publish_rate': 100.0, 'fault.restart_at': 0.3})
    answer_all(run, out, [0.4] * 18)
    stamps = [s.stamp_ns for s in out.states]
    jump = next(i for i in range(1, len(stamps)) if stamps[i] < stamps[i - 1])
    assert stamps[:jump] == [k * TICK for k in range(30)]
    assert stamps[jump:] == [k * TICK for k in range(21)]
    assert run.restarts == 1 and run.misses == 0 and '1 restarts' in run.summary()
    assert any('restarting the simulation at t = 0.300 s' in line for line in out.lines)
    assert np.ptp(out.states[jump - 1].position) < 0.2 and out.states[jump - 1].position[0] > 0.2
    assert np.allclose(out.states[jump].position, 0.0, atol=1e-9)  # back at the start pose


def test_left_pegs_is_sent_once_and_ends_the_run(tmp_path):
    # Pegs ahead of the snake only: its front half is outside their hull from the start.
    scenario = tmp_path / 'ahead.yaml'
    scenario.write_text(yaml.safe_dump({
        'robot': 'snake', 'duration': 30.0, 'stop_when_out_of_pegs': True,
        'terrain': [{'type': 'peg_grid', 'origin': [1.0, -0.3], 'spacing': 0.3,
                     'counts': [3, 3], 'radius': 0.02}]}))
    finished = []
    run, out, _ = make_run({'scenario': str(scenario)}, on_finish=lambda: finished.append(1))
    answer_all(run, out, [0.0] * 18)
    assert out.left == 1 and finished == [1] and run.left_pegs_at == pytest.approx(0.02)
    assert any('the front half left the pegs at t = 0.020 s' in line for line in out.lines)
    assert 'left the pegs: t = 0.020 s' in run.summary()


def test_hexapod_scenario_runs_by_its_joint_names():
    run, out, _ = make_run({'scenario': 'fig9_platform', 'duration': 0.3,
                            'publish_rate': 100.0})
    names = [f'leg{i}_{j}' for i in range(1, 7) for j in ('yaw', 'pitch1', 'pitch2')]
    nominal = [0.0, -0.6, 0.6] * 6
    run.start()
    while not run.done:
        run.on_command(names, nominal, out.states[-1].stamp_ns)
    assert run.plant.robot == 'hexapod' and run.ticks == 30
    assert out.states[-1].position == pytest.approx(nominal, abs=0.1)


def test_two_seeded_lockstep_runs_are_identical_and_another_seed_differs():
    def record(seed: int) -> Optional[np.ndarray]:
        run, out, _ = make_run({'scenario': 'fig3b_random_pegs', 'seed': seed,
                                'duration': 0.3, 'publish_rate': 100.0,
                                'sea.effort_noise_std': 0.02})
        run.start()
        while not run.done:
            # A travelling wave, a function of the tick: what a controller would send.
            t = out.states[-1].stamp_ns * 1e-9
            run.on_command(NAMES, [0.5 * math.sin(2.0 * t - 0.6 * i) for i in range(18)],
                           out.states[-1].stamp_ns)
        run.sim.close()
        return np.array([s.position + s.effort for s in out.states])

    a, b, c = record(3), record(3), record(4)
    assert np.array_equal(a, b) and a.shape == (31, 36)
    assert np.ptp(a[:, 0]) > 0.05
    assert not np.array_equal(a[:, 18:], c[:, 18:])  # other pegs, other noise
