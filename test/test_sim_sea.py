"""Unit tests of the series-elastic module model (numpy only, no physics engine).

A one-joint plant stands in for PyBullet where the loop must be closed: a link of inertia
``I`` under the spring torque, integrated like Bullet does (semi-implicit Euler).
"""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from sim_bridge.sea import CONTROL_STRATEGIES, SEAParams, SeriesElasticActuators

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


def test_defaults_are_the_documented_values():
    p = SEAParams()
    assert p.control_strategy == 'strategy3'
    assert p.stiffness == 10.0
    assert p.torque_limit == 7.0
    assert p.no_load_speed == pytest.approx(3.456, abs=1e-3)  # 33 rpm
    assert (p.strategy3_kp, p.strategy3_ki, p.strategy3_i_clamp) == (5.0, 2.0, 0.5)
    assert (p.strategy4_kp, p.strategy4_kd, p.torque_kp, p.torque_kd, p.torque_ff) == \
        (10.0, 0.03, 0.2, 0.025, 0.15)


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


def test_firmware_strategies_need_a_1khz_physics_step():
    with pytest.raises(ValueError, match='1000'):
        SeriesElasticActuators(1, SEAParams(), 2e-3)
    SeriesElasticActuators(1, SEAParams(control_strategy='motor_servo'), 2e-3)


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
