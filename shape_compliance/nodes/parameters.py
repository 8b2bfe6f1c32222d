"""ROS parameter declarations for the controller's configuration keys.

Every key of :data:`shape_compliance.factory.DEFAULTS` becomes one parameter with a
description and, for numbers, a range; structural keys are read-only at run time.
"""

from typing import Any, Dict, Mapping, Optional, Tuple

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import ParameterUninitializedException
from rclpy.node import Node
from rclpy.parameter import Parameter

# key -> (description, (low, high) or None, read_only)
SPECS: Dict[str, Tuple[str, Optional[Tuple[float, float]], bool]] = {
    'joint_names': ('Joints commanded, in the order of the command arrays', None, True),
    'shape_family': ('Shape function: serpenoid, windows, torsional, hexapod, cpg, ...', None,
                     True),
    'shape_joints': ("Driven joints: 'odd' (in-plane joints of a snake), 'even' or 'all'", None,
                     True),
    'active_joints': ('Explicit 0-based indices of the driven joints (overrides shape_joints)',
                      None, True),
    'dynamics': ("'dmp' (eq. 10, gains per shape parameter) or 'admittance' (eq. 9, gains per "
                 'joint)', None, True),
    'mass': ('M per shape parameter (dmp) or per joint (admittance) [N m s^2]', None, False),
    'damping': ('B per shape parameter or per joint [N m s]', None, False),
    'stiffness': ('K per shape parameter or per joint [N m]', None, False),
    'compliant_parameters': ('Names of the compliant shape parameters (empty: all)', None, True),
    'compliance_enabled': ('False: F_sigma = 0, the nominal shape is held (a rigid baseline); '
                           'J^T tau_ext is still measured and reported', None, True),
    'adaptation_time_constant': ('Slow adaptation of sigma_0 from the persistent shape force: '
                                 'time constant [s], 0 = off, else >= 10', (0.0, 3600.0), True),
    'adaptation_max_deviation': ('Bound on the adapted change of sigma_0 [parameter units]',
                                 (0.0, 1.57), True),
    'compliance_sign': ('+1 compliant, -1 anti-compliant (F = F_g - J^T tau)', (-1.0, 1.0),
                        True),
    'friction_offset': ('F_offset per shape parameter, subtracted from the shape force [N m]',
                        None, False),
    'gravity_feedforward': ('F_g per shape parameter, added to the shape force [N m]', None,
                            False),
    'effort_sign': ('tau_ext = effort_sign * measured effort', (-1.0, 1.0), True),
    'offset': ('Nominal offset kappa [rad]', (-1.0, 1.0), True),
    'amplitude': ('Nominal amplitude A [rad]', (0.0, 1.57), True),
    'spatial_frequency': ('Nominal spatial frequency eta [rad per unit s, s in 0..2 pi]',
                          (0.0, 6.0), True),
    'temporal_frequency': ('Nominal temporal frequency omega [rad/s]', (-10.0, 10.0), True),
    'window_amplitudes': ('Nominal amplitude per activation window [rad] (empty: amplitude)',
                          None, True),
    'ramp_offset_rate': ('Largest rate of change of kappa toward a goal [rad/s]', (1e-3, 10.0),
                         False),
    'ramp_amplitude_rate': ('Largest rate of change of amplitudes toward a goal [rad/s]',
                            (1e-3, 10.0), False),
    'ramp_spatial_frequency_rate': ('Largest rate of change of eta toward a goal [1/s]',
                                    (1e-3, 10.0), False),
    'ramp_temporal_frequency_rate': ('Largest rate of change of omega toward a goal [rad/s^2]',
                                     (1e-3, 20.0), False),
    'joint_position_limit': ('Commanded |theta| limit [rad]', (0.01, 3.14), False),
    'joint_velocity_limit': ('Commanded |d theta / dt| limit [rad/s]', (0.01, 100.0), False),
    'sigma_lower': ('Lower bound per shape parameter (empty: none)', None, False),
    'sigma_upper': ('Upper bound per shape parameter (empty: none)', None, False),
    'window_count': ("Number of activation windows for the 'peaks*' layouts", (1, 64), True),
    'window_layout': ("Window centres: 'peaks' (highest curvature), 'peaks_and_zeros', "
                      "'joints' (one per driven joint)", None, True),
    'window_centers': ('Explicit window centres mu_j at phase 0 (overrides the layout)', None,
                       True),
    'window_spacing': ('Recirculation spacing in s (0: that of the centres)', (0.0, 6.3), True),
    'window_width': ('Window width psi in units of s', (1e-3, 1e4), True),
    'window_travel': ('Windows move with the wave and recirculate (eq. 15)', None, True),
    'window_ghosts': ('Ghost windows beyond the body ends (continuity at recirculation)', None,
                      True),
    'window_normalize': ('Divide a travelling lattice by its sum at a centre', None, True),
    'window_twists': ('Nominal twist phi_k of each torsional window [rad] (empty: zeros)',
                      None, True),
    'leg_joint_arc_length': ('Arc length of the two distal joints along a leg, base 0 to toe 1',
                             None, True),
    'leg_sigmoid_steepness': ('lambda of the sigmoid leg curve, eq. (19)', (0.01, 1000.0),
                              True),
    'leg_sigmoid_midpoint': ('mu of the sigmoid leg curve, eq. (19)', (0.0, 1.0), True),
    'learned_basis_file': ('.npz with components, mean[, nominal_scores] of a learned basis',
                           None, True),
    'cpg_amplitude_rate': ('a of the CPG amplitude dynamics r_dd = a (a/4 (R - r) - r_d)',
                           (0.01, 1000.0), True),
    'cpg_coupling': ('Nearest-neighbour phase coupling of the CPG [rad/s]', (0.0, 1000.0),
                     True),
}


def descriptor(name: str, default: Any) -> ParameterDescriptor:
    """Descriptor for one key of the controller configuration.

    :param name: parameter name.
    :param default: its default value (decides integer or floating range).
    :return: the descriptor with description, range and read-only flag.
    """
    text, bounds, read_only = SPECS.get(name, ('', None, False))
    desc = ParameterDescriptor(description=text, read_only=read_only)
    if bounds is not None and isinstance(default, bool):
        return desc
    if bounds is not None and isinstance(default, int):
        desc.integer_range = [IntegerRange(from_value=int(bounds[0]), to_value=int(bounds[1]))]
    elif bounds is not None and isinstance(default, float):
        desc.floating_point_range = [FloatingPointRange(from_value=float(bounds[0]),
                                                        to_value=float(bounds[1]))]
    return desc


def declare_all(node: Node, defaults: Mapping[str, Any]) -> Dict[str, Any]:
    """Declare every key of `defaults` on `node` and return the values in force.

    Empty list defaults are declared as double arrays, except for name lists.

    :param node: the node.
    :param defaults: parameter name -> default value.
    :return: name -> value after overrides from the command line or YAML.
    """
    values = {}
    for name, default in defaults.items():
        if isinstance(default, list) and not default:
            # An empty list says nothing of its element type: declare the type explicitly.
            kind = Parameter.Type.STRING_ARRAY if name == 'compliant_parameters' else \
                Parameter.Type.INTEGER_ARRAY if name == 'active_joints' else \
                Parameter.Type.DOUBLE_ARRAY
            node.declare_parameter(name, kind, descriptor(name, default))
            try:
                values[name] = list(node.get_parameter(name).value)
            except ParameterUninitializedException:
                values[name] = []
        else:
            node.declare_parameter(name, default, descriptor(name, default))
            value = node.get_parameter(name).value
            values[name] = list(value) if isinstance(value, (list, tuple)) or \
                hasattr(value, 'tolist') else value
    return values
