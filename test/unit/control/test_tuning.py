"""Live tuning blends every tunable field of the gains, forcing and limits, by their fields."""

from dataclasses import dataclass, field

import numpy as np
import pytest

from shape_compliance.control.dynamics import ShapeGains
from shape_compliance.control.factory import build_controller
from shape_compliance.control.forcing import ShapeForcing
from shape_compliance.control.limits import CommandLimits
from shape_compliance.control.tuning import blended, TuningRamp


@dataclass
class _Later:
    """A gains dataclass as it might grow: a new float field, a count, a switched field."""

    stiffness: np.ndarray
    new_gain: float = 0.0
    count: int = 1
    mode: float = field(default=1.0, metadata={'tuning': 'switch'})


def test_a_field_added_later_is_ramped_and_discrete_ones_switch():
    start = _Later(np.array([10.0, 20.0]), new_gain=2.0, count=1, mode=1.0)
    target = _Later(np.array([30.0, 20.0]), new_gain=4.0, count=3, mode=-1.0)
    mid = blended(start, target, 0.25)
    assert np.allclose(mid.stiffness, [15.0, 20.0])
    assert mid.new_gain == pytest.approx(2.5) and isinstance(mid.new_gain, float)
    assert mid.count == 3 and mid.mode == -1.0


def test_gains_forcing_and_limits_are_blended_field_by_field():
    g = blended(ShapeGains.uniform(3, 1.0, 6.0, 10.0), ShapeGains.uniform(3, 3.0, 6.0, 30.0),
                0.5)
    assert np.allclose(g.mass, 2.0) and np.allclose(g.damping, 6.0) and \
        np.allclose(g.stiffness, 20.0)
    f = blended(ShapeForcing(3, friction_offset=np.array([1.0, 2.0, 3.0])),
                ShapeForcing(3, compliance_sign=-1.0, gravity_feedforward=np.ones(3),
                             compliant=np.array([True, False, True])), 0.5)
    # No offset is a zero offset: it ramps out. The sign and the mask switch at once.
    assert np.allclose(f.friction_offset, [0.5, 1.0, 1.5])
    assert np.allclose(f.gravity_feedforward, 0.5)
    assert f.compliance_sign == -1.0 and list(f.compliant) == [True, False, True]
    lim = blended(CommandLimits(np.full(3, -1.0), np.full(3, 1.0), 4.0, -np.inf, np.inf),
                  CommandLimits(np.full(3, -1.5), np.full(3, 1.5), 6.0, 0.0, np.inf), 0.5)
    assert np.allclose(lim.position_upper, 1.25) and lim.velocity == pytest.approx(5.0)
    assert lim.sigma_lower == 0.0          # from no bound to a bound: at once


def test_a_ramp_reaches_the_new_controller_and_passes_through_the_middle():
    cfg = {'shape_family': 'serpenoid', 'amplitude': 0.8, 'mass': [1.0], 'damping': [6.3],
           'stiffness': [10.0]}
    ctl = build_controller(cfg)
    target = build_controller(dict(cfg, stiffness=[30.0]))
    ramp = TuningRamp(ctl, target, 0.1)
    assert not ramp.step(0.05)
    assert np.allclose(ctl.dynamics.gains.stiffness, 20.0)
    assert ramp.step(0.05)
    assert ctl.dynamics is target.dynamics and ctl.limits is target.limits
