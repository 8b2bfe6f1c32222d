"""The controller node's plumbing, shared by the plain and the managed (lifecycle) node.

Translates messages and parameters only: the shape rule lives in
:class:`shape_compliance.control.controller.ShapeController`, the rules around the loop (input
gate, watchdog, goal envelope, tick clock, loop health) in :mod:`shape_compliance.supervision`,
the parameters in ``params/schemas/controller.yaml``.

Topics (:data:`TOPICS`; all remappable, relative names resolve in the node's namespace,
``~/`` ones under its name; the subscriptions take QoS overrides, e.g.
``-p qos_overrides./joint_states.subscription.reliability:=best_effort`` for a best-effort
driver).
"""

import math
import threading
import time
from typing import Any, Callable, Dict, List, Optional

from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
from rclpy.qos_overriding_options import QoSOverridingOptions
from rclpy.service import Service
from rclpy.subscription import Subscription
from rclpy.time import Time
from sensor_msgs.msg import JointState
from shape_compliance_msgs.msg import GaitGoal, GaitGoalStatus, ShapeGoal, ShapeState
from shape_compliance_msgs.srv import SetGait
from std_msgs.msg import Float64MultiArray

from shape_compliance.params.configuration import SCHEMA
from shape_compliance.control.factory import build_controller
from shape_compliance.gait import GaitParameters
from shape_compliance.supervision.loop_stats import LoopStats
from shape_compliance.ros_common.parameters import (declare_parameters, parameter_values,
                                                    plain_value)
from shape_compliance.ros_common.spin import set_realtime_priority
from shape_compliance.ros_common.startup import StartupTimeline
from shape_compliance.supervision.deadline import DeadlineLoop
from shape_compliance.supervision.goal_desk import GoalDesk
from shape_compliance.supervision.goal_envelope import GoalEnvelope, Verdict
from shape_compliance.supervision.input_gate import JointStateGate
from shape_compliance.supervision.keyed_goal import GoalKeys
from shape_compliance.supervision.log_throttle import LogThrottle
from shape_compliance.supervision.loop_health import loop_health, LoopSnapshot
from shape_compliance.supervision.overload import OverloadMonitor
from shape_compliance.supervision.parameter_changes import ParameterChanges
from shape_compliance.supervision.tick_clock import TickClock
from shape_compliance.supervision.watchdog import FeedbackWatchdog
from shape_compliance.control.tuning import TuningRamp

#: (direction, name as the node uses it, type, what): the node's topics.
TOPICS = (
    ('sub', 'joint_states', 'sensor_msgs/JointState', 'efforts (and positions at start)'),
    ('sub', '~/gait_goal', 'shape_compliance_msgs/GaitGoal', 'planner goals (version 1)'),
    ('sub', '~/shape_goal', 'shape_compliance_msgs/ShapeGoal', 'keyed planner goals (v2)'),
    ('srv', '~/set_gait', 'shape_compliance_msgs/SetGait', 'a ShapeGoal, answered'),
    ('pub', '~/joint_commands', 'sensor_msgs/JointState', 'theta_d by joint name'),
    ('pub', '~/commands', 'std_msgs/Float64MultiArray',
     'theta_d in joint_names order (ros2_control forward_command_controller)'),
    ('pub', '~/shape_state', 'shape_compliance_msgs/ShapeState', 'sigma_0, sigma_d, forces'),
    ('pub', '~/gait_goal_status', 'shape_compliance_msgs/GaitGoalStatus',
     'accepted or the reason'),
    # Absolute by convention: aggregators and rqt read the one /diagnostics.
    ('pub', '/diagnostics', 'diagnostic_msgs/DiagnosticArray', 'loop health'),
)
_TOPIC = {name.split('/')[-1]: name for _, name, _, _ in TOPICS}
_LOG_THROTTLE_NS = 2_000_000_000
_TWO_PI = 2.0 * math.pi


def joint_states_qos(config: Dict[str, Any]) -> QoSProfile:
    """The joint_states subscription's QoS (REP 2003): the sensor-data profile by default.

    :param config: the node's parameters (``joint_states_qos``, ``input_queue_depth``).
    :return: best effort (sensor_data) or reliable, volatile, keep-last ``input_queue_depth``.
    """
    reliability = ReliabilityPolicy.RELIABLE if config['joint_states_qos'] == 'reliable' \
        else qos_profile_sensor_data.reliability
    return QoSProfile(depth=config['input_queue_depth'], history=HistoryPolicy.KEEP_LAST,
                      reliability=reliability, durability=qos_profile_sensor_data.durability)


class ControllerRuntime:
    """Everything between a ShapeController and the ROS graph, for one node."""

    def __init__(self, node: Node, on_failure: Optional[Callable[[], None]] = None,
                 declared: bool = False) -> None:
        """Declare parameters on `node` and build the controller (no topics yet).

        :param node: a Node or LifecycleNode.
        :param on_failure: called when the control thread ends on an error (the node should
            stop: it no longer commands the robot).
        :param declared: the node has declared the schema's parameters already (a lifecycle
            node does so in its constructor): take the values in force.
        :raises ValueError: a ParameterError or ConfigError naming the bad parameter.
        """
        self.node = node
        self._on_failure = on_failure
        config = parameter_values(node, SCHEMA) if declared else declare_parameters(node, SCHEMA)
        trigger = config['trigger']
        self.trigger = 'feedback' if trigger == 'joint_states' else trigger
        self.parameters = ParameterChanges(config, self.trigger)
        self.lockstep = self.trigger == 'feedback'
        if self.trigger == 'deadline' and node.get_parameter('use_sim_time').value:
            raise ValueError("parameter 'trigger': 'deadline' runs on the steady clock; with "
                             "use_sim_time use 'timer' or 'feedback'")
        if self.trigger == 'deadline' and self.config['deadline_spin_us'] * 1e-6 >= self.period:
            raise ValueError(f"parameter 'deadline_spin_us': must be less than one period "
                             f"({self.period * 1e6:.0f} us at rate {self.config['rate']:g} Hz)")
        self.controller = build_controller(self.config)
        if self.trigger != 'deadline':
            # The executor's thread runs the ticks; with 'deadline' the control thread does,
            # and takes the priority itself when it starts.
            set_realtime_priority(self.config['thread_priority'], node.get_logger())
        # Held by each tick and by whatever changes the controller from a callback: with
        # 'deadline' those run on different threads.
        self._lock = threading.Lock()
        self._loop: Optional[DeadlineLoop] = None
        self.family = self.config['shape_family']
        self.joint_names: List[str] = list(self.config['joint_names'])
        self._keys = GoalKeys.for_shape(self.family, self.controller.shape)
        self._rejection_log = LogThrottle(_LOG_THROTTLE_NS)
        self.gate = JointStateGate(self.joint_names, self.config['allow_extra_joints'],
                                   self._log_rejection)
        self.watchdog = FeedbackWatchdog(self.config['feedback_timeout_periods'],
                                         self.config['watchdog_action'])
        self.clock = TickClock(self.period, self.lockstep)
        self.goals = GoalDesk(self.controller, self.family,
                              self._keys, self.envelope, self._lock, self._log)
        self.stats = LoopStats(self.period)
        self.overload = OverloadMonitor(float(self.config['rate']), self.lockstep)
        self._ramp: Optional[TuningRamp] = None
        self._active = False
        self._interfaces: List[Any] = []
        self._timer = None
        #: The node's start, reported in one line with the first command (then dropped).
        self.startup: Optional[StartupTimeline] = None
        self._reset_run_state()
        node.add_on_set_parameters_callback(self._on_set_parameters)
        node.add_post_set_parameters_callback(self._after_set_parameters)

    @property
    def config(self) -> Dict[str, Any]:
        """Every schema parameter's value in force."""
        return self.parameters.config

    def param(self, name: str) -> Any:
        """Current value of a parameter."""
        return self.config[name]

    @property
    def period(self) -> float:
        """The control period [s]."""
        return 1.0 / float(self.config['rate'])

    @property
    def received(self) -> int:
        """Joint states taken off the wire."""
        return self.gate.received

    @property
    def accepted(self) -> int:
        """Joint states that passed the input gate."""
        return self.gate.accepted

    @property
    def rejected(self) -> Dict[str, int]:
        """Rejections by reason: the gate's, and ``goal`` once a goal was rejected."""
        counts = dict(self.gate.rejected)
        if self.goals.rejected:
            counts['goal'] = self.goals.rejected
        return counts

    @property
    def stale(self) -> bool:
        """Whether the watchdog is tripped."""
        return self.watchdog.stale

    def _reset_run_state(self) -> None:
        # (effort, stamp) of the newest accepted joint state, replaced as one: a tick on the
        # control thread integrates an effort and reports the stamp of the same message.
        self._feedback = (np.zeros(len(self.joint_names)), TimeMsg())
        self._started = False
        self._ticks = 0
        self.watchdog.reset()
        self.clock.reset()

    def envelope(self) -> GoalEnvelope:
        """The goal envelope under the current parameters and limits."""
        limits = self.controller.limits
        return GoalEnvelope.from_parameters(self.config, self.family,
                                            len(self._keys.amplitude_names),
                                            float(np.min(limits.position_upper)),
                                            float(limits.velocity),
                                            len(self._keys.twist_names))

    # -- interfaces ----------------------------------------------------------------------

    def create_interfaces(self, lifecycle: bool = False) -> None:
        """Create publishers, subscriptions and timers.

        :param lifecycle: create lifecycle publishers (they publish only when active).
        """
        node = self.node
        make_pub = node.create_lifecycle_publisher if lifecycle else node.create_publisher
        # A reliable reader that falls behind (a recorder whose process got no CPU for a while)
        # is refilled from the writer's history once the middleware's own buffer is full:
        # 1 s of telemetry at 1 kHz; of commands only what command_history_depth keeps, since a
        # driver that is replayed old commands moves the robot where it no longer should.
        commands_qos = QoSProfile(depth=self.config['command_history_depth'],
                                  history=HistoryPolicy.KEEP_LAST,
                                  reliability=ReliabilityPolicy.RELIABLE)
        state_qos = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_LAST,
                               reliability=ReliabilityPolicy.RELIABLE)
        self._cmd_pub = make_pub(JointState, _TOPIC['joint_commands'], commands_qos)
        self._array_pub = make_pub(Float64MultiArray, _TOPIC['commands'], commands_qos)
        self._state_pub = make_pub(ShapeState, _TOPIC['shape_state'], state_qos)
        self._status_pub = make_pub(GaitGoalStatus, _TOPIC['gait_goal_status'], 10)
        self._diag_pub = make_pub(DiagnosticArray, _TOPIC['diagnostics'], 10)
        # qos_overrides.<topic>.subscription.{reliability,depth,...} let a best-effort sensor
        # driver feed the controller without code changes.
        overridable = QoSOverridingOptions.with_default_policies()
        self._interfaces = [self._cmd_pub, self._array_pub, self._state_pub, self._status_pub,
                            self._diag_pub,
                            node.create_subscription(ShapeGoal, _TOPIC['shape_goal'],
                                                     self._on_shape_goal, 10,
                                                     qos_overriding_options=overridable),
                            node.create_service(SetGait, _TOPIC['set_gait'], self._on_set_gait),
                            node.create_subscription(
                                JointState, _TOPIC['joint_states'], self._on_joint_state,
                                joint_states_qos(self.config), qos_overriding_options=overridable),
                            node.create_subscription(GaitGoal, _TOPIC['gait_goal'], self._on_goal,
                                                     10, qos_overriding_options=overridable)]
        self._timer = node.create_timer(self.period, self._on_timer) \
            if self.trigger == 'timer' else None
        self._diag_timer = node.create_timer(self.config['diagnostics_period'],
                                             self.publish_diagnostics,
                                             clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._cmd_msg = JointState(name=self.joint_names)
        self._array_msg = Float64MultiArray()
        self._state_msg = ShapeState(shape_family=self.family,
                                     names=list(self.controller.shape.names))
        if self.trigger == 'deadline':
            self._loop = DeadlineLoop(self.period, self._on_timer,
                                      spin_s=self.config['deadline_spin_us'] * 1e-6,
                                      on_start=self._on_loop_start,
                                      on_error=self._on_loop_error)
            self._loop.start()

    def _on_loop_start(self) -> None:
        set_realtime_priority(self.config['thread_priority'], self.node.get_logger())

    def _on_loop_error(self, exc: BaseException) -> None:
        self.node.get_logger().fatal(f'control thread stopped: {exc!r}')
        if self._on_failure is not None:
            self._on_failure()

    @property
    def loop_error(self) -> Optional[BaseException]:
        """What ended the control thread, if it failed."""
        return None if self._loop is None else self._loop.error

    def destroy_interfaces(self) -> None:
        """Remove everything create_interfaces made."""
        node = self.node
        if self._loop is not None:
            # Before the publishers go: the thread publishes from them.
            self._loop.stop()
            self._loop = None
        for timer in (self._timer, self._diag_timer):
            if timer is not None:
                node.destroy_timer(timer)
        self._timer = self._diag_timer = None
        for entity in self._interfaces:
            if isinstance(entity, Subscription):
                node.destroy_subscription(entity)
            elif isinstance(entity, Service):
                node.destroy_service(entity)
            else:
                node.destroy_publisher(entity)
        self._interfaces = []

    def activate(self) -> None:
        """Start integrating (the next joint state restarts the shape from the robot)."""
        with self._lock:
            self.controller.reset()
            self._reset_run_state()
            self.stats.restart()
            self._active = True

    def deactivate(self) -> None:
        """Stop integrating and publishing commands."""
        self._active = False

    # -- input ---------------------------------------------------------------------------

    def _log_rejection(self, reason: str, detail: str) -> None:
        held = self._rejection_log.admit(time.monotonic_ns())
        if held is not None:
            self.node.get_logger().warning(
                f'rejected joint state: {detail}' +
                (f' ({held} more rejected since the last report)' if held else ''))

    def _on_joint_state(self, msg: JointState) -> None:
        # Timed only while the loop is behind (OverloadMonitor): one attribute read else.
        taken = time.perf_counter() if self.overload.profiling else 0.0
        admitted = self.gate.admit(msg.name, msg.effort)
        if admitted is None or not self._active:
            return
        effort, order = admitted
        if not self._started:
            start = self.gate.start_positions(msg.position, order, len(msg.name))
            if start is None:
                return
            with self._lock:
                self.controller.start_from(start)
                self._started = True
            if self.startup is not None:
                self.startup.mark('first joint state')
        self._feedback = (effort, msg.header.stamp)
        self.watchdog.feed(self.node.get_clock().now().nanoseconds)
        if taken:
            self.overload.add('callback', time.perf_counter() - taken)
        if self.lockstep:
            self._tick(Time.from_msg(msg.header.stamp), msg.header.stamp)

    def _on_goal(self, msg: GaitGoal) -> None:
        verdict = self.goals.take(self.gait_goal(msg), msg.shape_family)
        self._publish_status(verdict, goal=msg)

    def _on_shape_goal(self, msg: ShapeGoal) -> None:
        self._publish_status(self.goals.take_keyed(msg.shape_family, msg.names, msg.values),
                             shape_goal=msg)

    def _on_set_gait(self, request: SetGait.Request,
                     response: SetGait.Response) -> SetGait.Response:
        goal = request.goal
        verdict = self.goals.take_keyed(goal.shape_family, goal.names, goal.values)
        status = self._publish_status(verdict, shape_goal=goal)
        response.accepted = status.accepted
        response.code = status.code
        response.reason = status.reason
        response.in_force = status.in_force
        return response

    def _publish_status(self, verdict: Verdict, goal: Optional[GaitGoal] = None,
                        shape_goal: Optional[ShapeGoal] = None) -> GaitGoalStatus:
        status = GaitGoalStatus(accepted=verdict.accepted, code=int(verdict.code),
                                reason=verdict.reason)
        if goal is not None:
            status.goal = goal
        if shape_goal is not None:
            status.shape_goal = shape_goal
        names, values = self.goals.in_force()
        status.in_force = ShapeGoal(shape_family=self.family, names=list(names),
                                    values=list(values))
        status.header.stamp = status.in_force.header.stamp = \
            self.node.get_clock().now().to_msg()
        self._status_pub.publish(status)
        return status

    def gait_goal(self, msg: GaitGoal) -> GaitParameters:
        """The goal a GaitGoal (version 1) asks for (the twists in force stay)."""
        return self.goals.gait_goal(msg.offset, msg.amplitude, msg.spatial_frequency,
                                    msg.temporal_frequency, msg.window_amplitudes)

    def _log(self, level: str, line: str) -> None:
        # One call site per severity: rclpy refuses another severity from the same line.
        if level == 'warning':
            self.node.get_logger().warning(line)
        else:
            self.node.get_logger().info(line)

    # -- parameters ------------------------------------------------------------------------

    def _on_set_parameters(self, params) -> SetParametersResult:
        reason = self.parameters.refusal(_schema_values(params))
        return SetParametersResult(successful=reason is None, reason=reason or '')

    def _after_set_parameters(self, params) -> None:
        changes = self.parameters.take(_schema_values(params))
        if not changes:
            return
        self.gate.allow_extra_joints = self.config['allow_extra_joints']
        self.watchdog.timeout_periods = self.config['feedback_timeout_periods']
        self.watchdog.action = self.config['watchdog_action']
        self.clock.period = self.period
        self.overload.rate = float(self.config['rate'])
        if self.parameters.rebuilds(changes):
            target = build_controller(self.config)
            with self._lock:
                self._ramp = TuningRamp(self.controller, target,
                                        self.config['tuning_ramp_time'])

    # -- control tick ----------------------------------------------------------------------

    def _on_timer(self) -> None:
        self._tick(self.node.get_clock().now(), None)

    def _tick(self, now: Time, stamp) -> None:
        with self._lock:
            self._tick_locked(now, stamp)

    def _tick_locked(self, now: Time, stamp) -> None:
        if not (self._started and self._active):
            return
        wall = time.perf_counter()
        now_ns = now.nanoseconds
        dt = self.clock.step(now_ns)
        if dt is None:
            return
        if self.clock.jumped:
            # Time went backwards: a simulation reset. Start the shape afresh.
            self.node.get_logger().warning('clock jumped backwards: integrator reset')
            self.controller.reset()
            self.controller.start_from(self._cmd_msg.position if len(
                self._cmd_msg.position) else self.controller.nominal_command())
        self.stats.start(wall)
        if not self.lockstep:
            self._watchdog_changed(self.watchdog.update(now_ns, self.period))
        stale = self.watchdog.stale
        if self._ramp is not None and self._ramp.step(dt):
            self._ramp = None
        stamp = stamp if stamp is not None else now.to_msg()
        if self.watchdog.holding:
            self._cmd_msg.header.stamp = stamp
            self._cmd_pub.publish(self._cmd_msg)
            self.stats.stop(time.perf_counter())
            return
        effort, feedback_stamp = self._feedback
        out = self.controller.step(dt, None if stale else effort)
        profiling = self.overload.profiling
        if profiling:
            stepped = time.perf_counter()
            self.overload.add('tick', stepped - wall)
        command = out.command.tolist()
        cmd = self._cmd_msg
        cmd.header.stamp = stamp
        cmd.position = command
        self._cmd_pub.publish(cmd)
        # Measured to the command's hand-over: the latency that matters to the robot.
        self.stats.stop(time.perf_counter())
        self._ticks += 1
        if self.startup is not None:
            self._report_startup()
        every = self.config['commands_array_decimation']
        if every and self._ticks % every == 0:
            self._array_msg.data = command
            self._array_pub.publish(self._array_msg)
        every = self.config['shape_state_decimation']
        if every and self._ticks % every == 0:
            self._publish_state(stamp, out, feedback_stamp, stale)
        if profiling:
            self.overload.add('publish', time.perf_counter() - stepped)

    def _publish_state(self, stamp, out, feedback_stamp, stale: bool) -> None:
        state = self._state_msg
        state.header.stamp = stamp
        state.nominal = out.nominal.tolist()
        state.desired = out.desired.tolist()
        state.desired_velocity = out.desired_velocity.tolist()
        state.external_force = out.external_force.tolist()
        state.shape_force = out.shape_force.tolist()
        state.phase = out.phase % _TWO_PI
        state.feedback_stamp = feedback_stamp
        state.feedback_stale = stale
        self._state_pub.publish(state)

    def _watchdog_changed(self, stale: Optional[bool]) -> None:
        if stale is None:
            return
        log = self.node.get_logger()
        if stale:
            log.warning(f'watchdog: joint states are stale; {self.watchdog.action} '
                        'until they return')
        else:
            log.info('watchdog: joint states are back; integrating forces again')
            self.stats.restart()

    def _report_startup(self) -> None:
        startup, self.startup = self.startup, None
        startup.mark('first tick')
        self.node.get_logger().info(startup.line('first command'))

    # -- diagnostics -----------------------------------------------------------------------

    def snapshot(self) -> LoopSnapshot:
        """The loop's state for a diagnostics report, now; closes the overload window."""
        node_ns = self.node.get_clock().now().nanoseconds
        # Accepted joint states: a rejected one is owed no tick (and is counted apart).
        behind = self.overload.report(node_ns * 1e-9, time.monotonic(), self.stats.ticks,
                                      self.gate.accepted, self._started and self._active)
        return LoopSnapshot(
            family=self.family, active=self._active, started=self._started,
            stale=self.watchdog.stale,
            input_age=self.watchdog.age(node_ns),
            watchdog_trips=self.watchdog.trips,
            rejected_commands=self.controller.rejected_commands,
            tuning_running=self._ramp is not None, received=self.gate.received,
            accepted=self.gate.accepted, rejected=self.rejected,
            timing=self._timing(), behind=behind, load=self.overload.values)

    def _timing(self) -> Dict[str, float]:
        # Read while the control thread may be writing: a report can be one tick behind.
        timing = self.stats.summary()
        if self._loop is not None:
            timing['overruns'] = float(self._loop.overruns)
            timing['deadlines_skipped'] = float(self._loop.skipped)
        return timing

    def publish_diagnostics(self) -> None:
        """Publish the loop's health on /diagnostics."""
        node = self.node
        level, message, values = loop_health(self.snapshot())
        status = DiagnosticStatus(level=bytes([int(level)]),
                                  name=f'{node.get_name()}: shape control loop',
                                  message=message, hardware_id=self.family,
                                  values=[KeyValue(key=k, value=v) for k, v in values])
        array = DiagnosticArray(status=[status])
        array.header.stamp = node.get_clock().now().to_msg()
        self._diag_pub.publish(array)


def _schema_values(params) -> Dict[str, Any]:
    """name -> plain value of the schema's parameters among rclpy `params`."""
    return {p.name: plain_value(p.value) for p in params if p.name in SCHEMA}


def topics_help() -> str:
    """The node's topics as lines for ``--help``."""
    return 'topics (remappable):\n' + '\n'.join(
        f'  {kind} {name:<20} {kind_type:<38} {what}' for kind, name, kind_type, what in TOPICS)
