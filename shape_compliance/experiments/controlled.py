"""What makes Fig. 10 a controlled comparison: one nominal gait, matched compliance, twins.

* **Nominal gait.** Every controller of Fig. 10 plays, with no force, the serpenoid
  A0 sin(eta s - omega t) on its driven joints. :func:`serpenoid_deviation` measures how far
  a controller's open-loop joint trajectories are from it over one wave period (the rule for
  the windows: psi = half the window spacing, travelling lattices normalized by their sum at
  a centre, static ones joint by joint; see config/controllers/fig10_*.yaml).
* **Compliance to a uniform flattening torque.** At steady state the DMP gives
  K (sigma_d - sigma_0) = F_sigma = J^T tau_ext on the compliant parameters, so a joint
  torque tau moves the joints by J K^-1 J^T tau. The torque of 1 N m on every driven joint
  against its nominal bend, tau = -sign(theta_0), flattens the body by, on average over the
  joints and the wave period, :func:`flattening_compliance` rad per N m. It is proportional
  to 1 / K: :func:`matched` scales M, B and K together (time constant and damping ratio
  kept) so that a controller's compliance is a given target.
* **Rigid twin.** :func:`rigid_twin`: the same parameters (gait, limits, friction offset)
  with ``compliance_enabled`` false, so the nominal shape is held.
* **Sign flips.** :func:`sign_flips` counts, in a recorded trial, how often a shape
  parameter's amplitude turned against its nominal (a bend flipped).
"""

import math
from typing import Any, Dict, Mapping

import numpy as np

from shape_compliance.experiments.trace import Trace
from shape_compliance.control.factory import build_controller, with_defaults
from shape_compliance.shapes.base import body_arc_length

#: Controller ticks per wave period in the nominal-gait and compliance computations.
SAMPLES = 400


def _period_ticks(params: Mapping[str, Any], samples: int):
    """A fresh controller and its tick length for `samples` ticks per wave period."""
    controller = build_controller(dict(params))
    omega = float(with_defaults(params)['temporal_frequency'])
    if not omega > 0.0:
        raise ValueError('the nominal gait needs temporal_frequency > 0')
    return controller, 2.0 * math.pi / omega / samples


def nominal_trajectories(params: Mapping[str, Any], samples: int = SAMPLES) -> np.ndarray:
    """The driven joints' open-loop commands over one wave period (no force).

    :param params: controller factory keys.
    :param samples: ticks per period.
    :return: (samples, driven joints) commands [rad], tick 1 .. samples.
    """
    controller, dt = _period_ticks(params, samples)
    return np.array([controller.step(dt, None).command[controller.active]
                     for _ in range(samples)])


def serpenoid_deviation(params: Mapping[str, Any], samples: int = SAMPLES) -> float:
    """Largest deviation from A0 sin(eta s - omega t) over one period, relative to A0.

    :param params: controller factory keys.
    :param samples: ticks per period.
    :return: max over ticks and driven joints of |theta - theta_serpenoid| / A0.
    """
    cfg = with_defaults(params)
    controller, dt = _period_ticks(params, samples)
    s = body_arc_length(len(cfg['joint_names']))[controller.active]
    keys = ('spatial_frequency', 'temporal_frequency', 'amplitude')
    eta, omega, a0 = (float(cfg[k]) for k in keys)
    theta = nominal_trajectories(params, samples)
    t = dt * np.arange(1, samples + 1)
    reference = float(cfg['offset']) + a0 * np.sin(eta * s[None, :] - omega * t[:, None])
    return float(np.max(np.abs(theta - reference)) / a0)


def flattening_compliance(params: Mapping[str, Any], samples: int = SAMPLES) -> float:
    """Mean flattening of the driven joints per N m of uniform torque against the bend.

    The mean over one wave period and the driven joints of sign(theta_0) J K^-1 J^T sign(theta_0)
    (compliant parameters only; J at the nominal shape, DMP stiffness K per parameter). The
    CPG with force's J is diag(sin phi_i); the plain CPG takes no force (0).

    :param params: controller factory keys (``dynamics: dmp``).
    :param samples: ticks per period.
    :return: compliance [rad per N m].
    """
    controller, dt = _period_ticks(params, samples)
    if not getattr(controller, 'force_driven', True):
        return 0.0
    stiffness = np.asarray(controller.dynamics.gains.stiffness, dtype=float)
    mask = np.asarray(controller.forcing.compliant, dtype=float)
    inverse = mask / stiffness
    total = 0.0
    for _ in range(samples):
        out = controller.step(dt, None)
        jac = controller.shape.jacobian(np.asarray(out.nominal), out.phase)
        bend = np.sign(out.command[controller.active] - controller.gait.current.offset)
        lever = jac.T @ bend
        total += float(lever @ (inverse * lever)) / bend.size
    return total / samples


def scaled_compliance(params: Dict[str, Any], scale: float) -> Dict[str, Any]:
    """A controller made `scale` times more compliant: M, B and K all divided by `scale`.

    The same as multiplying F_sigma by `scale` (same natural frequency and damping ratio).
    An investigation knob of the experiment config (``compliance_scale``), applied to every
    controller alike; the plain CPG has no force input and is unchanged.

    :param params: controller factory keys.
    :param scale: > 0; 1 leaves the controller as it is.
    :return: the new keys.
    """
    if scale == 1.0 or params.get('shape_family') == 'cpg':
        return params
    out = dict(params)
    for key in ('mass', 'damping', 'stiffness'):
        if key in out:
            out[key] = [float(v) / scale for v in out[key]]
    return out


def matched(params: Mapping[str, Any], target: float, samples: int = SAMPLES
            ) -> Dict[str, Any]:
    """The controller with M, B and K scaled together to a flattening compliance `target`.

    :param params: controller factory keys.
    :param target: rad per N m (> 0).
    :param samples: ticks per period.
    :return: the new keys (unchanged for a controller without force).
    """
    have = flattening_compliance(params, samples)
    if have == 0.0:
        return dict(params)
    if not target > 0.0:
        raise ValueError('the target compliance must be > 0')
    return scaled_compliance(dict(params), target / have)


def rigid_twin(params: Mapping[str, Any]) -> Dict[str, Any]:
    """The same controller with its compliance off (the nominal shape held).

    :param params: controller factory keys.
    :return: the twin's keys.
    """
    return dict(params, compliance_enabled=False)


def sign_flips(trace: Trace) -> int:
    """How often a shape parameter's amplitude turned against its nominal in a trial.

    Per parameter, the ticks at which sigma_d * sigma_0 goes from >= 0 to < 0 (window
    amplitudes, CPG amplitudes); for the serpenoid the amplitude vector (A1, A2) is taken
    whole, its projection on the nominal one (kappa is no amplitude).

    :param trace: the trial.
    :return: the count.
    """
    desired = np.asarray(trace.desired, dtype=float)
    nominal = np.asarray(trace.nominal, dtype=float)
    if not desired.size:
        return 0
    names = list(trace.names)
    if 'A1' in names and 'A2' in names and 'kappa' in names:
        cols = [names.index('A1'), names.index('A2')]
        along = np.sum(desired[:, cols] * nominal[:, cols], axis=1)[:, None]
    else:
        along = desired * nominal
    against = along < 0.0
    return int(np.sum(against[1:] & ~against[:-1]))
