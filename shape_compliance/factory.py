"""Build a :class:`ShapeController` from a plain configuration dictionary.

The keys are the controller node's parameter names (see config/*.yaml), so the node only
copies parameters into a dict and every misconfiguration is reported here, with the name of
the offending parameter, before anything runs.
"""

import math
from typing import Any, Callable, Dict, Mapping, Optional, Sequence

import numpy as np

from shape_compliance.adaptation import MIN_TIME_CONSTANT, NominalAdaptation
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
    'compliance_enabled': True,        # False: F_sigma = 0, the nominal shape held (rigid)
    'adaptation_time_constant': 0.0,   # s; 0: off, else >= 10 (slow adaptation of sigma_0)
    'adaptation_max_deviation': 0.2,   # bound on the adapted change of sigma_0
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
    # Activation windows (families 'windows', 'torsional_windows'), eqs. (13)-(18).
    'window_count': 3,                 # number of windows for the 'peaks*' layouts
    # 'peaks' (highest curvature of sin(eta s)), 'peaks_and_zeros' (highest and zero
    # curvature from the head) or 'joints' (one window at each driven joint).
    'window_layout': 'peaks',
    'window_centers': [],              # explicit centres mu_j at phase 0; overrides the layout
    'window_spacing': 0.0,             # recirculation spacing; 0: that of the centres
    'window_width': 0.5235987755982988,   # psi (pi / 6)
    'window_travel': False,            # windows move with the wave and recirculate (eq. 15)
    'window_ghosts': True,             # ghost windows beyond the ends (travelling windows)
    'window_normalize': True,          # divide a travelling lattice by its sum at a centre
    'window_twists': [],               # nominal phi_k of torsional windows; empty: zeros
    # Hexapod legs (family 'hexapod_legs'), eq. (19): per-leg arc length, base 0 to toe 1.
    'leg_joint_arc_length': [0.3333333333333333, 0.6666666666666666],
    'leg_sigmoid_steepness': 10.0,     # lambda
    'leg_sigmoid_midpoint': 0.5,       # mu
    # Learned linear basis (family 'learned'): .npz with components, mean[, nominal_scores].
    'learned_basis_file': '',
    # CPG baselines (families 'cpg', 'cpg_force'), Section VI.
    'cpg_amplitude_rate': 20.0,        # a of r_dd = a (a/4 (R - r) - r_d), plain CPG
    'cpg_coupling': 4.0,               # nearest-neighbour phase coupling [rad/s]
}

#: Builders of shape functions by family: (config, arc length of the driven joints).
ShapeBuilder = Callable[[Mapping[str, Any], np.ndarray], ShapeFunction]
SHAPE_FAMILIES: Dict[str, ShapeBuilder] = {
    'serpenoid': lambda cfg, s: Serpenoid(s, cfg['spatial_frequency']),
    'windows': lambda cfg, s: _build_windows(cfg, s, torsional=False),
    'torsional_windows': lambda cfg, s: _build_windows(cfg, s, torsional=True),
    'hexapod_legs': lambda cfg, s: _build_hexapod(cfg, s),
    'learned': lambda cfg, s: _build_learned(cfg, s),
}

#: Families built as CPG controllers (same interface as ShapeController).
CPG_FAMILIES = ('cpg', 'cpg_force')


def _build_windows(cfg: Mapping[str, Any], s: np.ndarray, torsional: bool) -> ShapeFunction:
    """Activation windows over the driven joints (see shapes.windows)."""
    from shape_compliance.shapes.windows import ActivationWindows, TorsionalWindows, \
        window_layout
    eta = float(cfg['spatial_frequency'])
    if len(cfg['window_centers']):
        centers = np.asarray(cfg['window_centers'], dtype=float)
        spacing = None
    else:
        try:
            centers, spacing = window_layout(cfg['window_layout'], eta,
                                             int(cfg['window_count']), s)
        except ValueError as exc:
            raise ConfigError('window_layout', str(exc)) from exc
    if float(cfg['window_spacing']) < 0.0:
        raise ConfigError('window_spacing', 'must be >= 0')
    if float(cfg['window_spacing']) > 0.0:
        spacing = float(cfg['window_spacing'])
    if not float(cfg['window_width']) > 0.0:
        raise ConfigError('window_width', 'must be > 0')
    args = (s, centers, float(cfg['window_width']), eta, bool(cfg['window_travel']), spacing,
            bool(cfg['window_ghosts']), bool(cfg['window_normalize']))
    try:
        if not torsional:
            return ActivationWindows(*args)
        planes = active_joint_indices(cfg) % 2   # 0-based even: the odd-joint plane
        return TorsionalWindows(*args, planes=planes, twists=list(cfg['window_twists']))
    except ValueError as exc:
        key = 'window_twists' if 'twists' in str(exc) else 'window_centers'
        raise ConfigError(key, str(exc)) from exc


def _build_hexapod(cfg: Mapping[str, Any], s: np.ndarray) -> ShapeFunction:
    """Hexapod legs; the snake-style `s` is ignored (legs have their own arc length)."""
    from shape_compliance.shapes.hexapod import HexapodLegs
    per_leg = len(cfg['leg_joint_arc_length'])
    if per_leg < 1 or s.size % per_leg:
        raise ConfigError('active_joints', f'{s.size} driven joints are not whole legs of '
                                           f'{per_leg} distal joints')
    try:
        return HexapodLegs(s.size // per_leg, [float(x) for x in cfg['leg_joint_arc_length']],
                           float(cfg['leg_sigmoid_steepness']),
                           float(cfg['leg_sigmoid_midpoint']))
    except ValueError as exc:
        raise ConfigError('leg_sigmoid_midpoint', str(exc)) from exc


def _build_learned(cfg: Mapping[str, Any], s: np.ndarray) -> ShapeFunction:
    """A learned linear basis from `learned_basis_file`."""
    from shape_compliance.shapes.learned import load_learned_basis
    path = cfg['learned_basis_file']
    if not path:
        raise ConfigError('learned_basis_file', "family 'learned' needs a .npz file")
    try:
        shape = load_learned_basis(path)
    except (OSError, ValueError, KeyError) as exc:
        raise ConfigError('learned_basis_file', str(exc)) from exc
    if shape.n_joints != s.size:
        raise ConfigError('learned_basis_file', f'the basis has {shape.n_joints} joints, '
                                                f'{s.size} joints are driven')
    return shape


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
    if family in CPG_FAMILIES:
        # The CPG baselines of Section VI are not shape controllers; same interface.
        from shape_compliance.cpg import build_cpg_controller
        return build_cpg_controller(cfg)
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

    forcing = forcing_from_config(cfg, shape.names, family)

    controller = ShapeController(shape, dynamics, forcing, nominal_gait_from_config(cfg, p),
                                 len(names), active, None, limits_from_config(cfg, p),
                                 effort_sign_from_config(cfg))
    controller.adaptation = adaptation_from_config(cfg, dynamics)
    return controller


def adaptation_from_config(cfg: Mapping[str, Any], dynamics) -> Optional[NominalAdaptation]:
    """The optional slow adaptation of sigma_0, checked (None when it is off).

    :param cfg: the complete configuration.
    :param dynamics: the controller's shape dynamics (its stiffness converts force to shape).
    :return: the adaptation or None.
    :raises ConfigError: naming the bad parameter.
    """
    time_constant = float(cfg['adaptation_time_constant'])
    if time_constant == 0.0:
        return None
    if not isinstance(dynamics, ShapeSpaceDMP):
        raise ConfigError('adaptation_time_constant',
                          "adaptation needs stiffness per shape parameter: dynamics 'dmp'")
    if not time_constant >= MIN_TIME_CONSTANT:
        raise ConfigError('adaptation_time_constant',
                          f'0 (off) or >= {MIN_TIME_CONSTANT:g} s, got {time_constant:g}')
    bound = float(cfg['adaptation_max_deviation'])
    if not 0.0 <= bound < math.inf:
        raise ConfigError('adaptation_max_deviation', f'must be >= 0, got {bound:g}')
    try:
        return NominalAdaptation.for_dynamics(dynamics, time_constant, bound)
    except ValueError as exc:
        raise ConfigError('stiffness', f'adaptation: {exc}') from exc


def forcing_from_config(cfg: Mapping[str, Any], names: Sequence[str], family: str
                        ) -> ShapeForcing:
    """The terms of F_sigma, checked: compliance sign and mask, friction offset, F_g.

    :param cfg: the complete configuration.
    :param names: the shape parameters' names.
    :param family: the family's name (for messages).
    :return: the forcing.
    :raises ConfigError: naming the bad parameter.
    """
    p = len(names)
    compliant = None
    if not cfg['compliance_enabled']:
        # Rigid: the nominal shape is held while J^T tau_ext is still measured and reported.
        compliant = np.zeros(p, dtype=bool)
    elif len(cfg['compliant_parameters']):
        unknown = set(cfg['compliant_parameters']) - set(names)
        if unknown:
            raise ConfigError('compliant_parameters',
                              f'{sorted(unknown)} are not parameters of {family} '
                              f'({", ".join(names)})')
        compliant = np.array([n in cfg['compliant_parameters'] for n in names])
    if cfg['compliance_sign'] not in (1.0, -1.0, 1, -1):
        raise ConfigError('compliance_sign', 'must be 1 or -1')
    return ShapeForcing(p, float(cfg['compliance_sign']),
                        _optional_vector(cfg, 'friction_offset', p),
                        _optional_vector(cfg, 'gravity_feedforward', p), compliant)


def nominal_gait_from_config(cfg: Mapping[str, Any], n_params: int) -> NominalGait:
    """The nominal gait and its goal ramp rates, checked.

    :param cfg: configuration with defaults.
    :param n_params: number of shape parameters (for per-window amplitudes).
    :return: the nominal gait at phase 0.
    """
    try:
        gait = gait_from_config(cfg)
        if gait.window_amplitudes:
            gait.window_amplitude_array(n_params)
    except ValueError as exc:
        raise ConfigError('window_amplitudes', str(exc)) from exc
    rates = GaitRates(*(float(cfg[k]) for k in (
        'ramp_offset_rate', 'ramp_amplitude_rate', 'ramp_spatial_frequency_rate',
        'ramp_temporal_frequency_rate')))
    if min(rates.as_array()) <= 0.0:
        raise ConfigError('ramp_amplitude_rate', 'every ramp rate must be > 0')
    return NominalGait(gait, rates)


def limits_from_config(cfg: Mapping[str, Any], n_params: int) -> CommandLimits:
    """Joint position and velocity limits and the sigma bounds, checked.

    :param cfg: configuration with defaults.
    :param n_params: number of shape parameters (for sigma bounds).
    :return: the limits.
    """
    for key in ('joint_position_limit', 'joint_velocity_limit'):
        if not cfg[key] > 0.0:
            raise ConfigError(key, 'must be > 0')
    limit = float(cfg['joint_position_limit'])
    lower = _optional_vector(cfg, 'sigma_lower', n_params)
    upper = _optional_vector(cfg, 'sigma_upper', n_params)
    return CommandLimits(-limit, limit, float(cfg['joint_velocity_limit']),
                         -np.inf if lower is None else lower, np.inf if upper is None else upper)


def effort_sign_from_config(cfg: Mapping[str, Any]) -> float:
    """effort_sign, checked to be +-1."""
    if cfg['effort_sign'] not in (1.0, -1.0, 1, -1):
        raise ConfigError('effort_sign', 'must be 1 or -1')
    return float(cfg['effort_sign'])
