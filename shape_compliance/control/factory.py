"""Build a controller (:class:`ShapeController` or a CPG) from a plain configuration dict.

The keys are the controller node's parameter names (see config/*.yaml and
:mod:`shape_compliance.params.configuration`), so the node only copies parameters into a dict and
every misconfiguration is reported here, with the name of the offending parameter, before
anything runs. The shape function comes from :mod:`shape_compliance.control.families`.
"""

from typing import Any, Mapping, Optional, Sequence, Union

import numpy as np

from shape_compliance.control.adaptation import MIN_TIME_CONSTANT, NominalAdaptation
from shape_compliance.params.configuration import ConfigError, DEFAULTS, gait_from_config, \
    with_defaults
from shape_compliance.control.controller import ShapeController
from shape_compliance.control.cpg import CPGController
from shape_compliance.control.dynamics import ShapeGains, ShapeSpaceAdmittance, ShapeSpaceDMP
from shape_compliance.control.families import active_joint_indices, build_shape, CPG_FAMILIES, \
    SHAPE_FAMILIES
from shape_compliance.control.forcing import ShapeForcing
from shape_compliance.gait import GaitRates, NominalGait
from shape_compliance.control.limits import CommandLimits
from shape_compliance.shapes.base import body_arc_length

# The configuration's vocabulary is re-exported: callers build controllers and read it here.
__all__ = ['active_joint_indices', 'adaptation_from_config', 'build_controller',
           'build_cpg_controller', 'ConfigError', 'CPG_FAMILIES', 'DEFAULTS',
           'effort_sign_from_config', 'forcing_from_config', 'gait_from_config',
           'limits_from_config', 'nominal_gait_from_config', 'SHAPE_FAMILIES', 'with_defaults']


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


def build_controller(config: Mapping[str, Any]) -> Union[ShapeController, CPGController]:
    """Build the controller a configuration describes.

    :param config: parameter values by name; missing keys take :data:`DEFAULTS`.
    :return: a ready controller at phase 0 on its nominal shape.
    :raises ConfigError: naming the first parameter that is wrong.
    """
    cfg = with_defaults(config)
    names = list(cfg['joint_names'])
    if not all(names):
        raise ConfigError('joint_names', 'names must not be empty')
    family = cfg['shape_family']
    if family in CPG_FAMILIES:
        # The CPG baselines of Section VI are not shape controllers; same interface.
        return build_cpg_controller(cfg)
    shape, active = build_shape(cfg)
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


def build_cpg_controller(cfg: Mapping[str, Any]) -> CPGController:
    """Build 'cpg' or 'cpg_force' from a configuration completed with the factory's defaults.

    'cpg' uses `cpg_amplitude_rate` (a) for its amplitude dynamics; 'cpg_force' uses
    `mass`, `damping`, `stiffness` (per oscillator, as for the nine-window DMP) and the forcing
    keys (`compliance_sign`, `friction_offset`, `compliant_parameters`).

    :param cfg: configuration with every key of :data:`DEFAULTS`.
    :return: the controller at the gait's phase 0 on the nominal wave.
    :raises ConfigError: naming the first parameter that is wrong.
    """
    family = cfg['shape_family']
    n_joints = len(cfg['joint_names'])
    active = active_joint_indices(cfg)
    if active.size < 2:
        raise ConfigError('active_joints', 'the CPG needs at least two oscillators')
    s = body_arc_length(n_joints)[active]
    n = active.size
    if family == 'cpg_force':
        if cfg['dynamics'] != 'dmp':
            raise ConfigError('dynamics', "the CPG's amplitude dynamics are a DMP: use 'dmp'")
        gains = ShapeGains(*(_per_item(cfg, k, n) for k in ('mass', 'damping', 'stiffness')))
        try:
            gains.validate()
        except ValueError as exc:
            raise ConfigError('mass', str(exc)) from exc
        names = [f'r{i + 1}' for i in range(n)]
        forcing = forcing_from_config(cfg, names, 'the CPG (amplitudes)')
    else:
        a = float(cfg['cpg_amplitude_rate'])
        gains = ShapeGains.uniform(n, 1.0, a, a * a / 4.0)
        forcing = None
    return CPGController(nominal_gait_from_config(cfg, n), n_joints, active, s, gains, forcing,
                         float(cfg['cpg_coupling']), limits_from_config(cfg, n),
                         effort_sign_from_config(cfg))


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
    return NominalGait(gait, rates)


def limits_from_config(cfg: Mapping[str, Any], n_params: int) -> CommandLimits:
    """Joint position and velocity limits and the sigma bounds, checked.

    :param cfg: configuration with defaults.
    :param n_params: number of shape parameters (for sigma bounds).
    :return: the limits.
    """
    limit = float(cfg['joint_position_limit'])
    lower = _optional_vector(cfg, 'sigma_lower', n_params)
    upper = _optional_vector(cfg, 'sigma_upper', n_params)
    return CommandLimits(-limit, limit, float(cfg['joint_velocity_limit']),
                         -np.inf if lower is None else lower, np.inf if upper is None else upper)


def effort_sign_from_config(cfg: Mapping[str, Any]) -> float:
    """effort_sign (+-1, by the schema)."""
    return float(cfg['effort_sign'])
