"""ROS 2 node ``sim_bridge``: the simulated SEA snake (or hexapod) behind ROS topics.

Thin by design: it declares parameters, turns them (or a scenario file) into a simulator
configuration, and translates messages; the physics is
:class:`sim_bridge.simulator.SnakeSimulator` / :class:`sim_bridge.hexapod.HexapodSimulator`.

Topics (defaults)::

  sub  /shape_controller/joint_commands  sensor_msgs/JointState       θ_d by joint name [rad]
  pub  /joint_states                     sensor_msgs/JointState       θ [rad], θ̇ [rad/s],
                                                                      effort = k·(θ_m − θ) [N·m]
  pub  /clock                            rosgraph_msgs/Clock          sim time, every tick
  pub  /sim/body_poses                   geometry_msgs/PoseArray      19 body COM poses, 'world'
  pub  /sim/external_force               std_msgs/Float64MultiArray   [total, per push...] [N]
  pub  /sim/left_pegs                    std_msgs/Bool (latched)      with >= 3 pegs: False at
                                                                      start, True once the front
                                                                      half has left their hull

Commands are matched by name (unknown names ignored, joints not named keep their command); a
message without names is taken as all positions in joint order (snake: head first, hexapod:
leg-major). Non-finite values or a name/position length mismatch reject the whole message with
a throttled warning.

Pacing (``mode``):

* ``realtime``: a wall-clock timer at ``publish_rate`` advances physics_rate/publish_rate steps
  per tick, catching up at most 5 ticks at once (the rest is dropped: sim time falls behind).
* ``lockstep``: after publishing a joint state stamped t the bridge waits for a command stamped
  t, applies it and advances one tick. After ``lockstep_timeout`` wall seconds it advances with
  the last command and counts a miss. Until the first command arrives it republishes the tick
  every 50 ms, so the start order of the processes does not matter.

``scenario`` (a YAML file, or a name in ``config/scenarios/``; see :mod:`sim_bridge.scenarios`)
describes robot, start pose, terrain, pushes and faults in one place. With a scenario the
parameters ``initial_joint_positions``, ``base_pose``, ``pushes`` and ``pegs`` are not used;
``sea.*``, ``snake.*``, ``physics_rate``, ``gravity``, ``solver_iterations`` and ``fault.*``
override the scenario where they differ from their defaults; ``duration`` > 0 overrides its
duration and ``seed`` >= 0 its seed; ``stop_when_out_of_pegs`` is on if either says so.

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
see :class:`sim_bridge.simulator.Push`.
"""

from dataclasses import fields
import sys
from typing import Any, Dict, Optional, Sequence, Tuple

from builtin_interfaces.msg import Time as TimeMsg
from geometry_msgs.msg import Pose, PoseArray
import numpy as np
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64MultiArray

from .bridge_run import BridgeRun, TickState
from .pacing import LOCKSTEP_IDLE_PERIOD
from .plant_config import plant_from_parameters, ROBOT_DEFAULT
from .sea import SEAParams
from .snake import SnakeParams

WARN_THROTTLE = 2.0  # s wall

# name -> (default, description, (low, high) or None)
TOP_PARAMETERS: Dict[str, Tuple[Any, str, Optional[Tuple[float, float]]]] = {
    'scenario': ('', 'Scenario YAML (a path, or a name in config/scenarios); empty: the '
                 'simulation is described by the parameters below', None),
    'physics_rate': (1000.0, 'Physics steps per simulated second [Hz] (explicit SEA spring: '
                     '>= 500)', (500.0, 20000.0)),
    'publish_rate': (200.0, 'Joint-state ticks per simulated second [Hz]; physics_rate / '
                     'publish_rate steps per tick', (1.0, 2000.0)),
    'pose_rate': (50.0, '/sim/body_poses rate [Hz, sim time]; 0 = off', (0.0, 2000.0)),
    'mode': ('realtime', "'realtime' (wall-clock paced) or 'lockstep' (wait for the command "
             'stamped like the last joint state)', None),
    'lockstep_timeout': (1.0, 'Lockstep: wall seconds to wait for a command before advancing '
                         'with the last one', (0.001, 3600.0)),
    'command_topic': ('/shape_controller/joint_commands', 'sensor_msgs/JointState commands '
                      '(positions by joint name) [rad]', None),
    'duration': (0.0, 'Simulated seconds to run, then exit with code 0; 0 = forever (or the '
                 "scenario's duration)", (0.0, 1e9)),
    'stop_when_out_of_pegs': (False, 'End the run (exit 0) once the front half of the snake '
                              "has left the pegs' convex hull (Fig. 10)", None),
    'wait_for_subscribers': (0, 'Publish nothing until /joint_states has this many '
                             'subscribers (e.g. 2: controller and recorder), so that a '
                             'recorded run starts at its first tick', (0, 100)),
    'wait_for_topics': ('', 'With wait_for_subscribers: also wait until each of these topics '
                        '(space-separated, e.g. "/sim/body_poses /clock") has a subscriber, '
                        'for a recorder that finds the bridge\'s other topics after it starts',
                        None),
    'gui': (False, 'Open the PyBullet GUI', None),
    'seed': (-1, 'Seed of every random draw (sensor noise, faults, random terrain); -1: the '
             "scenario's seed, or 0", (-1, 2 ** 31 - 1)),
    'gravity': (9.81, 'Gravitational acceleration [m/s^2], toward -z', (0.0, 100.0)),
    'initial_joint_positions': ([0.0] * 18, 'Joint angles at start, head first [rad]', None),
    'base_pose': ([0.0, 0.0, 0.0], 'Head module at start: [x m, y m, yaw rad], on the ground',
                  None),
    'pushes': ('[]', 'Scripted forces, YAML list of {links, start, end, force [N], mode '
               "('flatten'|'world'), direction, ramp [s], line ('head_tail'|'principal'), "
               'balance (bool)}; links are body indices 0 (head) .. 18 (tail cap)', None),
    'pegs': ('[]', 'Static cylinders, YAML list of {x, y, radius[, height]} or [x, y, radius] '
             '[m]', None),
    'peg_friction': (1.0, 'Peg friction (multiplied with the snake friction)', (0.0, 10.0)),
    'solver_iterations': (50, 'PyBullet solver iterations', (1, 1000)),
}

SEA_DOC = {
    'control_strategy': ("Module firmware: 'strategy3' (position PID on the output into the "
                         "PWM), 'strategy4' (position PID into a torque loop), 'motor_servo' "
                         "(motor angle servoed, the first model); empty: the robot's default "
                         '(snake strategy3, hexapod strategy4)', None),
    'stiffness': ('Spring stiffness k [N m/rad]', (0.01, 1e4)),
    'stiffnesses': ('Per-module stiffnesses [N m/rad], one per joint, head first; empty: '
                    'stiffness (or its spread) for all', None),
    'stiffness_spread': ("Draw each module's stiffness (seeded) with the spread of the lab's "
                         'logs around stiffness', None),
    'damping': ('Damping on the spring deflection rate [N m s/rad]', (0.0, 100.0)),
    'hysteresis_torque': ("Half-height of the rubber's hysteresis loop [N m]; 0: off",
                          (0.0, 100.0)),
    'hysteresis_deflection': ('Deflection over which the hysteresis builds up [rad]',
                              (1e-6, 1.0)),
    'torque_limit': ('Peak motor torque, also the stall torque at full PWM [N m]',
                     (0.01, 1e3)),
    'no_load_speed': ('Output speed at full PWM without load [rad/s]', (0.01, 1e3)),
    'motor_inertia': ('Rotor and gear inertia at the output [kg m^2]', (1e-9, 10.0)),
    'strategy3_kp': ('strategy3 position gain [PWM/rad]', (0.0, 1e4)),
    'strategy3_ki': ('strategy3 integral gain [PWM/(rad s)]', (0.0, 1e4)),
    'strategy3_kd': ('strategy3 derivative gain [PWM s/rad]', (0.0, 1e4)),
    'strategy3_i_clamp': ('strategy3 bound of the integral term [PWM]', (0.0, 1.0)),
    'strategy4_kp': ('strategy4 position gain, the virtual stiffness [N m/rad]', (0.0, 1e4)),
    'strategy4_kd': ('strategy4 derivative gain [N m s/rad]', (0.0, 1e4)),
    'strategy4_max_effort': ('strategy4 bound of the effort target [N m]', (0.01, 1e3)),
    'torque_kp': ('strategy4 torque-loop gain [PWM/(N m)]', (0.0, 1e4)),
    'torque_kd': ('strategy4 torque-loop derivative gain [PWM s/(N m)]', (0.0, 1e4)),
    'torque_ff': ('strategy4 effort feed-forward [PWM/(N m)]', (0.0, 1e4)),
    'torque_lowpass': ("strategy4 time constant of the torque loop's output filter [s]",
                       (0.0, 10.0)),
    'motor_gain': ('motor_servo: motor position-loop gain [1/s] (gain / physics_rate < 1)',
                   (0.1, 1e4)),
    'motor_max_velocity': ('motor_servo: motor speed limit [rad/s]', (0.01, 1e3)),
    'joint_limit': ('Commands are clipped to +-joint_limit [rad]', (0.01, 3.15)),
    'effort_noise_std': ("Gaussian noise on the reported effort [N m]: 0.001 the sensor's, "
                         'larger a fault', (0.0, 100.0)),
    'effort_bias': ('Offset on the reported effort [N m]', (-100.0, 100.0)),
    'effort_spike_probability': ('Fault: probability per joint and tick of a spike on the '
                                 'reported effort', (0.0, 1.0)),
    'effort_spike_magnitude': ('Fault: size of an effort spike, random sign [N m]',
                               (0.0, 1e3)),
}

SNAKE_DOC = {
    'friction_mode': ("'isotropic' (braided sleeve) or 'anisotropic' (low axial, high "
                      'lateral)', None),
    'friction': ('Isotropic snake-ground friction coefficient', (0.0, 10.0)),
    'friction_axial': ('Anisotropic: nominal coefficient along the body axis', (0.0, 10.0)),
    'friction_lateral': ('Anisotropic: nominal coefficient sideways', (0.0, 10.0)),
    'self_collision': ('Collide non-adjacent modules with each other', None),
}

FAULT_PARAMETERS: Dict[str, Tuple[Any, str, Optional[Tuple[float, float]]]] = {
    'drop_probability': (0.0, 'Probability that a tick\'s joint state is not published (in '
                         'lockstep the bridge then advances at once with the last command)',
                         (0.0, 1.0)),
    'delay_ticks': (0, 'Joint states reach the controller this many ticks late (stamped with '
                    'their measurement time; /clock is not delayed)', (0, 10000)),
    'stall_joint': ('', 'Name of a joint whose motor stops following commands from '
                    'stall_start to stall_end; empty: none', None),
    'stall_start': (0.0, 'Stall begins [s, sim time]', (0.0, 1e9)),
    'stall_end': (0.0, 'Stall ends [s, sim time]; <= stall_start: never', (0.0, 1e9)),
    'restart_at': (0.0, 'Reset the simulation once at this sim time [s] (time jumps back to '
                   '0, the robot to its start pose; duration then counts from the restart); '
                   '0 = never', (0.0, 1e9)),
}


def _descriptor(text: str, default: Any, bounds) -> ParameterDescriptor:
    # Everything is read at start-up only, so changing it later would silently do nothing.
    # An empty list has no element type to declare: let the parameter file give doubles.
    desc = ParameterDescriptor(description=text, read_only=True,
                               dynamic_typing=isinstance(default, list) and not default)
    if bounds is None or isinstance(default, bool):
        return desc
    if isinstance(default, int):
        desc.integer_range = [IntegerRange(from_value=int(bounds[0]), to_value=int(bounds[1]))]
    elif isinstance(default, float):
        desc.floating_point_range = [FloatingPointRange(from_value=float(bounds[0]),
                                                        to_value=float(bounds[1]))]
    return desc


def _plain(value: Any) -> Any:
    """A parameter value as ROS gives it: tuples (and ROS arrays) as lists."""
    return value if isinstance(value, (str, bool, int, float)) else list(value)


def _stamp(ns: int) -> TimeMsg:
    return TimeMsg(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def _stamp_ns(stamp: TimeMsg) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class SimBridgeNode(Node):
    """The bridge node: parameters in, messages out; the run is a :class:`BridgeRun`.

    :param stop: an object with ``set()``; called when the run is over (``duration``
        reached, or the snake left the pegs with ``stop_when_out_of_pegs``).
    :raises ValueError: on an invalid parameter value or scenario.
    """

    def __init__(self, stop=None) -> None:
        super().__init__('sim_bridge')
        self._stop = stop
        try:
            p = self._declare_parameters()
        except ParameterException as exc:
            # e.g. [0, 0, ...] in YAML is an integer array where doubles are declared.
            raise ValueError(f'bad parameter: {exc}') from exc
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
        self._js_pub = self.create_publisher(JointState, '/joint_states', qos)
        self._clock_pub = self.create_publisher(ClockMsg, '/clock', qos)
        self._pose_pub = self.create_publisher(PoseArray, '/sim/body_poses', qos)
        self._force_pub = self.create_publisher(Float64MultiArray, '/sim/external_force', qos)
        latched = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self._left_pub = self.create_publisher(Bool, '/sim/left_pegs', latched) \
            if self.run.pegs.has_pegs else None
        self.create_subscription(JointState, p['command_topic'], self._on_command, qos)
        # Wall-clock timers even when use_sim_time is set: this node is the one making /clock.
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        period = 1.0 / self.run.tick_rate if self.run.mode == 'realtime' \
            else LOCKSTEP_IDLE_PERIOD
        self.create_timer(period, self._on_timer, clock=steady)
        self._wait_for = p['wait_for_subscribers']
        self._wait_topics = p['wait_for_topics'].split()
        self._pose_msg: Optional[PoseArray] = None
        self._state: Optional[TickState] = None
        self._state_msg: Optional[JointState] = None
        if self._left_pub is not None:
            self._left_pub.publish(Bool(data=False))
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

    # ----------------------------------------------------------------------------- parameters
    def _declare_parameters(self) -> Dict[str, Any]:
        values = {}
        for name, (default, text, bounds) in TOP_PARAMETERS.items():
            self.declare_parameter(name, default, _descriptor(text, default, bounds))
            values[name] = self.get_parameter(name).value
        for prefix, cls, doc in (('sea', SEAParams, SEA_DOC), ('snake', SnakeParams, SNAKE_DOC)):
            defaults = cls()
            for f in fields(cls):
                if f.name not in doc:
                    continue
                text, bounds = doc[f.name]
                default = ROBOT_DEFAULT if f.name == 'control_strategy' else \
                    _plain(getattr(defaults, f.name))
                name = f'{prefix}.{f.name}'
                self.declare_parameter(name, default, _descriptor(text, default, bounds))
                value = self.get_parameter(name).value
                # An empty array comes back unset.
                values[name] = default if value is None else value
        for field_name, (default, text, bounds) in FAULT_PARAMETERS.items():
            name = f'fault.{field_name}'
            self.declare_parameter(name, default, _descriptor(text, default, bounds))
            values[name] = self.get_parameter(name).value
        return values

    # ----------------------------------------------------------------------------- the run
    def _start_clock(self) -> None:
        if self._wait_for and (self._js_pub.get_subscription_count() < self._wait_for or any(
                self.count_subscribers(topic) == 0 for topic in self._wait_topics)):
            return
        self._wait_for = 0
        self.run.start()

    def _on_timer(self) -> None:
        if self._wait_for:
            self._start_clock()
        self.run.on_timer()

    def _on_command(self, msg: JointState) -> None:
        self.run.on_command(msg.name, msg.position, _stamp_ns(msg.header.stamp))

    def _on_finish(self) -> None:
        if self._stop is not None:
            self._stop.set()

    # ----------------------------------------------------------------------------- RunOutput
    def joint_state(self, state: TickState) -> None:
        """Publish a joint state (the run's :class:`RunOutput`).

        :param state: the state.
        """
        if state is not self._state:
            # A tick said again is the very same message.
            js = JointState()
            js.header.stamp = _stamp(state.stamp_ns)
            js.name = self.names
            js.position = state.position
            js.velocity = state.velocity
            js.effort = state.effort
            self._state, self._state_msg = state, js
        self._js_pub.publish(self._state_msg)

    def tick(self, time_ns: int, poses: bool) -> None:
        """Publish the tick's /clock and external force, and the body poses.

        :param time_ns: sim time [ns].
        :param poses: whether to publish the body poses too.
        """
        stamp = _stamp(time_ns)
        self._clock_pub.publish(ClockMsg(clock=stamp))
        total, per_push = self.sim.external_force()
        self._force_pub.publish(Float64MultiArray(data=[total] + per_push.tolist()))
        if poses:
            self._pose_pub.publish(self._poses(stamp))

    def left_pegs(self) -> None:
        """Publish that the front half has left the pegs."""
        if self._left_pub is not None:
            self._left_pub.publish(Bool(data=True))

    def log(self, level: str, text: str, throttle: bool = False) -> None:
        """Log a line of the run.

        :param level: 'info' or 'warn'.
        :param text: the line.
        :param throttle: at most one such line per ``WARN_THROTTLE`` seconds.
        """
        logger = self.get_logger()
        write = logger.warn if level == 'warn' else logger.info
        if throttle:
            write(text, throttle_duration_sec=WARN_THROTTLE)
        else:
            write(text)

    def _poses(self, stamp: TimeMsg) -> PoseArray:
        pos, orn = self.sim.body_poses()
        msg = self._pose_msg
        if msg is None or len(msg.poses) != len(pos):
            # Built once and filled in place: making 19 Pose messages per sample cost 6x more.
            msg = self._pose_msg = PoseArray()
            msg.header.frame_id = 'world'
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

    def destroy_node(self) -> None:
        """Close the simulator, then destroy the node."""
        self.sim.close()
        super().destroy_node()


def main(args: Optional[Sequence[str]] = None) -> int:
    """Entry point of the ``sim_bridge`` console script.

    :param args: command line (default ``sys.argv``).
    :return: exit code: 0 on SIGINT/SIGTERM or when the run is over, 2 on bad parameters.
    """
    from shape_compliance.ros_common.spin import run

    def on_stop(node: SimBridgeNode) -> None:
        node.get_logger().info(node.summary())

    return run(lambda stop: SimBridgeNode(stop), list(args) if args is not None else None,
               on_stop=on_stop)


if __name__ == '__main__':
    sys.exit(main())
