"""The controller node's plumbing, shared by the plain and the managed (lifecycle) node.

Translates messages and parameters only; the rule lives in
:class:`shape_compliance.controller.ShapeController`. Owns the watchdog, the live-tuning
ramp and the diagnostics, which are about the loop rather than about shape.

Topics (defaults, all remappable):
  sub /joint_states             sensor_msgs/JointState     efforts (and positions at start)
  sub ~/gait_goal               shape_compliance_msgs/GaitGoal
  pub ~/joint_commands          sensor_msgs/JointState     theta_d by name
  pub ~/commands                std_msgs/Float64MultiArray theta_d in joint_names order
                                                           (ros2_control forward controller)
  pub ~/shape_state             shape_compliance_msgs/ShapeState
  pub ~/gait_goal_status        shape_compliance_msgs/GaitGoalStatus
  pub /diagnostics              diagnostic_msgs/DiagnosticArray
"""

import math
import time
from typing import Any, Dict, List, Optional, Tuple

from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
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
from shape_compliance.loop_stats import LoopStats
from shape_compliance.nodes.parameters import declare_all
from shape_compliance.ros_common.spin import set_realtime_priority
from shape_compliance.tuning import TuningRamp

_LOG_THROTTLE_S = 2.0
_TWO_PI = 2.0 * math.pi


def _float_range(low: float, high: float, text: str) -> ParameterDescriptor:
    return ParameterDescriptor(description=text, floating_point_range=[
        FloatingPointRange(from_value=low, to_value=high)])


#: Node-level parameters beyond the controller configuration: name -> (default, descriptor).
NODE_PARAMETERS: Dict[str, Tuple[Any, ParameterDescriptor]] = {
    'rate': (200.0, _float_range(1.0, 2000.0, 'Control rate [Hz]; dt is measured on the node '
                                              'clock (sim time with use_sim_time)')),
    'trigger': ('timer', ParameterDescriptor(
        description="'timer': integrate at `rate`; 'joint_states': one step per joint state, "
                    'stamped like it (lockstep with a simulator)', read_only=True)),
    'feedback_timeout_periods': (5, ParameterDescriptor(
        description='Watchdog: joint states older than this many periods stop force '
                    'integration', integer_range=[IntegerRange(from_value=1, to_value=10000)])),
    'watchdog_action': ('nominal', ParameterDescriptor(
        description="On stale feedback: 'nominal' relaxes the shape to nominal while the gait "
                    "runs on; 'hold' freezes the command and the gait")),
    'tuning_ramp_time': (1.0, _float_range(0.0, 60.0, 'Time over which live changes of gains, '
                                                      'forcing and limits take effect [s]')),
    'diagnostics_period': (1.0, _float_range(0.05, 60.0, 'Period of /diagnostics [s, wall]')),
    'max_amplitude': (1.2, _float_range(0.0, 3.14, 'Largest amplitude a goal may ask for [rad]')),
    'max_offset': (0.8, _float_range(0.0, 3.14, 'Largest |offset| a goal may ask for [rad]')),
    'max_spatial_frequency': (4.0, _float_range(0.0, 10.0, 'Largest spatial frequency a goal '
                                                           'may ask for')),
    'max_temporal_frequency': (3.0, _float_range(0.0, 20.0, 'Largest |temporal frequency| a '
                                                            'goal may ask for [rad/s]')),
    'input_queue_depth': (100, ParameterDescriptor(
        description='Depth of the /joint_states subscription: a burst is validated (and '
                    'counted) message by message; the newest valid one is used',
        read_only=True, integer_range=[IntegerRange(from_value=1, to_value=10000)])),
    'allow_extra_joints': (False, ParameterDescriptor(
        description='Accept joint states that also carry joints not in joint_names')),
    'thread_priority': (0, ParameterDescriptor(
        description='SCHED_FIFO priority of the control thread, 1-99 (0: the normal '
                    'scheduler); needs CAP_SYS_NICE or an rtprio limit, else a warning',
        read_only=True, integer_range=[IntegerRange(from_value=0, to_value=99)])),
}


class ControllerRuntime:
    """Everything between a ShapeController and the ROS graph, for one node."""

    def __init__(self, node: Node) -> None:
        """Declare parameters on `node` and build the controller (no topics yet).

        :param node: a Node or LifecycleNode.
        :raises ValueError: a ConfigError naming the bad parameter.
        """
        self.node = node
        self.config = declare_all(node, DEFAULTS)
        for name, (default, desc) in NODE_PARAMETERS.items():
            node.declare_parameter(name, default, desc)
        trigger = self.param('trigger')
        if trigger not in ('timer', 'joint_states'):
            raise ValueError(f"parameter 'trigger': must be 'timer' or 'joint_states', "
                             f'got {trigger!r}')
        if self.param('watchdog_action') not in ('nominal', 'hold'):
            raise ValueError("parameter 'watchdog_action': must be 'nominal' or 'hold'")
        self.lockstep = trigger == 'joint_states'
        self.controller = build_controller(self.config)
        set_realtime_priority(self.param('thread_priority'), node.get_logger())
        self.family = self.config['shape_family']
        self.joint_names: List[str] = list(self.config['joint_names'])
        self._index = {name: i for i, name in enumerate(self.joint_names)}
        self._order_cache: Dict[Tuple[str, ...], np.ndarray] = {}
        self._n_windows = getattr(self.controller.shape, 'n_windows', 0)
        self.rejected: Dict[str, int] = {}
        self.received = 0      # joint states taken off the wire
        self.accepted = 0      # of which passed validation
        self.stats = LoopStats(1.0 / self.param('rate'))
        self._ramp: Optional[TuningRamp] = None
        self._active = False
        self._interfaces: List[Any] = []
        self._reset_run_state()
        node.add_on_set_parameters_callback(self._on_set_parameters)

    def param(self, name: str) -> Any:
        """Current value of a parameter."""
        return self.node.get_parameter(name).value

    @property
    def period(self) -> float:
        """The control period [s]."""
        return 1.0 / float(self.param('rate'))

    def _reset_run_state(self) -> None:
        self._effort = np.zeros(len(self.joint_names))
        self._feedback_time: Optional[Time] = None
        self._feedback_stamp = TimeMsg()
        self._last_tick: Optional[Time] = None
        self._started = False
        self.stale = False
        self.watchdog_trips = 0

    # -- interfaces ----------------------------------------------------------------------

    def create_interfaces(self, lifecycle: bool = False) -> None:
        """Create publishers, subscriptions and timers.

        :param lifecycle: create lifecycle publishers (they publish only when active).
        """
        node = self.node
        make_pub = node.create_lifecycle_publisher if lifecycle else node.create_publisher
        qos = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST,
                         reliability=ReliabilityPolicy.RELIABLE)
        self._cmd_pub = make_pub(JointState, '~/joint_commands', qos)
        self._array_pub = make_pub(Float64MultiArray, '~/commands', qos)
        self._state_pub = make_pub(ShapeState, '~/shape_state', qos)
        self._status_pub = make_pub(GaitGoalStatus, '~/gait_goal_status', 10)
        self._diag_pub = make_pub(DiagnosticArray, '/diagnostics', 10)
        self._interfaces = [self._cmd_pub, self._array_pub, self._state_pub, self._status_pub,
                            self._diag_pub,
                            node.create_subscription(
                                JointState, '/joint_states', self._on_joint_state,
                                QoSProfile(depth=self.param('input_queue_depth'),
                                           history=HistoryPolicy.KEEP_LAST,
                                           reliability=ReliabilityPolicy.RELIABLE)),
                            node.create_subscription(GaitGoal, '~/gait_goal', self._on_goal, 10)]
        self._timer = None if self.lockstep else \
            node.create_timer(self.period, self._on_timer)
        from rclpy.clock import Clock, ClockType
        self._diag_timer = node.create_timer(self.param('diagnostics_period'),
                                             self.publish_diagnostics,
                                             clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._cmd_msg = JointState(name=self.joint_names)
        self._array_msg = Float64MultiArray()
        self._state_msg = ShapeState(shape_family=self.family,
                                     names=list(self.controller.shape.names))

    def destroy_interfaces(self) -> None:
        """Remove everything create_interfaces made."""
        node = self.node
        for timer in (self._timer, self._diag_timer):
            if timer is not None:
                node.destroy_timer(timer)
        self._timer = self._diag_timer = None
        for entity in self._interfaces:
            destroy = node.destroy_subscription if hasattr(entity, 'topic_name') and \
                not hasattr(entity, 'publish') else node.destroy_publisher
            destroy(entity)
        self._interfaces = []

    def activate(self) -> None:
        """Start integrating (the next joint state restarts the shape from the robot)."""
        self.controller.reset()
        self._reset_run_state()
        self.stats.restart()
        self._active = True

    def deactivate(self) -> None:
        """Stop integrating and publishing commands."""
        self._active = False

    # -- input ---------------------------------------------------------------------------

    def _reject(self, reason: str, detail: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1
        self.node.get_logger().warning(f'rejected joint state: {detail}',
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
        if unknown and not self.param('allow_extra_joints'):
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
        self.received += 1
        order = self._message_order(msg.name)
        if order is None:
            return
        n = len(msg.name)
        if len(msg.effort) != n:
            self._reject('bad_length', f'{len(msg.effort)} efforts for {n} names')
            return
        effort = np.asarray(msg.effort, dtype=float)[order]
        # Bounded as well as finite: no SEA module reports kN m; 1e300 would overflow J^T tau.
        if not np.all(np.isfinite(effort)) or np.any(np.abs(effort) > 1e4):
            self._reject('non_finite', 'non-finite or absurd effort')
            return
        self.accepted += 1
        if not self._active:
            return
        if not self._started:
            if len(msg.position) != n or not np.all(np.isfinite(msg.position)):
                self._reject('bad_position', 'first joint state needs finite positions')
                return
            self.controller.start_from(np.asarray(msg.position, dtype=float)[order])
            self._started = True
        self._effort = effort
        self._feedback_time = self.node.get_clock().now()
        self._feedback_stamp = msg.header.stamp
        if self.lockstep:
            self._tick(Time.from_msg(msg.header.stamp), msg.header.stamp)

    def _on_goal(self, msg: GaitGoal) -> None:
        reason = self.check_goal(msg)
        status = GaitGoalStatus(accepted=not reason, reason=reason, goal=msg)
        status.header.stamp = self.node.get_clock().now().to_msg()
        log = self.node.get_logger()
        if reason:
            self.rejected['goal'] = self.rejected.get('goal', 0) + 1
            log.warning(f'rejected gait goal: {reason}')
        else:
            self.controller.set_goal(GaitParameters(
                msg.offset, msg.amplitude, msg.spatial_frequency, msg.temporal_frequency,
                tuple(msg.window_amplitudes)))
            log.info(f'gait goal: offset {msg.offset:.3f} amplitude {msg.amplitude:.3f} '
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
        p = self.param
        max_amp = p('max_amplitude')
        amplitudes = [msg.amplitude, *msg.window_amplitudes]
        limits = self.controller.limits
        checks = [
            (0.0 <= msg.amplitude <= max_amp, f'amplitude {msg.amplitude} not in [0, {max_amp}]'),
            (abs(msg.offset) <= p('max_offset'),
             f"|offset| {abs(msg.offset)} > {p('max_offset')}"),
            (0.0 < msg.spatial_frequency <= p('max_spatial_frequency'),
             f'spatial_frequency {msg.spatial_frequency} not in (0, '
             f"{p('max_spatial_frequency')}]"),
            (abs(msg.temporal_frequency) <= p('max_temporal_frequency'),
             f'|temporal_frequency| {abs(msg.temporal_frequency)} > '
             f"{p('max_temporal_frequency')}"),
        ]
        if msg.window_amplitudes:
            checks.append((len(msg.window_amplitudes) == self._n_windows,
                           f'{len(msg.window_amplitudes)} window amplitudes for '
                           f'{self._n_windows} windows'))
            checks.append((all(0.0 <= a <= max_amp for a in msg.window_amplitudes),
                           f'window amplitudes must be in [0, {max_amp}]'))
        peak = abs(msg.offset) + max(amplitudes)
        limit = float(np.min(limits.position_upper))
        checks.append((peak <= limit, f'|offset| + amplitude = {peak:.3f} exceeds the joint '
                                      f'limit {limit}'))
        speed = max(amplitudes) * abs(msg.temporal_frequency)
        checks.append((speed <= limits.velocity,
                       f'peak joint speed {speed:.3f} rad/s exceeds the velocity limit '
                       f'{float(limits.velocity)}'))
        for ok, why in checks:
            if not ok:
                return why
        return ''

    def _on_set_parameters(self, params) -> SetParametersResult:
        # Gains, forcing terms and limits are checked by building a controller from them,
        # then reached over tuning_ramp_time so the command does not jump.
        trial = dict(self.config)
        touched = False
        for param in params:
            if param.name in trial:
                value = param.value
                trial[param.name] = list(value) if hasattr(value, 'tolist') or \
                    isinstance(value, (list, tuple)) else value
                touched = True
            elif param.name == 'watchdog_action' and param.value not in ('nominal', 'hold'):
                return SetParametersResult(successful=False,
                                           reason="watchdog_action must be 'nominal' or 'hold'")
            elif param.name == 'rate' and self._timer is not None:
                return SetParametersResult(successful=False,
                                           reason='rate is fixed while the timer runs')
        if not touched:
            return SetParametersResult(successful=True)
        try:
            candidate = build_controller(trial)
        except ValueError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self._ramp = TuningRamp(self.controller, candidate, self.param('tuning_ramp_time'))
        self.config = trial
        return SetParametersResult(successful=True)

    # -- control tick ----------------------------------------------------------------------

    def _on_timer(self) -> None:
        self._tick(self.node.get_clock().now(), None)

    def _tick(self, now: Time, stamp) -> None:
        if not (self._started and self._active):
            return
        wall = time.perf_counter()
        period = self.period
        if self._last_tick is None:
            dt = period
        else:
            dt = (now - self._last_tick).nanoseconds * 1e-9
            if dt < 0.0:
                # Time went backwards: a simulation reset. Start the shape afresh.
                self.node.get_logger().warning('clock jumped backwards: integrator reset')
                self.controller.reset()
                self.controller.start_from(self._cmd_msg.position if len(
                    self._cmd_msg.position) else self.controller.nominal_command())
                dt = period
            elif dt == 0.0:
                return
        self._last_tick = now
        if not self.lockstep:
            dt = min(dt, 5.0 * period)
        self.stats.start(wall)
        stale = not self.lockstep and (self._feedback_time is None or (
            (now - self._feedback_time).nanoseconds * 1e-9 >
            self.param('feedback_timeout_periods') * period))
        if stale != self.stale:
            self._watchdog_changed(stale)
        if self._ramp is not None and self._ramp.step(dt):
            self._ramp = None
        stamp = stamp if stamp is not None else now.to_msg()
        if stale and self.param('watchdog_action') == 'hold':
            self._cmd_msg.header.stamp = stamp
            self._cmd_pub.publish(self._cmd_msg)
            self.stats.stop(time.perf_counter())
            return
        out = self.controller.step(dt, None if stale else self._effort)
        command = out.command.tolist()
        cmd = self._cmd_msg
        cmd.header.stamp = stamp
        cmd.position = command
        self._cmd_pub.publish(cmd)
        # Measured to the command's hand-over: the latency that matters to the robot.
        self.stats.stop(time.perf_counter())
        self._array_msg.data = command
        self._array_pub.publish(self._array_msg)
        state = self._state_msg
        state.header.stamp = stamp
        state.nominal = out.nominal.tolist()
        state.desired = out.desired.tolist()
        state.desired_velocity = out.desired_velocity.tolist()
        state.external_force = out.external_force.tolist()
        state.shape_force = out.shape_force.tolist()
        state.phase = out.phase % _TWO_PI
        state.feedback_stamp = self._feedback_stamp
        state.feedback_stale = stale
        self._state_pub.publish(state)

    def _watchdog_changed(self, stale: bool) -> None:
        log = self.node.get_logger()
        self.stale = stale
        if stale:
            self.watchdog_trips += 1
            log.warning(f"watchdog: joint states are stale; {self.param('watchdog_action')} "
                        'until they return')
        else:
            log.info('watchdog: joint states are back; integrating forces again')
            self.stats.restart()

    # -- diagnostics -----------------------------------------------------------------------

    def publish_diagnostics(self) -> None:
        """Publish the loop's health on /diagnostics."""
        node = self.node
        now = node.get_clock().now()
        summary = self.stats.summary()
        values = {f'{k}': f'{v:.3f}' for k, v in summary.items()}
        age = math.inf if self._feedback_time is None else \
            (now - self._feedback_time).nanoseconds * 1e-9
        values.update({
            'family': self.family,
            'active': str(self._active).lower(),
            'input_age_ms': f'{age * 1e3:.3f}',
            'watchdog': 'tripped' if self.stale else 'ok',
            'watchdog_trips': str(self.watchdog_trips),
            'rejected_commands': str(self.controller.rejected_commands),
            'tuning_ramp': 'running' if self._ramp is not None else 'idle',
            'joint_states_received': str(self.received),
            'joint_states_accepted': str(self.accepted),
        })
        for reason, count in sorted(self.rejected.items()):
            values[f'rejected_{reason}'] = str(count)
        values['rejected_total'] = str(sum(self.rejected.values()))
        level, message = DiagnosticStatus.OK, 'running'
        if not self._active:
            level, message = DiagnosticStatus.OK, 'inactive'
        elif not self._started:
            level, message = DiagnosticStatus.WARN, 'waiting for joint states'
        elif self.stale:
            level, message = DiagnosticStatus.WARN, 'joint states stale (watchdog)'
        elif summary.get('late_share', 0.0) > 0.005:
            level, message = DiagnosticStatus.WARN, 'loop late'
        if self.controller.rejected_commands:
            level, message = DiagnosticStatus.ERROR, 'non-finite command held back'
        status = DiagnosticStatus(level=level, name=f'{node.get_name()}: shape control loop',
                                  message=message, hardware_id=self.family,
                                  values=[KeyValue(key=k, value=v) for k, v in values.items()])
        array = DiagnosticArray(status=[status])
        array.header.stamp = now.to_msg()
        self._diag_pub.publish(array)
