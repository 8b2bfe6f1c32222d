"""Unit tests of the series-elastic module model (numpy only, no physics engine).

A one-joint plant stands in for PyBullet where the loop must be closed: a link of inertia
``I`` under the spring torque, integrated like Bullet does (semi-implicit Euler).
"""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from sim_bridge.plant.sea import (CONTROL_STRATEGIES, FirmwareLoop, LoopGains, SEAParams,
                                  SeriesElasticActuators)

DT = 1e-3


def quiet(**kw) -> SEAParams:
    """Parameters without sensor noise, so that efforts are exact."""
    return SEAParams(effort_noise_std=0.0, **kw)


def settle(sea: SeriesElasticActuators, inertia: float = 2e-3, load: float = 0.0,
           seconds: float = 6.0):
    """Close the loop over a one-joint link with a constant external torque ``load``."""
    q, qd = np.zeros(sea.n), np.zeros(sea.n)
    for _ in range(int(seconds / sea.dt)):
        tau = sea.update(q, qd)
        qd = qd + sea.dt * (tau + load) / inertia
        q = q + sea.dt * qd
    return q, qd


def test_defaults_are_the_sources_values():
    """setSEASnakeGains_Default.m: 48 V, 349:1 at 0.75, 69.9 ohm, 0.0374 N m/A, 225 rpm/V."""
    p = SEAParams()
    assert p.control_strategy == 'strategy3'
    assert p.stiffness == 10.0
    assert p.torque_limit == pytest.approx(6.72, abs=5e-3)
    assert p.no_load_speed == pytest.approx(3.24, abs=5e-3)  # 30.9 rpm
    assert p.velocity_ff == pytest.approx(1.0 / p.no_load_speed)
    assert p.torque_ff == pytest.approx(1.0 / p.torque_limit)
    assert (p.strategy3_kp, p.strategy3_ki, p.strategy3_i_clamp) == (5.0, 2.0, 0.5)
    assert (p.velocity_kp, p.velocity_i_clamp, p.velocity_dead_zone) == (0.1, 0.2, 0.01)
    assert p.velocity_ki == pytest.approx(0.1)  # 0.0001 per 1 kHz sample
    assert (p.torque_kp, p.torque_dead_zone) == (0.75, 0.01)
    assert p.torque_kd == pytest.approx(1e-3)  # 1 per sample
    # Output low-pass gains per 1 kHz sample: 0.5 (velocity) and 0.15 (torque).
    assert 1.0 - math.exp(-1e-3 / p.velocity_lowpass) == pytest.approx(0.5)
    assert 1.0 - math.exp(-1e-3 / p.torque_lowpass) == pytest.approx(0.15)
    assert (p.strategy4_kp, p.strategy4_kd, p.strategy4_max_effort) == (10.0, 0.03, 12.0)


def test_effort_is_spring_torque_exactly():
    sea = SeriesElasticActuators(3, quiet(), DT)
    sea.set_command([0.3, -0.2, 0.1])
    q = np.array([0.01, -0.02, 0.03])
    for _ in range(50):
        sea.update(q, np.zeros(3))
    expected = sea.stiffness * (sea.motor_positions - q)
    assert np.array_equal(sea.measured_effort(q), expected)
    assert np.array_equal(sea.spring_torque(q), expected)


@pytest.mark.parametrize('strategy', ['strategy3', 'strategy4'])
def test_output_loop_reaches_the_command(strategy):
    sea = SeriesElasticActuators(2, quiet(control_strategy=strategy), DT)
    sea.set_command([0.2, -0.1])
    q, qd = settle(sea)
    # strategy 3's integral term leaves a slow tail of about 1 % of the step.
    assert np.allclose(q, [0.2, -0.1], rtol=0.02, atol=1e-3)
    assert np.all(np.abs(qd) < 1e-2)


def test_strategy3_holds_the_output_under_load():
    """The position loop closes on the output: a load deflects the spring, not the output."""
    load = 2.0
    sea = SeriesElasticActuators(1, quiet(), DT)
    q, _ = settle(sea, load=-load, seconds=10.0)
    assert abs(q[0]) < 2e-3
    assert sea.measured_effort(q)[0] == pytest.approx(load, rel=0.01)
    servo = SeriesElasticActuators(1, quiet(control_strategy='motor_servo'), DT)
    q_servo, _ = settle(servo, load=-load, seconds=10.0)
    # The motor servo holds the motor: the output sags by the spring's deflection.
    assert q_servo[0] == pytest.approx(-load / servo.params.stiffness, rel=0.02)


def test_strategy4_is_a_virtual_spring_of_the_position_gain():
    p = quiet(control_strategy='strategy4')
    for load in (0.5, 1.0, 2.0):
        sea = SeriesElasticActuators(1, p, DT)
        q, _ = settle(sea, load=-load, seconds=10.0)
        # Stiffness seen at the output is the position Kp, not the spring's k.
        assert load / -q[0] == pytest.approx(p.strategy4_kp, rel=0.05)


def test_motor_speed_is_limited_by_back_emf():
    p = quiet(strategy3_kd=0.0)
    sea = SeriesElasticActuators(1, p, DT)
    sea.set_command([1.5])
    # An output that follows the motor exactly: no spring load, full PWM.
    for _ in range(300):
        sea.update(sea.motor_positions, sea.motor_velocities)
    assert sea.motor_velocities[0] == pytest.approx(p.no_load_speed, rel=1e-3)


@pytest.mark.parametrize('strategy', ['strategy3', 'strategy4'])
def test_effort_never_exceeds_the_torque_limit_at_a_stall(strategy):
    """Against a blocked output the motor winds the spring only up to its peak torque."""
    p = quiet(control_strategy=strategy)
    sea = SeriesElasticActuators(2, p, DT)
    sea.set_command([1.5, -1.5])
    blocked = np.zeros(2)
    worst = 0.0
    for _ in range(4000):
        sea.update(blocked, blocked)
        worst = max(worst, float(np.abs(sea.measured_effort(blocked)).max()))
    assert worst <= p.torque_limit * 1.001
    if strategy == 'strategy3':
        assert worst > 0.95 * p.torque_limit


def test_stiffness_is_identified_from_a_torque_step():
    """As in the lab: step the load, read deflection from the two encoders, fit k."""
    k_true = 10.0
    sea = SeriesElasticActuators(1, quiet(stiffness=k_true), DT)
    loads = np.array([0.5, 1.0, 1.5, 2.0])
    deflections = []
    q, qd = np.zeros(1), np.zeros(1)
    for load in loads:
        for _ in range(6000):
            tau = sea.update(q, qd)
            qd = qd + DT * (tau - load) / 2e-3
            q = q + DT * qd
        deflections.append(sea.motor_positions[0] - q[0])
    k_fit = float(np.polyfit(np.array(deflections), loads, 1)[0])
    assert k_fit == pytest.approx(k_true, rel=0.02)


def test_stiffness_spread_is_seeded_and_like_the_logs():
    p = SEAParams(stiffness_spread=True)
    a = p.module_stiffnesses(18, seed=3)
    assert np.array_equal(a, p.module_stiffnesses(18, seed=3))
    assert not np.array_equal(a, p.module_stiffnesses(18, seed=4))
    many = p.module_stiffnesses(18000, seed=0)
    assert np.median(many) == pytest.approx(10.0, rel=0.02)
    assert 7.0 / 10.1 * 10.0 - 1e-9 <= many.min() and many.max() <= 22.7 / 10.1 * 10.0 + 1e-9
    cluster = np.mean((many > 10.0 * 10.0 / 10.1) & (many < 10.6 * 10.0 / 10.1))
    assert 0.45 < cluster < 0.65  # 10 of 18 in the logs
    explicit = SEAParams(stiffnesses=[9.0, 11.0])
    assert np.array_equal(SeriesElasticActuators(2, explicit, DT).stiffness, [9.0, 11.0])
    with pytest.raises(ValueError):
        SeriesElasticActuators(3, explicit, DT)


def test_hysteresis_makes_a_loop_without_changing_the_reported_effort():
    p = quiet(hysteresis_torque=0.2, damping=0.0, control_strategy='motor_servo')
    sea = SeriesElasticActuators(1, p, DT)
    sea.reset(np.zeros(1))
    q = np.zeros(1)
    up, down = [], []
    for target, log in ((0.1, up), (-0.1, down), (0.1, up)):
        sea.set_command([target])
        for _ in range(300):
            tau = sea.update(q, np.zeros(1))
            log.append((sea.motor_positions[0], tau[0], sea.measured_effort(q)[0]))
    up, down = np.array(up), np.array(down)
    # At zero deflection the rubber pushes on with the direction of travel.
    at_zero_up = up[np.argmin(np.abs(up[-300:, 0])) + len(up) - 300]
    at_zero_down = down[np.argmin(np.abs(down[:, 0]))]
    assert at_zero_up[1] == pytest.approx(0.2, abs=0.03)
    assert at_zero_down[1] == pytest.approx(-0.2, abs=0.03)
    # The sensor reads the deflection only.
    assert np.allclose(up[:, 2], p.stiffness * up[:, 0])


def test_damping_acts_on_deflection_rate():
    sea = SeriesElasticActuators(1, quiet(damping=0.1, control_strategy='motor_servo'), DT)
    tau = sea.update(np.zeros(1), np.array([2.0]))
    assert tau[0] == pytest.approx(-0.2)


def test_stalled_motor_keeps_its_angle():
    sea = SeriesElasticActuators(2, quiet(), DT)
    sea.set_command([0.5, 0.5])
    sea.set_stalled(np.array([True, False]))
    q, _ = settle(sea, seconds=1.0)
    assert sea.motor_positions[0] == 0.0
    assert q[0] == pytest.approx(0.0, abs=1e-9)
    assert q[1] > 0.4


def test_firmware_sub_steps_the_physics_step():
    assert SeriesElasticActuators(1, SEAParams(), 2e-3).substeps == 2
    assert SeriesElasticActuators(1, SEAParams(), 1e-3).substeps == 1
    # Physics faster than the firmware: the firmware runs every step.
    assert SeriesElasticActuators(1, SEAParams(), 0.5e-3).substeps == 1
    with pytest.raises(ValueError, match='firmware_rate'):
        SeriesElasticActuators(1, SEAParams(), 1.0 / 300.0)


def test_command_clipped_to_joint_limit():
    sea = SeriesElasticActuators(2, SEAParams(joint_limit=1.0), DT)
    sea.set_command([3.0, -3.0])
    assert np.array_equal(sea.command, [1.0, -1.0])


@pytest.mark.parametrize('bad', [[0.0, math.nan], [0.0, math.inf], [0.0], [0.0, 0.0, 0.0]])
def test_bad_commands_rejected(bad):
    sea = SeriesElasticActuators(2, SEAParams(), DT)
    sea.set_command([0.1, 0.2])
    with pytest.raises(ValueError):
        sea.set_command(bad)
    assert np.array_equal(sea.command, [0.1, 0.2])


@pytest.mark.parametrize('kw', [dict(stiffness=0.0), dict(torque_limit=-1.0),
                                dict(damping=-0.1), dict(stiffness=math.nan),
                                dict(effort_bias=math.inf), dict(control_strategy='pid'),
                                dict(stiffnesses=[10.0, -1.0]), dict(no_load_speed=0.0),
                                dict(strategy3_kp=-1.0)])
def test_bad_params_rejected(kw):
    with pytest.raises(ValueError):
        SEAParams(**kw)


def test_unstable_motor_gain_rejected():
    with pytest.raises(ValueError):
        SeriesElasticActuators(1, SEAParams(control_strategy='motor_servo', motor_gain=2000.0),
                               DT)


def test_noise_is_seeded_and_bias_applied():
    p = SEAParams(effort_noise_std=0.05, effort_bias=0.2)
    q = np.zeros(1000)
    a = SeriesElasticActuators(1000, p, DT, seed=3).measured_effort(q)
    b = SeriesElasticActuators(1000, p, DT, seed=3).measured_effort(q)
    c = SeriesElasticActuators(1000, p, DT, seed=4).measured_effort(q)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    assert a.mean() == pytest.approx(0.2, abs=0.01)
    assert a.std() == pytest.approx(0.05, rel=0.1)
    sea = SeriesElasticActuators(1000, p, DT, seed=3)
    sea.measured_effort(q)
    sea.reset()
    assert np.array_equal(sea.measured_effort(q), a)


def test_default_noise_is_the_logged_scatter():
    """The lab's logs scatter by at most about 0.004 N m between samples."""
    sea = SeriesElasticActuators(18, SEAParams(), DT, seed=0)
    e = np.array([sea.measured_effort(np.zeros(18)) for _ in range(1000)])
    assert 0.002 < np.abs(np.diff(e, axis=0)).max() < 0.006


@settings(max_examples=60, deadline=None)
@given(q=st.lists(st.floats(-1.5, 1.5), min_size=4, max_size=4),
       cmd=st.lists(st.floats(-3.0, 3.0), min_size=4, max_size=4),
       strategy=st.sampled_from(CONTROL_STRATEGIES),
       steps=st.integers(1, 300))
def test_effort_within_limit_for_a_blocked_output(q, cmd, strategy, steps):
    """Whatever the command, a motor against a held output stays within its torque limit."""
    p = quiet(control_strategy=strategy)
    sea = SeriesElasticActuators(4, p, DT)
    q = np.asarray(q)
    sea.reset(q)
    sea.set_command(cmd)
    for _ in range(steps):
        sea.update(q, np.zeros(4))
        assert np.all(np.abs(sea.spring_torque(q)) <= p.torque_limit * 1.001)


# The ranges the model's estimates are documented with (docs/simulator.md): the springs of the
# logs, the reflected rotor inertia, and the link inertias a joint of the snake carries (the
# tail cap alone up to half the body held in the air). At the top of the rotor inertia range
# (1.2e-2 kg m²) the stabiliser needs rubber damping of 0.1 rather than 0.05 (the docs).
STIFFNESS_RANGE = (7.0, 10.0, 15.0, 23.0)
ROTOR_INERTIA_RANGE = (1e-3, 4e-3, 8e-3)
LINK_INERTIA_RANGE = (1e-3, 1e-2, 0.1, 0.3)


def swings(kd: float, rotor_inertia: float, seconds: float = 6.0) -> np.ndarray:
    """Peak-to-peak output motion in the last two seconds after a step, for every k and link.

    :return: array (2, links, springs): the second before last, the last.
    """
    k, inertia = (a.ravel() for a in np.meshgrid(STIFFNESS_RANGE, LINK_INERTIA_RANGE))
    p = quiet(strategy3_kd=kd, stiffnesses=tuple(k), motor_inertia=rotor_inertia)
    sea = SeriesElasticActuators(k.size, p, DT)
    sea.set_command(np.full(k.size, 0.1))
    q, qd = np.zeros(k.size), np.zeros(k.size)
    window = int(1.0 / DT)
    steps = int(seconds / DT)
    tail = np.empty((2 * window, k.size))
    for i in range(steps):
        qd = qd + DT * sea.update(q, qd) / inertia
        q = q + DT * qd
        if i >= steps - 2 * window:
            tail[i - steps + 2 * window] = q
    ptp = np.stack([np.ptp(tail[:window], axis=0), np.ptp(tail[window:], axis=0)])
    return ptp.reshape(2, len(LINK_INERTIA_RANGE), len(STIFFNESS_RANGE))


@pytest.mark.parametrize('rotor_inertia', ROTOR_INERTIA_RANGE)
def test_strategy3_default_is_stable_over_the_estimates_ranges(rotor_inertia):
    before, last = swings(SEAParams().strategy3_kd, rotor_inertia)
    # Settled (the integral's slow tail is ~1 mrad) or dying out.
    assert np.all((last < 2e-3) | (last < 0.9 * before))


def test_strategy3_without_its_stabiliser_rings_on_heavy_links():
    """HEBI's Kd 0: the model's friction, rotor inertia and rubber do not hold it (the docs'
    analysis: above ~0.01 kg m² the loop is stable only if k > τ_max·Kp)."""
    before, last = swings(0.0, ROTOR_INERTIA_RANGE[1])
    assert np.all(last[0] < 2e-3)  # the tail cap alone is held
    assert np.all(last[-1] > 0.05) and np.all(last[-1] > 0.9 * before[-1])


@pytest.mark.parametrize('d_on_error', [False, True])
def test_effort_loop_kicks_on_a_position_step_only_with_d_on_error(d_on_error):
    """HEBI's effort loop differentiates the measured torque (torqueDOnError = 0): a position
    step gives no kick. The hexapod's stabiliser (the derivative on the error) does kick."""
    from sim_bridge.plant.hexapod import HEXAPOD_SEA
    from dataclasses import replace
    p = replace(HEXAPOD_SEA, effort_noise_std=0.0, torque_d_on_error=d_on_error)
    sea = SeriesElasticActuators(1, p, DT)
    for _ in range(5):  # the loops running, at rest
        sea.update(np.zeros(1), np.zeros(1))
    sea.set_command([0.01])
    sea.update(np.zeros(1), np.zeros(1))
    # The step's target is 0.1 N m, so the loop's P and FF ask 0.035 PWM (0.009 after the
    # output filter's first sample): the rotor reaches 0.01 rad/s. A D term on the error asks
    # 2.5 PWM, clipped to 1 (0.25 filtered): 0.28 rad/s.
    omega = sea.motor_velocities[0]
    assert (0.0 < omega < 0.05) if not d_on_error else (omega > 0.2)
    assert HEXAPOD_SEA.torque_d_on_error and not SEAParams().torque_d_on_error


@pytest.mark.parametrize('d_on_error', [False, True])
def test_loop_derivative_on_the_measurement_ignores_target_steps(d_on_error):
    loop = FirmwareLoop(1, LoopGains(kp=1.0, kd=0.01, d_on_error=d_on_error), DT)
    loop.update(np.zeros(1), np.zeros(1), np.zeros(1))
    out = loop.update(np.ones(1), np.zeros(1), np.zeros(1))[0]
    assert out == pytest.approx(1.0 + (10.0 if d_on_error else 0.0))
    # Both see the measurement's rate.
    assert loop.update(np.ones(1), np.zeros(1), np.ones(1))[0] == pytest.approx(1.0 - 0.01)


def test_loop_clips_its_output_before_the_filter():
    """A saturated loop answers a reversal at once: its filter holds the clipped value."""
    loop = FirmwareLoop(1, LoopGains(kp=100.0, output_limit=1.0, output_lowpass=0.01), DT)
    for _ in range(1000):
        out = loop.update(np.ones(1), np.zeros(1), np.zeros(1))[0]
    assert out == pytest.approx(1.0)
    for _ in range(10):
        out = loop.update(-np.ones(1), np.zeros(1), np.zeros(1))[0]
    assert out < 0.0  # filtered before the clip, the state (100) would still give 1 here


def test_loop_order_target_clip_filter_dead_zone_feed_forward():
    g = LoopGains(kp=2.0, feed_forward=0.5, dead_zone=0.1, target_limit=1.0,
                  target_lowpass=0.01)
    loop = FirmwareLoop(1, g, DT)
    assert loop.update(np.full(1, 5.0), np.zeros(1), np.zeros(1))[0] == \
        pytest.approx(2.0 * 1.0 + 0.5 * 1.0)  # clipped to 1, then a fresh filter at 1
    out = loop.update(np.full(1, 0.05), np.zeros(1), np.zeros(1))[0]
    a = 1.0 - math.exp(-0.1)
    target = 1.0 + a * (0.05 - 1.0)
    assert out == pytest.approx(2.0 * target + 0.5 * target)
    # Within the dead zone only the feed-forward acts.
    loop = FirmwareLoop(1, g, DT)
    assert loop.update(np.full(1, 0.05), np.zeros(1), np.zeros(1))[0] == pytest.approx(0.025)


def test_loop_is_off_for_nan_targets_and_starts_afresh():
    loop = FirmwareLoop(2, LoopGains(kp=1.0, ki=10.0, i_clamp=5.0), DT)
    for _ in range(100):
        out = loop.update(np.array([1.0, math.nan]), np.zeros(2), np.zeros(2))
    assert out[1] == 0.0 and out[0] > 1.5
    assert np.array_equal(loop.active, [True, False])
    out = loop.update(np.array([math.nan, 1.0]), np.zeros(2), np.zeros(2))
    assert out[0] == 0.0
    assert out[1] == pytest.approx(1.0 + 10.0 * DT)  # no integral carried over


def follow(sea: SeriesElasticActuators, velocities, seconds: float = 1.0) -> float:
    """Output following the motor (no load), position command at the output: speed reached."""
    for _ in range(int(seconds / sea.dt)):
        sea.set_command(sea.motor_positions, velocities)
        sea.update(sea.motor_positions, sea.motor_velocities)
    return float(sea.motor_velocities[0])


def test_a_velocity_command_switches_the_velocity_loop_on():
    p = quiet()
    assert follow(SeriesElasticActuators(1, p, DT), [1.0]) == pytest.approx(1.0, rel=0.03)
    assert abs(follow(SeriesElasticActuators(1, p, DT), None)) < 1e-3
    assert abs(follow(SeriesElasticActuators(1, p, DT), [math.nan])) < 1e-3


@pytest.mark.parametrize('strategy', ['strategy3', 'strategy4'])
def test_an_effort_command_adds_to_the_position_loop(strategy):
    """As the lab's holdPosition.m sent gravity torques: the output holds its load exactly."""
    load = 1.5
    sea = SeriesElasticActuators(1, quiet(control_strategy=strategy, strategy3_ki=0.0), DT)
    sea.set_command([0.0], efforts=[load])
    q, _ = settle(sea, load=-load, seconds=6.0)
    bare = SeriesElasticActuators(1, quiet(control_strategy=strategy, strategy3_ki=0.0), DT)
    q_bare, _ = settle(bare, load=-load, seconds=6.0)
    assert abs(q[0]) < 0.2 * abs(q_bare[0])


def test_nan_positions_and_infinite_extras_rejected():
    sea = SeriesElasticActuators(2, SEAParams(), DT)
    with pytest.raises(ValueError):
        sea.set_command([0.0, 0.0], velocities=[0.0, math.inf])
    with pytest.raises(ValueError):
        sea.set_command([0.0, 0.0], efforts=[0.0])
    sea.set_command([0.0, 0.0], velocities=[math.nan, 1.0])
    assert np.isnan(sea.velocity_command[0]) and sea.velocity_command[1] == 1.0
    assert np.all(np.isnan(sea.effort_command))
