"""Unit tests of the series-elastic actuator model (numpy only, no physics engine)."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from sim_bridge.sea import SEAParams, SeriesElasticActuators

DT = 1e-3


def test_defaults_are_documented_values():
    p = SEAParams()
    assert p.stiffness == 8.0
    assert p.torque_limit == 7.0
    assert 5.0 <= p.stiffness <= 10.0


def test_effort_is_spring_torque_exactly():
    sea = SeriesElasticActuators(3, SEAParams(), DT)
    sea.set_command([0.3, -0.2, 0.1])
    q = np.array([0.01, -0.02, 0.03])
    for _ in range(50):
        sea.update(q, np.zeros(3))
    expected = sea.params.stiffness * (sea.motor_positions - q)
    assert np.array_equal(sea.measured_effort(q), expected)
    assert np.array_equal(sea.spring_torque(q), expected)


def test_motor_speed_limit_and_convergence():
    p = SEAParams(motor_max_velocity=2.0, motor_gain=50.0)
    sea = SeriesElasticActuators(2, p, DT)
    sea.set_command([1.0, -0.01])
    q = np.zeros(2)
    # Hold the joints where the motor is so the stall limit does not interfere.
    sea.update(q, np.zeros(2))
    assert sea.motor_positions[0] == pytest.approx(2.0 * DT)
    assert sea.motor_positions[1] == pytest.approx(-50.0 * 0.01 * DT)
    for _ in range(1000):
        sea.update(sea.motor_positions, np.zeros(2))
    assert np.allclose(sea.motor_positions, [1.0, -0.01], atol=1e-6)


def test_stall_limits_spring_torque():
    p = SEAParams()
    sea = SeriesElasticActuators(2, p, DT)
    sea.set_command([1.5, -1.5])
    q = np.zeros(2)
    for _ in range(2000):
        tau = sea.update(q, np.zeros(2))
    assert np.allclose(tau, [p.torque_limit, -p.torque_limit])
    assert np.allclose(sea.spring_torque(q), [p.torque_limit, -p.torque_limit])
    assert np.all(np.abs(sea.motor_positions) <= p.torque_limit / p.stiffness + 1e-12)


def test_damping_acts_on_deflection_rate():
    p = SEAParams(damping=0.1)
    sea = SeriesElasticActuators(1, p, DT)
    # Motor at rest at 0, joint moving: the damper opposes the joint velocity.
    tau = sea.update(np.zeros(1), np.array([2.0]))
    assert tau[0] == pytest.approx(-0.2)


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
                                dict(effort_bias=math.inf)])
def test_bad_params_rejected(kw):
    with pytest.raises(ValueError):
        SEAParams(**kw)


def test_unstable_motor_gain_rejected():
    with pytest.raises(ValueError):
        SeriesElasticActuators(1, SEAParams(motor_gain=2000.0), DT)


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


@settings(max_examples=60, deadline=None)
@given(q=st.lists(st.floats(-2.0, 2.0), min_size=4, max_size=4),
       qd=st.lists(st.floats(-20.0, 20.0), min_size=4, max_size=4),
       cmd=st.lists(st.floats(-3.0, 3.0), min_size=4, max_size=4),
       steps=st.integers(1, 30))
def test_torque_always_within_limit(q, qd, cmd, steps):
    p = SEAParams()
    sea = SeriesElasticActuators(4, p, DT)
    sea.reset(np.asarray(q))
    sea.set_command(cmd)
    q, qd = np.asarray(q), np.asarray(qd)
    for _ in range(steps):
        tau = sea.update(q, qd)
        assert np.all(np.abs(tau) <= p.torque_limit)
        assert np.all(np.abs(sea.spring_torque(q)) <= p.torque_limit + 1e-9)
        assert np.all(np.abs(sea.motor_velocities) <= p.motor_max_velocity + 1e-9)
