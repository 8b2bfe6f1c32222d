"""The controller's configuration: its keys, their defaults, and the error that names one.

The keys are the controller node's parameter names (see config/*.yaml). Every builder of the
core reads a configuration completed here (:func:`with_defaults`) and reports what is wrong
with :class:`ConfigError`, naming the parameter.
"""

from typing import Any, Dict, Mapping

from shape_compliance.gait import GaitParameters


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


def gait_from_config(cfg: Mapping[str, Any]) -> GaitParameters:
    """The nominal gait given by the configuration."""
    return GaitParameters(float(cfg['offset']), float(cfg['amplitude']),
                          float(cfg['spatial_frequency']), float(cfg['temporal_frequency']),
                          tuple(float(a) for a in cfg['window_amplitudes']))
