"""ROS 2 node ``sim_bridge``: the simulated SEA snake (or hexapod) behind ROS topics.

Thin by design: it declares its parameters from ``bridge_parameters.yaml`` (a bad one ends
the start in one line naming it and its rule, exit code 2), turns them into the plant
(:func:`sim_bridge.plant_config.plant_from_parameters`) and translates messages to and from
the run (:class:`sim_bridge.bridge_run.BridgeRun`: pacing, faults, commands, peg metrics);
the physics is :class:`sim_bridge.plant.simulator.SnakeSimulator` /
:class:`sim_bridge.plant.hexapod.HexapodSimulator`.

Topics (:data:`TOPICS`; relative names resolve in the node's namespace, so a namespaced
bridge and controller pair up; ``/clock`` stays absolute, where every node's time source
reads it)::

  sub  joint_commands                    sensor_msgs/JointState       θ_d by joint name [rad]
                                                                      (``command_topic``)
  pub  joint_states                      sensor_msgs/JointState       θ [rad], θ̇ [rad/s],
                                                                      effort = k·(θ_m − θ) [N·m]
  pub  /clock                            rosgraph_msgs/Clock          sim time, every tick
  pub  sim/body_poses                    geometry_msgs/PoseArray      19 body COM poses, 'world'
  pub  sim/external_force                std_msgs/Float64MultiArray   [total, per push...] [N]
  pub  sim/left_pegs                     std_msgs/Bool (latched)      with >= 3 pegs: False at
                                                                      start, True once the front
                                                                      half has left their hull
  pub  robot_description                 std_msgs/String (latched)    the URDF PyBullet loaded,
                                                                      in standard URDF
                                                                      (description.publish)
  pub  /tf                               tf2_msgs/TFMessage           world -> base_link (ground
                                                                      truth) with every body pose
                                                                      sample (pose_rate); the
                                                                      link transforms too
                                                                      (tf.link_transforms)
  pub  /tf_static                        tf2_msgs/TFMessage (latched) fixed frames (feet, camera)
  pub  sim/pegs                          visualization_msgs/MarkerArray (latched) pegs, obstacles

``sim/external_force``, ``sim/body_poses`` and ``/tf`` are computed and sent only while
something subscribes to them (checked at every sample, so a late subscriber gets the next).

``tf.link_transforms``: robot_state_publisher's job on a Jazzy install (the launch files start
it); ``auto`` publishes them here only where robot_state_publisher is not installed (the PyPI
venv), from the joint states, with :class:`sim_bridge.plant.kinematics.TreeKinematics`.

The command subscription takes QoS overrides
(``qos_overrides./joint_commands.subscription.reliability`` ...).

Commands are matched by name (unknown names ignored, joints not named keep their command); a
message without names is taken as all positions in joint order (snake: head first, hexapod:
leg-major). Velocities [rad/s] and efforts [N·m] are optional, as on the modules: an empty
field or a NaN switches that joint's velocity or effort loop off. A non-finite position, an
infinite velocity or effort, or a length mismatch reject the whole message with a throttled
warning.

Pacing (``mode``):

* ``realtime``: a wall-clock timer at ``publish_rate`` advances physics_rate/publish_rate steps
  per tick, catching up at most 5 ticks at once (the rest is dropped: sim time falls behind).
* ``lockstep``: after publishing a joint state stamped t the bridge waits for a command stamped
  t, applies it and advances one tick. After ``lockstep_timeout`` wall seconds it advances with
  the last command and counts a miss. Until the first command arrives it republishes the tick
  every 50 ms, so the start order of the processes does not matter.

``scenario`` (a YAML file, or a name in ``config/scenarios/``; see
:mod:`sim_bridge.plant.scenarios`) describes robot, start pose, terrain, pushes and faults in one
place. With a scenario the parameters ``initial_joint_positions``, ``base_pose``, ``pushes``
and ``pegs`` are not used; ``sea.*``, ``snake.*``, ``physics_rate``, ``gravity``,
``solver_iterations`` and ``fault.*`` override the scenario where they differ from their
defaults; ``duration`` > 0 overrides its duration and ``seed`` >= 0 its seed;
``stop_when_out_of_pegs`` is on if either says so.

Fault injection (off by default, seeded by ``seed``): ``sea.effort_noise_std`` above the
sensor's 0.001 N m, ``sea.effort_spike_probability`` / ``sea.effort_spike_magnitude``
(reported torque),
``fault.drop_probability`` and ``fault.delay_ticks`` (joint states lost or late),
``fault.stall_joint`` / ``fault.stall_start`` / ``fault.stall_end`` (a motor stops following
commands) and ``fault.restart_at`` (the simulation restarts once: sim time jumps back to 0).

``pushes`` and ``pegs`` are YAML strings (flow style fits on one line), e.g.::

  pushes: "[{links: [3, 4, 5], start: 1.0, end: 3.5, force: 4.0, mode: flatten, ramp: 0.2},
            {links: [9], start: 2, end: 3, force: 1, mode: world, direction: [0, 1, 0]}]"
  pegs: "[{x: -0.3, y: 0.1, radius: 0.02}, [-0.6, -0.1, 0.02]]"

Push ``links`` are body indices: 0 = head module (module 1) ... 17 = module 18, 18 = tail cap.
Optional push keys: ``ramp`` [s], ``line`` ('head_tail' | 'principal', the 'flatten' target)
and ``balance`` (bool: cancel the net force and yaw moment of all balanced pushes together);
see :class:`sim_bridge.plant.simulator.Push`.
"""

from array import array
import sys
import time
from typing import List, Optional, Sequence

from builtin_interfaces.msg import Time as TimeMsg
from geometry_msgs.msg import Pose, PoseArray, TransformStamped
import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.expand_topic_name import expand_topic_name
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.qos_overriding_options import QoSOverridingOptions
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64MultiArray, String
from tf2_msgs.msg import TFMessage

from shape_compliance.params.schema import ParameterError
from shape_compliance.ros_common.parameters import declare_parameters
from shape_compliance.supervision.log_throttle import LogThrottle

from .bridge_run import BridgeRun, TickState
from .plant.kinematics import RobotFrames, Transform
from .pacing import LOCKSTEP_IDLE_PERIOD
from .plant_config import bridge_schema, plant_description, plant_from_parameters, \
    robot_description_urdf

WARN_THROTTLE_NS = 2_000_000_000  # steady clock
#: How long a stopping bridge waits for its last samples to be acknowledged.
FLUSH_TIMEOUT = Duration(seconds=1.0)
#: (direction, name, type, what): the node's topics; the command topic is a parameter.
TOPICS = (
    ('sub', 'joint_commands', 'sensor_msgs/JointState',
     'commands by joint name (parameter command_topic)'),
    ('pub', 'joint_states', 'sensor_msgs/JointState', 'positions, velocities, SEA efforts'),
    ('pub', '/clock', 'rosgraph_msgs/Clock', 'sim time'),
    ('pub', 'sim/body_poses', 'geometry_msgs/PoseArray', 'ground truth, frame world'),
    ('pub', 'sim/external_force', 'std_msgs/Float64MultiArray', 'pushes [N]'),
    ('pub', 'sim/left_pegs', 'std_msgs/Bool', 'latched; with pegs only'),
)
SUMMARY = ('The PyBullet SEA snake or hexapod behind ROS topics (/sim_bridge): joint states '
           'with the\nspring torques as efforts, commands by joint name, /clock.')


def _stamp(ns: int) -> TimeMsg:
    return TimeMsg(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def _stamp_ns(stamp: TimeMsg) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class SimBridgeNode(Node):
    """The bridge node: parameters in, messages out; the run is a :class:`BridgeRun`.

    :param stop: an object with ``set()``; called when the run is over (``duration``
        reached, or the snake left the pegs with ``stop_when_out_of_pegs``).
    :param cli_args: this node's own ROS arguments (in a node container; default: the
        process's).
    :raises ValueError: on an invalid parameter value or scenario.
    """

    def __init__(self, stop=None, cli_args: Optional[List[str]] = None) -> None:
        super().__init__('sim_bridge', cli_args=cli_args)
        self._stop = stop
        self._throttles = {level: LogThrottle(WARN_THROTTLE_NS) for level in ('info', 'warn')}
        # A bad value ends the start in one ParameterError line naming it and its rule.
        p = declare_parameters(self, bridge_schema())
        plant = plant_from_parameters(p)
        if plant.ignored:
            self.get_logger().warn(f'scenario {plant.scenario.name!r} given: ignoring '
                                   f'{list(plant.ignored)}')
        self.plant = plant
        self.scenario = plant.scenario
        self.sim = plant.make_simulator()
        self.run = BridgeRun(self.sim, plant, self, mode=p['mode'],
                             publish_rate=p['publish_rate'], pose_rate=p['pose_rate'],
                             lockstep_timeout=p['lockstep_timeout'],
                             on_finish=self._on_finish)
        self.seed = int(plant.config.seed)
        self.names = list(self.sim.joint_names)
        rate = plant.config.physics_rate
        if abs(self.run.tick_rate - p['publish_rate']) > 1e-9 * rate:
            self.get_logger().warn(f'publish_rate {p["publish_rate"]} Hz does not divide '
                                   f'physics_rate {rate} Hz; publishing at '
                                   f'{self.run.tick_rate} Hz')

        qos = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST,
                         reliability=ReliabilityPolicy.RELIABLE)
        # A reliable reader that falls behind (a recorder starved of CPU) is refilled from the
        # writer's history once the middleware's buffer is full: 1 s at 1 kHz, a few MB.
        # Measured: three 1 kHz topics, the reader's process stopped for 300 ms, lost 1,963
        # of 10,500 samples at depth 10 and none at 1000.
        recorded = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_LAST,
                              reliability=ReliabilityPolicy.RELIABLE)
        self._js_pub = self.create_publisher(JointState, 'joint_states', recorded)
        self._clock_pub = self.create_publisher(ClockMsg, '/clock', recorded)
        self._pose_pub = self.create_publisher(PoseArray, 'sim/body_poses', recorded)
        self._force_pub = self.create_publisher(Float64MultiArray, 'sim/external_force',
                                                recorded)
        latched = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self._left_pub = self.create_publisher(Bool, 'sim/left_pegs', latched) \
            if self.run.pegs.has_pegs else None
        self._command_sub = self.create_subscription(
            JointState, p['command_topic'], self._on_command, qos,
            qos_overriding_options=QoSOverridingOptions.with_default_policies())
        # Wall-clock timers even when use_sim_time is set: this node is the one making /clock.
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        period = 1.0 / self.run.tick_rate if self.run.mode == 'realtime' \
            else LOCKSTEP_IDLE_PERIOD
        self.create_timer(period, self._on_timer, clock=steady)
        self._wait_for = p['wait_for_subscribers']
        self._wait_topics = p['wait_for_topics'].split()
        for topic in self._wait_topics:
            try:
                expand_topic_name(topic, self.get_name(), self.get_namespace())
            except Exception:  # noqa: B902 - rcl's own exception types, not exported stably
                raise ParameterError('wait_for_topics', f'{topic!r} is not a topic name',
                                     p['wait_for_topics']) from None
        self._pose_msg: Optional[PoseArray] = None
        self._clock_msg = ClockMsg()
        self._state: Optional[TickState] = None
        self._state_msg: Optional[JointState] = None
        if self._left_pub is not None:
            self._left_pub.publish(Bool(data=False))
        self._describe(p, latched)
        self._start_clock()
        where = f'scenario {self.scenario.name!r}, ' if self.scenario is not None else ''
        faults = f', faults {plant.faults}' if plant.faults.any else ''
        sea = self.sim.sea
        self.get_logger().info(
            f'{where}{self.sim.n_joints}-joint SEA {plant.robot} ({sea.params.control_strategy}'
            f', k {np.median(sea.stiffness):g} N m/rad), {self.run.mode}, physics {rate:g} Hz, '
            f'joint states {self.run.tick_rate:g} Hz ({self.run.substeps} steps/tick), commands '
            f'on {p["command_topic"]}, duration {self.run.duration:g} s, seed {self.seed}'
            f'{faults}')

    def _describe(self, p, latched: QoSProfile) -> None:
        # robot_description and /tf_static once (latched), /tf with every joint state.
        urdf = robot_description_urdf(p)
        links = p['tf.link_transforms']
        if links == 'auto':
            links = 'none' if _has_package('robot_state_publisher') else 'bridge'
        root = plant_description(self.plant.config).links[0]
        self.frames = RobotFrames(urdf, root.com, p['tf.world_frame'], links == 'bridge',
                                  p['tf.frame_prefix'])
        self._world_frame = p['tf.world_frame']
        self._tf_msg: Optional[TFMessage] = None
        if p['description.publish']:
            self.create_publisher(String, 'robot_description', latched).publish(
                String(data=urdf))
        self._tf_pub = self.create_publisher(TFMessage, '/tf', 100)
        static = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                            reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.create_publisher(TFMessage, '/tf_static', static).publish(
            TFMessage(transforms=[_tf(t, TimeMsg()) for t in self.frames.static()]))
        markers = _peg_markers(self.plant.config, self._world_frame)
        if markers is not None:
            self.create_publisher(type(markers), 'sim/pegs', latched).publish(markers)

    # ----------------------------------------------------------------------------- the run
    def _start_clock(self) -> None:
        # In lockstep the answer to tick 0 needs its way back too: started before the
        # controller's publisher is matched (at once, in one process), the first command is
        # lost and the run waits an idle period for the tick to be said again.
        if self._wait_for and (self._js_pub.get_subscription_count() < self._wait_for or any(
                self.count_subscribers(topic) == 0 for topic in self._wait_topics) or (
                self.run.mode == 'lockstep' and self._command_sub.get_publisher_count() == 0)):
            return
        self._wait_for = 0
        self.run.start()

    def _on_timer(self) -> None:
        if self._wait_for:
            self._start_clock()
        self.run.on_timer()

    def _on_command(self, msg: JointState) -> None:
        self.run.on_command(msg.name, msg.position, _stamp_ns(msg.header.stamp), msg.velocity,
                            msg.effort)

    def _on_finish(self) -> None:
        if self._stop is not None:
            self._stop.set()

    # ----------------------------------------------------------------------------- RunOutput
    def joint_state(self, state: TickState) -> None:
        """Publish a joint state (the run's :class:`RunOutput`).

        :param state: the state.
        """
        if state is not self._state:
            # A tick said again is the very same message; arrays of doubles skip the
            # generated setters' per-element checks, and the names are set once.
            js = self._state_msg
            if js is None:
                js = self._state_msg = JointState(name=self.names)
            js.header.stamp = _stamp(state.stamp_ns)
            js.position = array('d', state.position)
            js.velocity = array('d', state.velocity)
            js.effort = array('d', state.effort)
            self._state = state
        self._js_pub.publish(self._state_msg)

    def _fill_tf(self, frames, stamp: TimeMsg) -> None:
        # Built once and filled in place, like the body poses: every joint state has one.
        msg = self._tf_msg
        if msg is None or len(msg.transforms) != len(frames):
            msg = self._tf_msg = TFMessage(transforms=[_tf(t, stamp) for t in frames])
            return
        for out, t in zip(msg.transforms, frames):
            out.header.stamp = stamp
            v, q = out.transform.translation, out.transform.rotation
            v.x, v.y, v.z = t.translation
            q.x, q.y, q.z, q.w = t.rotation

    def tick(self, time_ns: int, poses: bool) -> None:
        """Publish the tick's /clock and external force, and the body poses.

        :param time_ns: sim time [ns].
        :param poses: whether to publish the body poses too.
        """
        stamp = _stamp(time_ns)
        self._clock_msg.clock = stamp
        self._clock_pub.publish(self._clock_msg)
        # What nobody subscribes to is neither computed nor sent: in lockstep every
        # microsecond of a tick is one the simulation waits (a recorder subscribes to all).
        if self._force_pub.get_subscription_count():
            total, per_push = self.sim.external_force()
            self._force_pub.publish(Float64MultiArray(data=[total] + per_push.tolist()))
        if not poses:
            return
        if self._pose_pub.get_subscription_count():
            self._pose_pub.publish(self._poses(stamp))
        if self._tf_pub.get_subscription_count():
            # /tf with the poses, not every joint state: at 200 Hz its 19 transforms cost a
            # third of a tick, enough for a realtime bridge on a busy machine to fall behind.
            com, orn = self.sim.base_pose()
            q = self.sim.joint_positions()  # no sensor read: the noise draws stay the run's
            self._fill_tf(self.frames.moving(com, orn, dict(zip(self.names, q.tolist()))), stamp)
            self._tf_pub.publish(self._tf_msg)

    def left_pegs(self) -> None:
        """Publish that the front half has left the pegs."""
        if self._left_pub is not None:
            self._left_pub.publish(Bool(data=True))

    def log(self, level: str, text: str, throttle: bool = False) -> None:
        """Log a line of the run.

        :param level: 'info' or 'warn'.
        :param text: the line.
        :param throttle: at most one such line of this level per ``WARN_THROTTLE_NS``.
        """
        if throttle:
            held = self._throttles[level].admit(time.monotonic_ns())
            if held is None:
                return
            if held:
                text += f' ({held} more such lines held back)'
        # One call site per severity: rclpy refuses a call site whose severity changes
        # between calls (it raised mid-run when a warning followed an info line).
        logger = self.get_logger()
        if level == 'warn':
            logger.warning(text)
        else:
            logger.info(text)

    def _poses(self, stamp: TimeMsg) -> PoseArray:
        pos, orn = self.sim.body_poses()
        msg = self._pose_msg
        if msg is None or len(msg.poses) != len(pos):
            # Built once and filled in place: making 19 Pose messages per sample cost 6x more.
            msg = self._pose_msg = PoseArray()
            msg.header.frame_id = self._world_frame
            msg.poses = [Pose() for _ in range(len(pos))]
        msg.header.stamp = stamp
        for pose, p, o in zip(msg.poses, pos.tolist(), orn.tolist()):
            point, quat = pose.position, pose.orientation
            point.x, point.y, point.z = p
            quat.x, quat.y, quat.z, quat.w = o
        return msg

    def summary(self) -> str:
        """One line on how the run went (ticks, misses, drops, faults, rejected commands).

        :return: the line.
        """
        return self.run.summary()

    def on_stop(self) -> None:
        """Log the run's summary (after spinning, alone or in a node container).

        First the last samples are seen acknowledged by every reliable reader (a recorder, a
        test): destroyed at once, the writers would take the run's last ticks with them.
        """
        for pub in (self._js_pub, self._clock_pub, self._pose_pub, self._force_pub):
            pub.wait_for_all_acked(FLUSH_TIMEOUT)
        self.get_logger().info(self.summary())

    def destroy_node(self) -> None:
        """Close the simulator, then destroy the node."""
        self.sim.close()
        super().destroy_node()


def _has_package(name: str) -> bool:
    # Installed as an ament package (a Jazzy install), whether or not it runs now.
    try:
        from ament_index_python.packages import get_package_prefix, PackageNotFoundError
    except ImportError:
        return False
    try:
        get_package_prefix(name)
    except (PackageNotFoundError, OSError, ValueError):
        # OSError: no AMENT_PREFIX_PATH at all (a venv without ROS), so nothing is installed.
        return False
    return True


def _tf(t: Transform, stamp: TimeMsg) -> TransformStamped:
    msg = TransformStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = t.parent
    msg.child_frame_id = t.child
    v, q = msg.transform.translation, msg.transform.rotation
    v.x, v.y, v.z = t.translation
    q.x, q.y, q.z, q.w = t.rotation
    return msg


def _peg_markers(config, frame: str):
    # The pegs as cylinders for a 3D view; None where visualization_msgs is not installed.
    try:
        from visualization_msgs.msg import Marker, MarkerArray
    except ImportError:
        return None
    out = MarkerArray()
    for i, peg in enumerate(config.pegs):
        m = Marker()
        m.header.frame_id = frame
        m.ns, m.id, m.type, m.action = 'pegs', i, Marker.CYLINDER, Marker.ADD
        m.pose.position.x, m.pose.position.y = float(peg.x), float(peg.y)
        m.pose.position.z = float(peg.height) / 2
        m.pose.orientation.w = 1.0
        m.scale.x = m.scale.y = 2.0 * float(peg.radius)
        m.scale.z = float(peg.height)
        m.color.r, m.color.g, m.color.b, m.color.a = 0.55, 0.45, 0.35, 1.0
        out.markers.append(m)
    return out


def main(args: Optional[Sequence[str]] = None) -> int:
    """Entry point of the ``sim_bridge`` console script.

    :param args: command line (default ``sys.argv``).
    :return: exit code: 0 on SIGINT/SIGTERM or when the run is over, 2 on bad parameters.
    """
    from shape_compliance.ros_common.spin import run
    from shape_compliance.ros_common.usage import answer_command_line

    topics = 'topics (remappable):\n' + '\n'.join(
        f'  {kind} {name:<32} {kind_type:<28} {what}' for kind, name, kind_type, what in TOPICS)
    code = answer_command_line(args, 'sim_bridge', SUMMARY, bridge_schema(), topics)
    if code is not None:
        return code

    return run(lambda stop: SimBridgeNode(stop), list(args) if args is not None else None,
               on_stop=SimBridgeNode.on_stop)


if __name__ == '__main__':
    sys.exit(main())
