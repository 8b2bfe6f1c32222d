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

from collections import deque
from dataclasses import fields, replace
import math
import sys
import time
from typing import Any, Deque, Dict, List, Optional, Sequence, Tuple, Union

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
import yaml

from .faults import BridgeFaults, FAULT_STREAM, Stall
from .hexapod import HexapodConfig, HexapodSimulator, joint_names as hexapod_joint_names
from .metrics import convex_hull, front_half_outside
from .scenarios import load_scenario, Scenario
from .sea import SEAParams
from .simulator import config_from_dict, SimConfig, SnakeSimulator
from .snake import joint_names as snake_joint_names, SnakeParams

MAX_CATCHUP_TICKS = 5
LOCKSTEP_IDLE_PERIOD = 0.05  # s wall: republish period before the first command
WARN_THROTTLE = 2.0  # s wall
METRICS_RATE = 50.0  # Hz sim: how often the front-half rule is checked without poses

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

# sea.control_strategy's default: whatever the robot's modules run.
ROBOT_DEFAULT = ''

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

Simulator = Union[SnakeSimulator, HexapodSimulator]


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


def _joint_names(cfg: Union[SimConfig, HexapodConfig]) -> List[str]:
    if isinstance(cfg, HexapodConfig):
        return hexapod_joint_names()
    return snake_joint_names(cfg.snake.n_joints)


def _stamp(ns: int) -> TimeMsg:
    return TimeMsg(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def _stamp_ns(stamp: TimeMsg) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class SimBridgeNode(Node):
    """The bridge node.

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
        self.mode = p['mode']
        if self.mode not in ('realtime', 'lockstep'):
            raise ValueError(f"parameter 'mode': must be 'realtime' or 'lockstep', got "
                             f'{self.mode!r}')
        self.scenario: Optional[Scenario] = None
        config, self.faults, self.duration, stop_out = self._build_config(p)
        self.sim: Simulator = (HexapodSimulator(config) if isinstance(config, HexapodConfig)
                               else SnakeSimulator(config))
        self.seed = int(config.seed)
        self.n = self.sim.n_joints
        self.names = list(self.sim.joint_names)
        self._index = {name: i for i, name in enumerate(self.names)}
        self._order_cache: Dict[Tuple[str, ...], Tuple[np.ndarray, np.ndarray]] = {}
        self._command = np.asarray(self.sim.sea.command)

        rate = config.physics_rate
        self.substeps = max(1, int(round(rate / p['publish_rate'])))
        self.tick_rate = rate / self.substeps
        if abs(self.tick_rate - p['publish_rate']) > 1e-9 * rate:
            self.get_logger().warn(f'publish_rate {p["publish_rate"]} Hz does not divide '
                                   f'physics_rate {rate} Hz; publishing at {self.tick_rate} Hz')
        self.pose_every = 0 if p['pose_rate'] <= 0.0 else \
            max(1, int(round(self.tick_rate / p['pose_rate'])))
        self.lockstep_timeout = p['lockstep_timeout']
        self.ticks = 0
        self.misses = 0
        self.dropped_ticks = 0
        self.rejected: Dict[str, int] = {}
        self.commands_received = 0
        self._held_stamp = -1
        self._done = False
        # Faults: one generator of their own, so that switching one on moves no other draw.
        self._fault_rng = np.random.default_rng([self.seed, FAULT_STREAM])
        self._delayed: Deque[JointState] = deque()
        self._epoch = 0  # counts simulation restarts
        self.restarts = 0
        self.dropped_states = 0
        # Per tick: (epoch, steps) -> the joint state sent (None: dropped or still delayed).
        self._tick_key: Optional[Tuple[int, int]] = None
        self._tick_msg: Optional[JointState] = None
        self._expected_stamp: Optional[int] = None
        # Ground truth of the peg runs.
        pegs = list(config.pegs)
        hull = convex_hull([(q.x, q.y) for q in pegs]) if pegs else np.zeros((0, 2))
        self._hull = hull if len(hull) >= 3 else None
        self.stop_when_out_of_pegs = bool(stop_out)
        self.left_pegs_at: Optional[float] = None
        self.head_path = 0.0
        self._head_prev: Optional[np.ndarray] = None
        self._check_every = self.pose_every or max(1, int(round(self.tick_rate / METRICS_RATE)))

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
            if self._hull is not None else None
        self.create_subscription(JointState, p['command_topic'], self._on_command, qos)
        # Wall-clock timers even when use_sim_time is set: this node is the one making /clock.
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        if self.mode == 'realtime':
            self.create_timer(1.0 / self.tick_rate, self._on_realtime_timer, clock=steady)
        else:
            self.create_timer(LOCKSTEP_IDLE_PERIOD, self._on_lockstep_timer, clock=steady)
        self._wait_for = p['wait_for_subscribers']
        self._wait_topics = p['wait_for_topics'].split()
        self._pose_msg: Optional[PoseArray] = None
        # Wall-clock span of the run, for the summary's real-time factor.
        self._run_started: Optional[float] = None
        self._run_ended: Optional[float] = None
        if self._left_pub is not None:
            self._left_pub.publish(Bool(data=False))
        self._start_clock()
        robot = 'hexapod' if isinstance(self.sim, HexapodSimulator) else 'snake'
        where = f'scenario {self.scenario.name!r}, ' if self.scenario is not None else ''
        faults = f', faults {self.faults}' if self.faults.any else ''
        sea = self.sim.sea
        self.get_logger().info(
            f'{where}{self.n}-joint SEA {robot} ({sea.params.control_strategy}, k '
            f'{np.median(sea.stiffness):g} N m/rad), {self.mode}, physics {rate:g} Hz, joint '
            f'states {self.tick_rate:g} Hz ({self.substeps} steps/tick), commands on '
            f'{p["command_topic"]}, duration {self.duration:g} s, seed {self.seed}{faults}')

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

    @staticmethod
    def _changed(p: Dict[str, Any], prefix: str) -> Dict[str, Any]:
        """The ``prefix.*`` parameters that differ from their declared defaults."""
        defaults = {'sea': SEAParams(), 'snake': SnakeParams()}[prefix]
        out = {}
        for key, value in p.items():
            if key.startswith(prefix + '.'):
                name = key.split('.', 1)[1]
                if _plain(value) not in (_plain(getattr(defaults, name)), ROBOT_DEFAULT):
                    out[name] = value
        return out

    def _faults(self, p: Dict[str, Any], base: BridgeFaults) -> BridgeFaults:
        kw = {}
        for name in ('drop_probability', 'delay_ticks', 'restart_at'):
            value = p[f'fault.{name}']
            if value != FAULT_PARAMETERS[name][0]:
                kw[name] = value
        return replace(base, **kw)

    def _stalls(self, p: Dict[str, Any], names: List[str]) -> List[Stall]:
        joint = p['fault.stall_joint']
        if not joint:
            return []
        if joint not in names:
            raise ValueError(f"parameter 'fault.stall_joint': unknown joint {joint!r}")
        start, end = p['fault.stall_start'], p['fault.stall_end']
        return [Stall(names.index(joint), start, end if end > start else math.inf)]

    def _build_config(self, p: Dict[str, Any]):
        """(simulator config, bridge faults, duration, stop_when_out_of_pegs)."""
        if not p['scenario']:
            cfg = self._sim_config(p)
            stalls = self._stalls(p, _joint_names(cfg))
            cfg = replace(cfg, stalls=tuple(stalls))
            return cfg, self._faults(p, BridgeFaults()), p['duration'], \
                p['stop_when_out_of_pegs']
        try:
            sc = load_scenario(p['scenario'], seed=None if p['seed'] < 0 else p['seed'])
        except FileNotFoundError as exc:
            raise ValueError(f"parameter 'scenario': {exc}") from exc
        self.scenario = sc
        cfg = sc.config
        ignored = [name for name in ('initial_joint_positions', 'base_pose', 'pushes', 'pegs')
                   if p[name] != TOP_PARAMETERS[name][0]]
        if ignored:
            self.get_logger().warn(f'scenario {sc.name!r} given: ignoring {ignored}')
        over: Dict[str, Any] = {}
        sea = self._changed(p, 'sea')
        if sea:
            over['sea'] = replace(cfg.sea, **sea)
        snake = self._changed(p, 'snake')
        if snake:
            if sc.robot != 'snake':
                raise ValueError(f'snake.* parameters {sorted(snake)} for a {sc.robot}')
            over['snake'] = replace(cfg.snake, **snake)
        for name in ('physics_rate', 'gravity', 'solver_iterations', 'peg_friction'):
            if p[name] != TOP_PARAMETERS[name][0]:
                over[name] = p[name]
        if p['gui']:
            over['gui'] = True
        stalls = self._stalls(p, _joint_names(cfg))
        if stalls:
            over['stalls'] = tuple(cfg.stalls) + tuple(stalls)
        try:
            cfg = replace(cfg, **over)
        except TypeError as exc:
            raise ValueError(str(exc)) from exc
        duration = p['duration'] if p['duration'] > 0.0 else sc.duration
        return cfg, self._faults(p, sc.faults), duration, \
            p['stop_when_out_of_pegs'] or sc.stop_when_out_of_pegs

    def _sim_config(self, p: Dict[str, Any]) -> SimConfig:
        data: Dict[str, Any] = {'sea': {}, 'snake': {}}
        for key, value in p.items():
            if key.startswith(('sea.', 'snake.')) and value != ROBOT_DEFAULT:
                prefix, field_name = key.split('.', 1)
                data[prefix][field_name] = value
        for key in ('pushes', 'pegs'):
            try:
                data[key] = yaml.safe_load(p[key]) or []
            except yaml.YAMLError as exc:
                raise ValueError(f"parameter '{key}': not valid YAML: {exc}") from exc
            if not isinstance(data[key], list):
                raise ValueError(f"parameter '{key}': must be a YAML list")
        base = list(p['base_pose'])
        if len(base) != 3 or not all(math.isfinite(v) for v in base):
            raise ValueError("parameter 'base_pose': needs [x, y, yaw]")
        radius = SnakeParams().module_radius
        data.update(physics_rate=p['physics_rate'], gravity=p['gravity'], gui=p['gui'],
                    seed=max(0, p['seed']), peg_friction=p['peg_friction'],
                    solver_iterations=p['solver_iterations'],
                    initial_joint_positions=list(p['initial_joint_positions']),
                    base_position=(base[0], base[1], radius + 5e-4), base_yaw=base[2])
        return config_from_dict(data)

    # ----------------------------------------------------------------------------- commands
    def _reject(self, reason: str, text: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1
        self.get_logger().warn(f'command rejected ({reason}): {text}',
                               throttle_duration_sec=WARN_THROTTLE)

    def _parse_command(self, msg: JointState) -> Optional[np.ndarray]:
        """Command vector from a message, or None (and a warning) when it is unusable."""
        n_pos = len(msg.position)
        if not msg.name:
            if n_pos != self.n:
                self._reject('bad_length', f'{n_pos} positions without names')
                return None
            values = np.asarray(msg.position, dtype=float)
            if not np.all(np.isfinite(values)):
                self._reject('non_finite', 'non-finite position')
                return None
            return values
        if n_pos != len(msg.name):
            self._reject('bad_length', f'{n_pos} positions for {len(msg.name)} names')
            return None
        key = tuple(msg.name)
        order = self._order_cache.get(key)
        if order is None:
            src = [i for i, name in enumerate(key) if name in self._index]
            dst = [self._index[key[i]] for i in src]
            order = (np.array(src, dtype=int), np.array(dst, dtype=int))
            if len(self._order_cache) < 64:
                self._order_cache[key] = order
        src, dst = order
        if src.size == 0:
            self._reject('unknown_names', f'no known joint in {list(key)[:4]}...')
            return None
        values = np.asarray(msg.position, dtype=float)[src]
        if not np.all(np.isfinite(values)):
            self._reject('non_finite', 'non-finite position')
            return None
        command = self._command.copy()
        command[dst] = values
        return command

    def _on_command(self, msg: JointState) -> None:
        # A malformed message must never take the simulation down.
        try:
            command = self._parse_command(msg)
        except (TypeError, ValueError) as exc:
            self._reject('malformed', str(exc))
            return
        if command is None or self._done:
            return
        self.commands_received += 1
        if self.mode == 'realtime':
            self._set_command(command)
            return
        stamp = _stamp_ns(msg.header.stamp)
        if stamp == self._expected_stamp:
            self._set_command(command)
            self._held_stamp = stamp
            self._advance()
        elif self._held_stamp < stamp <= self.sim.time_ns:
            # A late answer to an earlier tick is still the freshest intent for the fallback;
            # a duplicate of an applied tick is not and is dropped, and so is one from before
            # a restart (stamped later than the restarted clock).
            self._set_command(command)
            self._held_stamp = stamp

    def _set_command(self, command: np.ndarray) -> None:
        self._command = command
        self.sim.set_command(command)

    # ----------------------------------------------------------------------------- pacing
    def _start_clock(self) -> None:
        if self._wait_for and (self._js_pub.get_subscription_count() < self._wait_for or any(
                self.count_subscribers(topic) == 0 for topic in self._wait_topics)):
            return
        self._wait_for = 0
        self._wall0 = self._run_started = time.monotonic()
        self._published_at = self._wall0
        self._publish()
        if self.mode == 'lockstep' and self._expected_stamp is None:
            self._advance()

    def _on_realtime_timer(self) -> None:
        if self._wait_for:
            self._start_clock()
        if self._done or self._wait_for:
            return
        due = int((time.monotonic() - self._wall0) * self.tick_rate) - self.ticks
        if due <= 0:
            return
        if due > MAX_CATCHUP_TICKS:
            self.dropped_ticks += due - MAX_CATCHUP_TICKS
            self._wall0 += (due - MAX_CATCHUP_TICKS) / self.tick_rate
            self.get_logger().warn(f'running late: {self.dropped_ticks} ticks dropped so far',
                                   throttle_duration_sec=WARN_THROTTLE)
            due = MAX_CATCHUP_TICKS
        for _ in range(due):
            if not self._step_tick():
                break
        self._publish()

    def _on_lockstep_timer(self) -> None:
        if self._wait_for:
            self._start_clock()
        if self._done or self._wait_for:
            return
        if self._expected_stamp is None:
            self._advance()  # nothing was sent for this tick: nobody will answer it
            return
        if self.commands_received == 0:
            self._publish()  # the controller may not be up yet: say the tick again
            return
        if time.monotonic() - self._published_at > self.lockstep_timeout:
            self.misses += 1
            self.get_logger().warn(f'no command for t = {self.sim.time:.3f} s within '
                                   f'{self.lockstep_timeout:g} s; advancing with the last one '
                                   f'({self.misses} misses)', throttle_duration_sec=WARN_THROTTLE)
            self._advance()

    def _advance(self) -> None:
        # In lockstep a tick whose joint state was dropped (or is still in the delay line)
        # has no answer to wait for: go on with the last command at once.
        while not self._done:
            self._step_tick()
            self._publish()
            if self.mode != 'lockstep' or self._expected_stamp is not None:
                break

    def _step_tick(self) -> bool:
        """Advance one tick; False (and stop) once the run is over."""
        self.sim.step(self.substeps)
        self.ticks += 1
        restart = self.faults.restart_at
        pending = restart > 0.0 and not self.restarts
        if pending and self.sim.time >= restart - 0.5 * self.sim.dt:
            self._restart()
            pending = False
        if self.ticks % self._check_every == 0:
            self._check_metrics()
        # With a restart to come, the duration counts from the restart.
        if not pending and self.duration > 0.0 and \
                self.sim.time >= self.duration - 0.5 * self.sim.dt:
            self._finish()
        return not self._done

    def _restart(self) -> None:
        self.get_logger().warn(f'fault injection: restarting the simulation at '
                               f't = {self.sim.time:.3f} s; sim time jumps back to 0')
        self.sim.reset()
        self.restarts += 1
        self._epoch += 1
        self._delayed.clear()
        self._held_stamp = -1
        self._command = np.asarray(self.sim.sea.command)
        self._head_prev = None

    def _finish(self) -> None:
        self._done = True
        self._run_ended = time.monotonic()
        if self._stop is not None:
            self._stop.set()

    def _check_metrics(self, positions: Optional[np.ndarray] = None) -> None:
        pos = self.sim.link_positions() if positions is None else positions
        head = pos[0, :2]
        if self._head_prev is not None:
            self.head_path += float(np.linalg.norm(head - self._head_prev))
        self._head_prev = head
        if self._hull is None or self.left_pegs_at is not None:
            return
        if front_half_outside(pos, self._hull):
            self.left_pegs_at = self.sim.time
            self._left_pub.publish(Bool(data=True))
            self.get_logger().info(f'the front half left the pegs at t = {self.sim.time:.3f} s '
                                   f'(head path {self.head_path:.3f} m)')
            if self.stop_when_out_of_pegs:
                self._finish()

    # ----------------------------------------------------------------------------- output
    def _tick_state(self) -> Optional[JointState]:
        """The joint state to send for the current tick (built and faulted once per tick)."""
        key = (self._epoch, self.sim.steps)
        if key == self._tick_key:
            return self._tick_msg
        q, qd, effort = self.sim.joint_state()
        js = JointState()
        js.header.stamp = _stamp(self.sim.time_ns)
        js.name = self.names
        js.position = q.tolist()
        js.velocity = qd.tolist()
        js.effort = effort.tolist()
        f = self.faults
        if f.delay_ticks:
            self._delayed.append(js)
            js = self._delayed.popleft() if len(self._delayed) > f.delay_ticks else None
        if f.drop_probability > 0.0 and self._fault_rng.random() < f.drop_probability:
            if js is not None:
                self.dropped_states += 1
            js = None
        self._tick_key, self._tick_msg = key, js
        return js

    def _publish(self) -> None:
        # The joint state first: the controller starts working while the rest goes out.
        # Republishing a tick (lockstep, before the first command) sends the very same state,
        # so that sensor noise is drawn once per tick and a run does not depend on how long
        # the controller took to start.
        js = self._tick_state()
        if js is not None:
            self._js_pub.publish(js)
            self._expected_stamp = _stamp_ns(js.header.stamp)
        else:
            self._expected_stamp = None
        stamp = _stamp(self.sim.time_ns)
        self._clock_pub.publish(ClockMsg(clock=stamp))
        total, per_push = self.sim.external_force()
        self._force_pub.publish(Float64MultiArray(data=[total] + per_push.tolist()))
        if self.pose_every and self.ticks % self.pose_every == 0:
            self._pose_pub.publish(self._poses(stamp))
        self._published_at = time.monotonic()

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
        extra = ''
        if self.faults.any:
            extra += (f', {self.dropped_states} joint states dropped, {self.restarts} '
                      f'restarts')
        if self._hull is not None:
            left = 'never' if self.left_pegs_at is None else f't = {self.left_pegs_at:.3f} s'
            extra += f', left the pegs: {left}'
        if self._run_started is not None:
            wall = (self._run_ended or time.monotonic()) - self._run_started
            sim_s = self.ticks * self.substeps * self.sim.dt
            extra += f', wall {wall:.3f} s, real-time factor {sim_s / max(wall, 1e-9):.3f}'
        return (f'sim_bridge: {self.ticks} ticks, t = {self.sim.time:.3f} s, '
                f'{self.commands_received} commands, {self.misses} lockstep misses, '
                f'{self.dropped_ticks} dropped ticks, head path {self.head_path:.3f} m, '
                f'rejected {self.rejected}{extra}')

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
