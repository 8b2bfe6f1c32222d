"""Shape families by name: the shape function a controller configuration describes.

What a configuration says about the shape alone (family, driven joints, windows, legs, basis
file), read without building a controller: the factory builds its controllers on it, and
the simulator's scenarios take a start pose from it (:func:`nominal_joint_positions`)
without depending on the controllers' construction.
"""

from typing import Any, Callable, Dict, Mapping, Tuple

import numpy as np

from shape_compliance.params.configuration import ConfigError, gait_from_config, with_defaults
from shape_compliance.control.cpg import OscillatorAmplitudes, wave_phases
from shape_compliance.shapes.base import body_arc_length, ShapeFunction
from shape_compliance.shapes.hexapod import HexapodLegs
from shape_compliance.shapes.learned import load_learned_basis
from shape_compliance.shapes.serpenoid import Serpenoid
from shape_compliance.shapes.windows import ActivationWindows, TorsionalWindows, \
    window_layout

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
    if float(cfg['window_spacing']) > 0.0:
        spacing = float(cfg['window_spacing'])
    args = (s, centers, float(cfg['window_width']), eta, bool(cfg['window_travel']), spacing,
            bool(cfg['window_ghosts']), bool(cfg['window_normalize']))
    try:
        if not torsional:
            return ActivationWindows(*args, normalize_static=bool(cfg['window_normalize_static']))
        if cfg['window_normalize_static']:
            raise ConfigError('window_normalize_static', 'is for planar windows only')
        planes = active_joint_indices(cfg) % 2   # 0-based even: the odd-joint plane
        return TorsionalWindows(*args, planes=planes, twists=list(cfg['window_twists']))
    except ValueError as exc:
        key = 'window_twists' if 'twists' in str(exc) else \
            'window_normalize_static' if 'normalize_static' in str(exc) else 'window_centers'
        raise ConfigError(key, str(exc)) from exc


def _build_hexapod(cfg: Mapping[str, Any], s: np.ndarray) -> ShapeFunction:
    """Hexapod legs; the snake-style `s` is ignored (legs have their own arc length)."""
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


def build_shape(cfg: Mapping[str, Any]) -> Tuple[ShapeFunction, np.ndarray]:
    """The shape function of a shape controller's configuration and the joints it drives.

    :param cfg: configuration with every key of :data:`configuration.DEFAULTS`; its family
        one of :data:`SHAPE_FAMILIES` (the CPGs have no shape function of their own).
    :return: (shape function, 0-based indices of its joints into joint_names).
    :raises ConfigError: naming the first parameter that is wrong.
    """
    family = cfg['shape_family']
    if family not in SHAPE_FAMILIES:
        raise ConfigError('shape_family',
                          f'unknown family {family!r}; known: {", ".join(sorted(SHAPE_FAMILIES))}')
    active = active_joint_indices(cfg)
    s = body_arc_length(len(cfg['joint_names']))[active]
    try:
        shape = SHAPE_FAMILIES[family](cfg, s)
    except ConfigError:
        raise
    except ValueError as exc:
        raise ConfigError('shape_family', f'{family}: {exc}') from exc
    return shape, active


def nominal_joint_positions(config: Mapping[str, Any]) -> np.ndarray:
    """theta_0 = h(sigma_0) on every joint at phase 0, within the position limit.

    The command a controller built from `config` gives as its nominal one before its first
    tick (0 on the joints it does not drive); the CPGs' is kappa + R_i sin(phi_i) with the
    oscillators on the wave.

    :param config: controller parameters; missing keys take their defaults.
    :return: joint angles [rad], one per joint name.
    :raises ConfigError: naming the first parameter that is wrong.
    """
    cfg = with_defaults(config)
    n = len(cfg['joint_names'])
    gait = gait_from_config(cfg)
    theta = np.zeros(n)
    if cfg['shape_family'] in CPG_FAMILIES:
        active = active_joint_indices(cfg)
        oscillators = OscillatorAmplitudes(active.size)
        oscillators.phases = wave_phases(0.0, gait.spatial_frequency,
                                         body_arc_length(n)[active])
        theta[active] = gait.offset + oscillators.evaluate(oscillators.nominal(gait, 0.0), 0.0)
    else:
        shape, active = build_shape(cfg)
        shape.configure(gait)
        shape.reset()
        theta[active] = shape.evaluate(shape.nominal(gait, 0.0), 0.0)
    limit = float(cfg['joint_position_limit'])
    if not limit > 0.0:
        raise ConfigError('joint_position_limit', 'must be > 0')
    return np.clip(theta, -limit, limit)
