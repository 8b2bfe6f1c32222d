"""The controller node: joint efforts in, shape-compliant joint commands out.

Plumbing only; the rule lives in :class:`shape_compliance.controller.ShapeController`.

Topics (defaults, all remappable):
  sub /joint_states                 sensor_msgs/JointState     efforts (and positions at start)
  sub ~/gait_goal                   shape_compliance_msgs/GaitGoal
  pub ~/joint_commands              sensor_msgs/JointState     theta_d by name
  pub ~/commands                    std_msgs/Float64MultiArray theta_d in joint_names order
                                                               (ros2_control forward controller)
  pub ~/shape_state                 shape_compliance_msgs/ShapeState
  pub ~/gait_goal_status            shape_compliance_msgs/GaitGoalStatus
"""

import math
import sys
from typing import Dict, List, Optional, Tuple

import numpy as np
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time
from sensor_msgs.msg import JointState
from shape_compliance_msgs.msg import GaitGoal, GaitGoalStatus, ShapeState
from std_msgs.msg import Float64MultiArray

from shape_compliance.factory import build_controller, DEFAULTS
from shape_compliance.gait import GaitParameters
from shape_compliance.nodes.parameters import declare_all
from shape_compliance.nodes.spin import run, StopFlag

_LOG_THROTTLE_S = 2.0


def _float_range(low: float, high: float, text: str) -> ParameterDescriptor:
    return ParameterDescriptor(description=text, floating_point_range=[
        FloatingPointRange(from_value=low, to_value=high)])


class ControllerNode(Node):
    """rclpy wrapper of a ShapeController."""

    def __init__(self, stop: Optional[StopFlag] = None) -> None:
        super().__init__('shape_controller')
        self._stop = stop
        self._config = declare_all(self, DEFAULTS)
        self.declare_parameter('rate', 200.0, _float_range(
            1.0, 2000.0, 'Control rate [Hz]; dt is measured on the node clock'))
        self.declare_parameter('trigger', 'timer', ParameterDescriptor(
            description="'timer': integrate at `rate`; 'joint_states': one step per joint "
                        'state, stamped like it (lockstep with a simulator)', read_only=True))
        self.declare_parameter('feedback_timeout_periods', 5, ParameterDescriptor(
            description='Joint states older than this many periods stop force integration',
            integer_range=[IntegerRange(from_value=1, to_value=1000)]))
        self.declare_parameter('max_amplitude', 1.2, _float_range(
            0.0, 3.14, 'Largest amplitude a goal may ask for [rad]'))
        self.declare_parameter('max_offset', 0.8, _float_range(
            0.0, 3.14, 'Largest |offset| a goal may ask for [rad]'))
        self.declare_parameter('max_spatial_frequency', 4.0, _float_range(
            0.0, 10.0, 'Largest spatial frequency a goal may ask for'))
        self.declare_parameter('max_temporal_frequency', 3.0, _float_range(
            0.0, 20.0, 'Largest |temporal frequency| a goal may ask for [rad/s]'))
        self.declare_parameter('allow_extra_joints', False, ParameterDescriptor(
            description='Accept joint states that also carry joints not in joint_names'))

        self.controller = build_controller(self._config)
        self.family = self._config['shape_family']
        self.joint_names: List[str] = list(self._config['joint_names'])
        self._index = {name: i for i, name in enumerate(self.joint_names)}
        self._order_cache: Dict[Tuple[str, ...], np.ndarray] = {}
        self._effort = np.zeros(len(self.joint_names))
        self._feedback_time: Optional[Time] = None
        self._last_tick: Optional[Time] = None
        self._started = False
        self.rejected: Dict[str, int] = {}
        self._n_windows = getattr(self.controller.shape, 'n_windows', 0)

        qos = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST,
                         reliability=ReliabilityPolicy.RELIABLE)
        self._cmd_pub = self.create_publisher(JointState, '~/joint_commands', qos)
        self._array_pub = self.create_publisher(Float64MultiArray, '~/commands', qos)
        self._state_pub = self.create_publisher(ShapeState, '~/shape_state', qos)
        self._status_pub = self.create_publisher(GaitGoalStatus, '~/gait_goal_status', 10)
        self.create_subscription(JointState, '/joint_states', self._on_joint_state, qos)
        self.create_subscription(GaitGoal, '~/gait_goal', self._on_goal, 10)
        self._lockstep = self.get_parameter('trigger').value == 'joint_states'
        if self.get_parameter('trigger').value not in ('timer', 'joint_states'):
            raise ValueError("parameter 'trigger': must be 'timer' or 'joint_states'")
        self._timer = None if self._lockstep else \
            self.create_timer(1.0 / self.get_parameter('rate').value, self._on_timer)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._cmd_msg = JointState(name=self.joint_names)
        self._state_msg = ShapeState(shape_family=self.family,
                                     names=list(self.controller.shape.names))
        self.get_logger().info(
            f'{self.family} shape controller on {len(self.joint_names)} joints '
            f'({self.controller.shape.n_params} shape parameters), '
            f"{'lockstep' if self._lockstep else str(self.period_hz) + ' Hz'}")

    @property
    def period_hz(self) -> float:
        """The control rate [Hz]."""
        return float(self.get_parameter('rate').value)

    # -- input ---------------------------------------------------------------------------

    def _reject(self, reason: str, detail: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1
        self.get_logger().warning(f'rejected joint state: {detail}',
                                  throttle_duration_sec=_LOG_THROTTLE_S)

    def _message_order(self, names) -> Optional[np.ndarray]:
        key = tuple(names)
        order = self._order_cache.get(key)
        if order is not None:
            return order
        if len(set(key)) != len(key):
            self._reject('duplicate_names', 'duplicate joint names')
            return None
        unknown = [n for n in key if n not in self._index]
        if unknown and not self.get_parameter('allow_extra_joints').value:
            self._reject('unknown_names', f'unknown joints {unknown[:3]}')
            return None
        missing = set(self.joint_names) - set(key)
        if missing:
            self._reject('missing_names', f'missing joints {sorted(missing)[:3]}')
            return None
        # order[i] = position in the message of configured joint i.
        order = np.array([key.index(n) for n in self.joint_names])
        if len(self._order_cache) < 16:
            self._order_cache[key] = order
        return order

    def _on_joint_state(self, msg: JointState) -> None:
        order = self._message_order(msg.name)
        if order is None:
            return
        n = len(msg.name)
        if len(msg.effort) != n:
            self._reject('bad_length', f'{len(msg.effort)} efforts for {n} names')
            return
        effort = np.asarray(msg.effort, dtype=float)[order]
        if not np.all(np.isfinite(effort)):
            self._reject('non_finite', 'non-finite effort')
            return
        if not self._started:
            if len(msg.position) != n or not np.all(np.isfinite(msg.position)):
                self._reject('bad_position', 'first joint state needs finite positions')
                return
            self.controller.start_from(np.asarray(msg.position, dtype=float)[order])
            self._started = True
        self._effort = effort
        self._feedback_time = self.get_clock().now()
        if self._lockstep:
            self._tick(Time.from_msg(msg.header.stamp), msg.header.stamp)

    def _on_goal(self, msg: GaitGoal) -> None:
        reason = self.check_goal(msg)
        status = GaitGoalStatus(accepted=not reason, reason=reason, goal=msg)
        status.header.stamp = self.get_clock().now().to_msg()
        if reason:
            self.rejected['goal'] = self.rejected.get('goal', 0) + 1
            self.get_logger().warning(f'rejected gait goal: {reason}')
        else:
            self.controller.set_goal(GaitParameters(
                msg.offset, msg.amplitude, msg.spatial_frequency, msg.temporal_frequency,
                tuple(msg.window_amplitudes)))
            self.get_logger().info(
                f'gait goal: offset {msg.offset:.3f} amplitude {msg.amplitude:.3f} '
                f'eta {msg.spatial_frequency:.3f} omega {msg.temporal_frequency:.3f}')
        self._status_pub.publish(status)

    def check_goal(self, msg: GaitGoal) -> str:
        """Why `msg` is outside the safety envelope, or '' when it is acceptable.

        :param msg: the goal.
        :return: the reason for rejecting it, empty if accepted.
        """
        if msg.shape_family and msg.shape_family != self.family:
            return f"goal is for shape family '{msg.shape_family}', running '{self.family}'"
        values = [msg.offset, msg.amplitude, msg.spatial_frequency, msg.temporal_frequency,
                  *msg.window_amplitudes]
        if not all(math.isfinite(v) for v in values):
            return 'non-finite value'
        p = self.get_parameter
        max_amp = p('max_amplitude').value
        checks = [
            (0.0 <= msg.amplitude <= max_amp, f'amplitude {msg.amplitude} not in [0, {max_amp}]'),
            (abs(msg.offset) <= p('max_offset').value,
             f"|offset| {abs(msg.offset)} > {p('max_offset').value}"),
            (0.0 < msg.spatial_frequency <= p('max_spatial_frequency').value,
             f'spatial_frequency {msg.spatial_frequency} not in (0, '
             f"{p('max_spatial_frequency').value}]"),
            (abs(msg.temporal_frequency) <= p('max_temporal_frequency').value,
             f'|temporal_frequency| {abs(msg.temporal_frequency)} > '
             f"{p('max_temporal_frequency').value}"),
        ]
        if msg.window_amplitudes:
            checks.append((len(msg.window_amplitudes) == self._n_windows,
                           f'{len(msg.window_amplitudes)} window amplitudes for '
                           f'{self._n_windows} windows'))
            checks.append((all(0.0 <= a <= max_amp for a in msg.window_amplitudes),
                           f'window amplitudes must be in [0, {max_amp}]'))
        peak = abs(msg.offset) + max([msg.amplitude, *msg.window_amplitudes])
        limit = self.controller.limits.position_upper
        checks.append((peak <= limit, f'|offset| + amplitude = {peak:.3f} exceeds the joint '
                                      f'limit {limit}'))
        speed = max([msg.amplitude, *msg.window_amplitudes]) * abs(msg.temporal_frequency)
        checks.append((speed <= self.controller.limits.velocity,
                       f'peak joint speed {speed:.3f} rad/s exceeds the velocity limit '
                       f'{self.controller.limits.velocity}'))
        for ok, why in checks:
            if not ok:
                return why
        return ''

    def _on_set_parameters(self, params) -> SetParametersResult:
        # Live-tunable gains and limits are checked by building a controller from them.
        trial = dict(self._config)
        for param in params:
            if param.name in trial:
                value = param.value
                trial[param.name] = list(value) if hasattr(value, 'tolist') or \
                    isinstance(value, (list, tuple)) else value
        try:
            candidate = build_controller(trial)
        except ValueError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        if any(param.name in trial for param in params):
            ctl = self.controller
            ctl.dynamics = candidate.dynamics
            ctl.forcing = candidate.forcing
            ctl.limits = candidate.limits
            ctl.gait.rates = candidate.gait.rates
            self._config = trial
        return SetParametersResult(successful=True)

    # -- control tick ----------------------------------------------------------------------

    def _on_timer(self) -> None:
        self._tick(self.get_clock().now(), None)

    def _tick(self, now: Time, stamp) -> None:
        if not self._started:
            return
        period = 1.0 / self.period_hz
        if self._last_tick is None:
            dt = period
        else:
            dt = (now - self._last_tick).nanoseconds * 1e-9
            if dt < 0.0:
                # Time went backwards: a simulation reset. Start the shape afresh.
                self.get_logger().warning('clock jumped backwards: integrator reset')
                self.controller.reset()
                dt = period
            elif dt == 0.0:
                return
        self._last_tick = now
        dt = min(dt, 5.0 * period) if not self._lockstep else dt
        stale = self._feedback_time is None or (
            (self.get_clock().now() - self._feedback_time).nanoseconds * 1e-9 >
            self.get_parameter('feedback_timeout_periods').value * period)
        if self._lockstep:
            stale = False
        out = self.controller.step(dt, None if stale else self._effort)
        stamp = stamp if stamp is not None else now.to_msg()
        command = out.command.tolist()
        cmd = self._cmd_msg
        cmd.header.stamp = stamp
        cmd.position = command
        self._cmd_pub.publish(cmd)
        self._array_pub.publish(Float64MultiArray(data=command))
        state = self._state_msg
        state.header.stamp = stamp
        state.nominal = out.nominal.tolist()
        state.desired = out.desired.tolist()
        state.desired_velocity = out.desired_velocity.tolist()
        state.external_force = out.external_force.tolist()
        state.shape_force = out.shape_force.tolist()
        state.phase = math.fmod(out.phase, 2.0 * math.pi) % (2.0 * math.pi)
        state.feedback_stale = bool(stale)
        self._state_pub.publish(state)


def main(args=None) -> int:
    """Run the controller node until SIGINT/SIGTERM."""
    code = run(ControllerNode, args)
    if args is None:
        sys.exit(code)
    return code


if __name__ == '__main__':
    main()
