"""Integrator stability over the allowed parameter ranges (hypothesis property test).

For every controller family of config/, any M, B, K in the ranges the node accepts, any
control period up to 10 ms and any bounded torque history (the node rejects |effort| > 1e4),
sigma_d and the command stay finite and bounded.
"""

from pathlib import Path

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

from shape_compliance.control.factory import build_controller
from shape_compliance.params.files import read_parameter_file

CONFIGS = sorted(Path(__file__).resolve().parents[3].glob('config/controllers/fig*.yaml'))


def _config(path):
    params = read_parameter_file(path)
    for key in ('rate', 'trigger'):
        params.pop(key, None)
    return params


@pytest.mark.parametrize('path', CONFIGS, ids=[p.stem for p in CONFIGS])
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mass=st.floats(1e-3, 1e3), damping=st.floats(0.0, 1e3), stiffness=st.floats(0.0, 1e4),
       dt=st.floats(1e-4, 1e-2), torque=st.floats(0.0, 1e4), seed=st.integers(0, 2 ** 16))
def test_sigma_stays_finite_and_bounded(path, mass, damping, stiffness, dt, torque, seed):
    cfg = _config(path)
    cfg.update(mass=[mass], damping=[damping], stiffness=[stiffness])
    ctl = build_controller(cfg)
    rng = np.random.default_rng(seed)
    limit = float(np.max(ctl.limits.position_upper))
    worst = 0.0
    for k in range(300):
        effort = rng.uniform(-torque, torque, size=ctl.n_joints) if k % 7 else None
        out = ctl.step(dt, effort)
        assert np.all(np.isfinite(out.command)) and np.all(np.abs(out.command) <= limit + 1e-9)
        assert np.all(np.isfinite(out.desired))
        worst = max(worst, float(np.max(np.abs(out.desired - out.nominal))))
    # Backward Euler never gains energy: the deviation is bounded by what the forcing (the
    # torques through J, plus constant offsets and feed-forward) can reach in the run.
    n_active = len(ctl.active) if hasattr(ctl, 'active') else ctl.n_joints
    forcing = ctl.forcing
    constant = sum(float(np.sum(np.abs(v))) for v in (forcing.friction_offset,
                                                      forcing.gravity_feedforward)
                   if v is not None)
    force = torque * n_active * 10.0 + constant
    bound = 2.0 * force / max(stiffness, 1e-12) + force * (300 * dt) ** 2 / mass + 1e-9
    assert worst <= bound
