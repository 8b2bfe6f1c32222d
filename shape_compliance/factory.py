"""Build a :class:`ShapeController` from a plain configuration dictionary.

The keys are the controller node's parameter names (see config/*.yaml), so the node only
copies parameters into a dict and every misconfiguration is reported here, with the name of
the offending parameter, before anything runs.
"""

from typing import Any, Callable, Dict, Mapping

import numpy as np

from shape_compliance.controller import CommandLimits, ShapeController
from shape_compliance.dynamics import ShapeGains, ShapeSpaceAdmittance, ShapeSpaceDMP
from shape_compliance.forcing import ShapeForcing
from shape_compliance.gait import GaitParameters, GaitRates, NominalGait
from shape_compliance.shapes.base import body_arc_length, ShapeFunction
from shape_compliance.shapes.serpenoid import Serpenoid


class ConfigError(ValueError):
    """A configuration value is missing, malformed or inconsistent; names the parameter."""

    def __init__(self, parameter: str, message: str) -> None:
        super().__init__(f"parameter '{parameter}': {message}")
        self.parameter = parameter


#: Defaults of every key; the node declares one ROS parameter per key.
DEFAULTS: Dict[str, Any] = {
    'joint_names': [f'joint_{i:02d}' for i in range(1, 19)],
    'shape_family': 'serpenoid',
    # Which joints the shape function drives: 'odd' (in-plane joints 1, 3, ... of a snake
    # whose axes alternate), 'even', 'all', or explicit 0-based indices in active_joints.
    'shape_joints': 'odd',
    'active_joints': [],
    'dynamics': 'dmp',                 # 'dmp' (eq. 10) or 'admittance' (eq. 9)
    'mass': [1.0],                     # per shape parameter (dmp) or per joint (admittance)
    'damping': [10.0],
    'stiffness': [20.0],
    'compliant_parameters': [],        # names; empty: all parameters are compliant
    'compliance_sign': 1.0,            # -1: anti-compliance
    'friction_offset': [],             # F_offset per shape parameter; empty: zero
    'gravity_feedforward': [],         # F_g per shape parameter; empty: zero
    'effort_sign': -1.0,
    'offset': 0.0,
    'amplitude': 0.8,
    'spatial_frequency': 1.5,
    'temporal_frequency': 0.0,
    'window_amplitudes': [],
    'ramp_offset_rate': 0.5,
    'ramp_amplitude_rate': 0.5,
    'ramp_spatial_frequency_rate': 0.5,
    'ramp_temporal_frequency_rate': 1.0,
    'joint_position_limit': 1.57,
    'joint_velocity_limit': 10.0,
    'sigma_lower': [],
    'sigma_upper': [],
}

#: Builders of shape functions by family: (config, arc length of the driven joints).
ShapeBuilder = Callable[[Mapping[str, Any], np.ndarray], ShapeFunction]
SHAPE_FAMILIES: Dict[str, ShapeBuilder] = {
    'serpenoid': lambda cfg, s: Serpenoid(s, cfg['spatial_frequency']),
}


def with_defaults(config: Mapping[str, Any]) -> Dict[str, Any]:
    """Return `config` completed with :data:`DEFAULTS`; unknown keys are an error.

    :param config: parameter values by name.
    :return: a new dict with every key of DEFAULTS.
    """
    unknown = set(config) - set(DEFAULTS)
    if unknown:
        name = sorted(unknown)[0]
        raise ConfigError(name, 'unknown parameter')
    merged = dict(DEFAULTS)
    merged.update(config)
    return merged


def _per_item(cfg: Mapping[str, Any], key: str, n: int) -> np.ndarray:
    """A list of one value (broadcast) or of exactly `n` values."""
    values = np.asarray(cfg[key], dtype=float).ravel()
    if values.size == 1:
        values = np.full(n, values[0])
    if values.size != n:
        raise ConfigError(key, f'needs 1 or {n} values, got {values.size}')
    if not np.all(np.isfinite(values)):
        raise ConfigError(key, 'values must be finite')
    return values


def _optional_vector(cfg: Mapping[str, Any], key: str, n: int):
    return _per_item(cfg, key, n) if len(cfg[key]) else None


def active_joint_indices(cfg: Mapping[str, Any]) -> np.ndarray:
    """Indices of the joints the shape function drives.

    :param cfg: configuration with defaults.
    :return: 0-based indices into joint_names.
    """
    n = len(cfg['joint_names'])
    if len(cfg['active_joints']):
        idx = np.asarray(cfg['active_joints'], dtype=int)
        if idx.min() < 0 or idx.max() >= n or len(set(idx.tolist())) != idx.size:
            raise ConfigError('active_joints', f'indices must be distinct and in [0, {n})')
        return idx
    choice = cfg['shape_joints']
    if choice == 'odd':      # joints 1, 3, 5, ... in the paper's 1-based numbering
        return np.arange(0, n, 2)
    if choice == 'even':
        return np.arange(1, n, 2)
    if choice == 'all':
        return np.arange(n)
    raise ConfigError('shape_joints', f"must be 'odd', 'even' or 'all', got {choice!r}")


def gait_from_config(cfg: Mapping[str, Any]) -> GaitParameters:
    """The nominal gait given by the configuration."""
    return GaitParameters(float(cfg['offset']), float(cfg['amplitude']),
                          float(cfg['spatial_frequency']), float(cfg['temporal_frequency']),
                          tuple(float(a) for a in cfg['window_amplitudes']))


def build_controller(config: Mapping[str, Any]) -> ShapeController:
    """Build the controller a configuration describes.

    :param config: parameter values by name; missing keys take :data:`DEFAULTS`.
    :return: a ready controller at phase 0 on its nominal shape.
    :raises ConfigError: naming the first parameter that is wrong.
    """
    cfg = with_defaults(config)
    names = list(cfg['joint_names'])
    if len(names) < 2 or len(set(names)) != len(names) or not all(names):
        raise ConfigError('joint_names', 'needs at least two distinct, non-empty names')
    family = cfg['shape_family']
    if family not in SHAPE_FAMILIES:
        raise ConfigError('shape_family',
                          f'unknown family {family!r}; known: {", ".join(sorted(SHAPE_FAMILIES))}')
    active = active_joint_indices(cfg)
    s = body_arc_length(len(names))[active]
    try:
        shape = SHAPE_FAMILIES[family](cfg, s)
    except ConfigError:
        raise
    except ValueError as exc:
        raise ConfigError('shape_family', f'{family}: {exc}') from exc
    p = shape.n_params

    kind = cfg['dynamics']
    if kind == 'dmp':
        n_gain = p
    elif kind == 'admittance':
        if not shape.linear:
            raise ConfigError('dynamics', f"'admittance' (eq. 9) needs a linear shape function; "
                                          f"{family} is not: use 'dmp'")
        n_gain = shape.n_joints
    else:
        raise ConfigError('dynamics', f"must be 'dmp' or 'admittance', got {kind!r}")
    gains = ShapeGains(*(_per_item(cfg, k, n_gain) for k in ('mass', 'damping', 'stiffness')))
    for key, values in (('mass', gains.mass), ('damping', gains.damping),
                        ('stiffness', gains.stiffness)):
        if np.any(values < 0.0) or (key == 'mass' and np.any(values <= 0.0)):
            raise ConfigError(key, 'mass must be > 0, damping and stiffness >= 0')
    dynamics = ShapeSpaceDMP(gains) if kind == 'dmp' else ShapeSpaceAdmittance(gains)

    compliant = None
    if len(cfg['compliant_parameters']):
        unknown = set(cfg['compliant_parameters']) - set(shape.names)
        if unknown:
            raise ConfigError('compliant_parameters',
                              f'{sorted(unknown)} are not parameters of {family} '
                              f'({", ".join(shape.names)})')
        compliant = np.array([n in cfg['compliant_parameters'] for n in shape.names])
    if cfg['compliance_sign'] not in (1.0, -1.0, 1, -1):
        raise ConfigError('compliance_sign', 'must be 1 or -1')
    forcing = ShapeForcing(p, float(cfg['compliance_sign']),
                           _optional_vector(cfg, 'friction_offset', p),
                           _optional_vector(cfg, 'gravity_feedforward', p), compliant)

    try:
        gait = gait_from_config(cfg)
        if gait.window_amplitudes:
            gait.window_amplitude_array(p)
    except ValueError as exc:
        raise ConfigError('window_amplitudes', str(exc)) from exc
    rates = GaitRates(*(float(cfg[k]) for k in (
        'ramp_offset_rate', 'ramp_amplitude_rate', 'ramp_spatial_frequency_rate',
        'ramp_temporal_frequency_rate')))
    if min(rates.as_array()) <= 0.0:
        raise ConfigError('ramp_amplitude_rate', 'every ramp rate must be > 0')

    if not cfg['joint_position_limit'] > 0.0:
        raise ConfigError('joint_position_limit', 'must be > 0')
    if not cfg['joint_velocity_limit'] > 0.0:
        raise ConfigError('joint_velocity_limit', 'must be > 0')
    limit = float(cfg['joint_position_limit'])
    limits = CommandLimits(-limit, limit, float(cfg['joint_velocity_limit']),
                           _optional_vector(cfg, 'sigma_lower', p) if len(cfg['sigma_lower'])
                           else -np.inf,
                           _optional_vector(cfg, 'sigma_upper', p) if len(cfg['sigma_upper'])
                           else np.inf)
    if cfg['effort_sign'] not in (1.0, -1.0, 1, -1):
        raise ConfigError('effort_sign', 'must be 1 or -1')
    return ShapeController(shape, dynamics, forcing, NominalGait(gait, rates), len(names),
                           active, None, limits, float(cfg['effort_sign']))
