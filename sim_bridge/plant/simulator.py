"""Simulation of the series-elastic snake: physics, SEA modules and scripted pushes.

No ROS here; :mod:`sim_bridge.bridge_node` only translates messages to and from this class.
The physics is an engine of :mod:`sim_bridge.plant.physics` (PyBullet by default, or MuJoCo: the
configuration's ``engine``). Determinism: :meth:`SnakeSimulator.reset` rebuilds the whole
world, and every step issues the same engine calls in the same order, so equal
configurations give identical trajectories.
"""

from dataclasses import dataclass, field, replace
import math
from typing import Any, Iterable, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .description import quaternion_from_rpy
from ..faults import Stall, stalls_from_config, StallSchedule
from .physics import check_engine, DEFAULT_ENGINE, make_engine, PhysicsEngine
from .sea import SEAParams, SeriesElasticActuators
from .snake import build_snake, joint_axes, joint_names, principal_axis, SnakeParams
from .terrain import Obstacle, obstacles_from_config, Peg, pegs_from_config

PUSH_MODES = ('flatten', 'world', 'bend')
FLATTEN_LINES = ('head_tail', 'principal')

# Within this distance [m] of the head-tail line a 'flatten' push fades out linearly, so it
# does not flip direction every step once the body has been pushed straight.
FLATTEN_DEADBAND = 0.005


@dataclass(frozen=True)
class Push:
    """A scripted external force, like the experimenter's hand in the paper's Fig. 2.

    :param links: body indices pushed (0 = head module ... n_joints = tail cap); each gets
        the full ``force``.
    :param start: start time [s, sim time], inclusive.
    :param end: end time [s], exclusive.
    :param force: magnitude per body [N].
    :param mode: 'flatten': in the ground plane toward the straight line through the head and
        tail bodies, recomputed every step; 'world': along the fixed ``direction``; 'bend': a
        three-point bend fixed in the world at reset, hands on ``links`` (a crest) pressing
        toward the body's principal axis and hands on ``flanks`` holding the other way with
        the same total force (shared among them), both along the axis' normal.
    :param direction: world-frame direction for 'world' mode (normalised here).
    :param ramp: rise and fall time [s] of a linear ramp at both ends (0: a step).
    :param line: 'flatten' target: 'head_tail', the line through the head and tail bodies,
        or 'principal', the body's mass-weighted least-squares axis (better for waves whose
        head-tail chord is skewed, e.g. 1.5 waves, where the head-tail line cuts across).
    :param flanks: the held bodies of a 'bend' (the inflection points either side).
    :param balance: correct the forces of all balanced pushes together (equally over their
        bodies) so that their planar sum and yaw moment are zero: hands that press crests on
        both sides bend the body without shoving it, whereas unbalanced crest pushes of a few
        newtons per module, far above the ~0.4 N of friction a module has, slide the whole
        snake away. Needs pushed bodies on both sides of the line (a one-sided push is
        cancelled). ``None``: off (the forces are exactly ``force`` toward the line).
    """

    links: Tuple[int, ...]
    start: float
    end: float
    force: float
    mode: str = 'flatten'
    direction: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    ramp: float = 0.0
    balance: Optional[bool] = None
    line: str = 'head_tail'
    flanks: Tuple[int, ...] = ()

    def __post_init__(self) -> None:
        """Normalise and check the fields."""
        object.__setattr__(self, 'balance', bool(self.balance))
        object.__setattr__(self, 'links', tuple(int(i) for i in self.links))
        object.__setattr__(self, 'flanks', tuple(int(i) for i in self.flanks))
        object.__setattr__(self, 'direction', tuple(float(v) for v in self.direction))
        if not self.links:
            raise ValueError('Push.links must not be empty')
        if self.line not in FLATTEN_LINES:
            raise ValueError(f'Push.line must be one of {FLATTEN_LINES}, got {self.line!r}')
        if self.mode not in PUSH_MODES:
            raise ValueError(f'Push.mode must be one of {PUSH_MODES}, got {self.mode!r}')
        values = (self.start, self.end, self.force, self.ramp) + self.direction
        if not all(math.isfinite(v) for v in values):
            raise ValueError('Push values must be finite')
        if self.end < self.start or self.force < 0.0 or self.ramp < 0.0:
            raise ValueError('Push needs end >= start, force >= 0, ramp >= 0')
        if len(self.direction) != 3:
            raise ValueError('Push.direction needs 3 components')
        if self.mode == 'world' and not np.linalg.norm(self.direction) > 0.0:
            raise ValueError("a 'world' Push needs a non-zero direction")
        if (self.mode == 'bend') != bool(self.flanks):
            raise ValueError("a 'bend' Push needs flanks, and only a 'bend' has them")

    def scale(self, t: float) -> float:
        """Fraction of ``force`` applied at time ``t`` (0 outside [start, end)).

        :param t: sim time [s].
        :return: a value in [0, 1].
        """
        if not self.start <= t < self.end:
            return 0.0
        if self.ramp <= 0.0:
            return 1.0
        return min(1.0, (t - self.start) / self.ramp, (self.end - t) / self.ramp)


def pushes_from_config(items: Iterable[Any]) -> List[Push]:
    """Parse pushes from plain data (a list of mappings with the fields of :class:`Push`).

    :param items: e.g. the result of ``yaml.safe_load`` on
        ``[{links: [6, 7, 8], start: 1.0, end: 3.5, force: 1.5, mode: flatten}]``.
    :return: the pushes.
    :raises ValueError: on a malformed entry.
    """
    pushes = []
    allowed = {'links', 'start', 'end', 'force', 'mode', 'direction', 'ramp', 'balance',
               'line', 'flanks'}
    for i, item in enumerate(items or []):
        try:
            if not isinstance(item, Mapping):
                raise ValueError('must be a mapping')
            unknown = set(item) - allowed
            if unknown:
                raise ValueError(f'unknown keys {sorted(unknown)}')
            kw = dict(item)
            for key in ('links', 'flanks'):
                if isinstance(kw.get(key), int):
                    kw[key] = [kw[key]]
            for key in ('start', 'end', 'force', 'ramp'):
                if key in kw:
                    kw[key] = float(kw[key])
            pushes.append(Push(**kw))
        except (TypeError, ValueError) as exc:
            raise ValueError(f'push {i}: {exc}') from exc
    return pushes


@dataclass(frozen=True)
class WorldConfig:
    """What every robot's run configuration has: the physics, the world and the start.

    A robot's configuration (:class:`SimConfig`, :class:`sim_bridge.plant.hexapod.HexapodConfig`)
    adds its own description and says how many joints and bodies it has.

    :param physics_rate: physics steps per simulated second [Hz] (the SEA spring and damper
        are integrated explicitly: keep it >= 500 Hz; the module firmware sub-steps each step
        at ``sea.firmware_rate``, which the rate must divide unless it is faster).
    :param gravity: gravitational acceleration [m/s²], pointing to −z.
    :param sea: SEA module parameters.
    :param pushes: scripted external forces (``links`` are body indices, base first).
    :param pegs: static cylinders on the ground.
    :param peg_friction: lateral friction of the pegs (multiplied with the robot's).
    :param obstacles: static boxes and spheres (rocks, rock piles).
    :param stalls: fault injection: motors that stop following commands for a while.
    :param initial_joint_positions: joint angles at reset [rad]; zeros when ``None``.
    :param base_position: the base body's position at reset [m]; the robot's own rule when
        ``None``.
    :param base_yaw: heading of the base body at reset [rad].
    :param gui: open the PyBullet GUI instead of DIRECT mode.
    :param seed: seed of the sensor-noise generator (negative: 0, like the bridge's -1).
    :param solver_iterations: the physics engine's constraint solver iterations.
    :param engine: the physics engine, 'pybullet' or 'mujoco' (:mod:`sim_bridge.plant.physics`).
    """

    physics_rate: float = 1000.0
    gravity: float = 9.81
    sea: SEAParams = field(default_factory=SEAParams)
    pushes: Tuple[Push, ...] = ()
    pegs: Tuple[Peg, ...] = ()
    peg_friction: float = 1.0
    obstacles: Tuple[Obstacle, ...] = ()
    stalls: Tuple[Stall, ...] = ()
    initial_joint_positions: Optional[Tuple[float, ...]] = None
    base_position: Optional[Tuple[float, ...]] = None
    base_yaw: float = 0.0
    gui: bool = False
    seed: int = 0
    solver_iterations: int = 50
    engine: str = DEFAULT_ENGINE

    @property
    def n_joints(self) -> int:
        """Joints of the robot (its description's)."""
        raise NotImplementedError

    @property
    def n_bodies(self) -> int:
        """Bodies of the robot, base first (its description's)."""
        raise NotImplementedError

    def __post_init__(self) -> None:
        """Normalise sequences to tuples and check what every robot's run must satisfy."""
        if not (math.isfinite(self.physics_rate) and self.physics_rate > 0.0):
            raise ValueError('physics_rate must be finite and > 0')
        check_engine(self.engine)
        object.__setattr__(self, 'seed', max(0, int(self.seed)))
        for name in ('pushes', 'pegs', 'obstacles', 'stalls'):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        n = self.n_joints
        if any(s.joint >= n for s in self.stalls):
            raise ValueError(f'stall joints must be in [0, {n - 1}]')
        if self.initial_joint_positions is not None:
            q = tuple(float(v) for v in self.initial_joint_positions)
            if len(q) != n or not all(math.isfinite(v) for v in q):
                raise ValueError(f'initial_joint_positions needs {n} finite values')
            object.__setattr__(self, 'initial_joint_positions', q)
        for push in self.pushes:
            if any(not 0 <= i < self.n_bodies for i in push.links + push.flanks):
                raise ValueError(f'push links must be body indices in [0, {self.n_bodies - 1}]')


@dataclass(frozen=True)
class SimConfig(WorldConfig):
    """The snake's run (:class:`WorldConfig` and its description).

    ``base_position`` is the head module's centre (x, y, z) at reset, on the ground at the
    origin when ``None``.

    :param snake: geometry, mass and friction of the snake.
    :param fixed_base: weld the head module to the world.
    """

    snake: SnakeParams = field(default_factory=SnakeParams)
    fixed_base: bool = False

    @property
    def n_joints(self) -> int:
        """The snake's joints."""
        return self.snake.n_joints

    @property
    def n_bodies(self) -> int:
        """The snake's bodies, head module first."""
        return self.snake.n_bodies


def _toward_axis(origin: np.ndarray, axis: np.ndarray, xy: np.ndarray,
                 crest: Sequence[int]) -> np.ndarray:
    """The world direction from the ``crest`` bodies toward the axis, along its normal."""
    normal = np.array([-axis[1], axis[0]])
    side = float(np.sign(np.mean((xy[list(crest)] - origin) @ normal)))
    if side == 0.0:
        raise ValueError(f'bend: the crest {list(crest)} lies on the body axis')
    return np.append(-side * normal, 0.0)


class SEARobotSimulator:
    """What the robots made of SEA modules share: commands, time, joint state, poses.

    Subclasses (:class:`SnakeSimulator`, :class:`sim_bridge.plant.hexapod.HexapodSimulator`) call
    :meth:`__init__` with their robot's sizes, build the robot in :meth:`reset` (starting with
    :meth:`_reset_world`) and step it.

    :param config: the run's configuration (a :class:`SimConfig` or
        :class:`sim_bridge.plant.hexapod.HexapodConfig`).
    :param n_joints: joints of the robot.
    :param n_bodies: bodies of the robot (base first).
    :param names: joint names, in joint order.
    :param masses: mass of every body [kg], base first.
    """

    def __init__(self, config: Any, n_joints: int, n_bodies: int, names: Sequence[str],
                 masses: np.ndarray) -> None:
        self.config = config
        self.dt = 1.0 / config.physics_rate
        self.n_joints = n_joints
        self.n_bodies = n_bodies
        self.joint_names = list(names)
        self.masses = masses
        self.engine: Optional[PhysicsEngine] = make_engine(config.engine, config.gui)
        self.sea = SeriesElasticActuators(n_joints, config.sea, self.dt, config.seed)
        self._link_idx = list(range(n_bodies - 1))
        self._steps = 0
        self._push_magnitudes = np.zeros(len(config.pushes))
        self._stalls = StallSchedule(config.stalls, n_joints)

    def _reset_world(self, initial_joint_positions: Optional[Sequence[float]]) -> np.ndarray:
        """Empty the world and rebuild its ground, pegs and obstacles; check the start angles.

        :param initial_joint_positions: joint angles [rad]; the config's when ``None``.
        :return: the joint angles to start from (n_joints,) [rad].
        :raises ValueError: on a wrong length or a non-finite angle.
        """
        cfg = self.config
        e = self.engine
        e.reset(self.dt, cfg.gravity, cfg.solver_iterations)
        e.add_ground()
        e.add_pegs(cfg.pegs, cfg.peg_friction)
        e.add_obstacles(cfg.obstacles)
        q0 = initial_joint_positions
        if q0 is None:
            q0 = cfg.initial_joint_positions
        q0 = np.zeros(self.n_joints) if q0 is None else np.asarray(q0, dtype=float)
        if q0.shape != (self.n_joints,) or not np.all(np.isfinite(q0)):
            raise ValueError(f'initial_joint_positions needs {self.n_joints} finite values')
        return q0

    def _place(self, q0: np.ndarray) -> None:
        """Set the built robot's joints to ``q0`` at rest, motors holding them; time to 0."""
        self.engine.set_joint_states(q0, np.zeros(self.n_joints))
        self.sea.reset(q0)
        self._stalls.reset()
        self._steps = 0
        self._push_magnitudes[:] = 0.0

    def _sea_torques(self, t: float) -> None:
        """One physics step's SEA update: stalls at ``t``, spring torques onto the joints."""
        stalls = self._stalls
        if stalls.stalls and stalls.changed(t):
            self.sea.set_stalled(stalls.mask(t))
        q, qd = self.engine.joint_states()
        self.engine.set_joint_torques(self.sea.update(q, qd))

    def close(self) -> None:
        """Release the physics engine."""
        if self.engine is not None:
            self.engine.close()
            self.engine = None

    def __enter__(self) -> 'SEARobotSimulator':
        """Use as a context manager that closes the engine."""
        return self

    def __exit__(self, *exc) -> None:
        """Close the engine."""
        self.close()

    @property
    def client(self) -> Any:
        """The engine's own handle (PyBullet's client), for probes these classes do not cover."""
        return self.engine.native

    def set_command(self, positions: Sequence[float],
                    velocities: Optional[Sequence[float]] = None,
                    efforts: Optional[Sequence[float]] = None) -> None:
        """Set the commanded joint angles, velocities and efforts (held until the next call).

        :param positions: one angle per joint in the robot's joint order [rad]; clipped to the
            joint limit.
        :param velocities: one velocity per joint [rad/s], NaN where off; ``None``: all off.
        :param efforts: one effort per joint [N m], NaN where off; ``None``: all off.
        :raises ValueError: on a wrong length, a non-finite angle or an infinite velocity or
            effort.
        """
        self.sea.set_command(positions, velocities, efforts)

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return self._steps * self.dt

    @property
    def time_ns(self) -> int:
        """Simulated time [ns], exact for rates that divide 1e9 (use it for stamps)."""
        return int(round(self._steps * 1e9 / self.config.physics_rate))

    @property
    def steps(self) -> int:
        """Physics steps taken since the last reset."""
        return self._steps

    def joint_state(self) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Joint angles [rad], velocities [rad/s] and reported efforts [N·m], in joint order.

        The effort is the spring torque k·(θ_m − θ_j) as the module measures it (plus the
        configured sensor bias and noise). It is the torque the spring exerts on the joint's
        child side, so an external load that pushes the joint toward −θ gives a positive
        effort.

        :return: three arrays of length n_joints.
        """
        q, qd = self.engine.joint_states()
        return q, qd, self.sea.measured_effort(q)

    def joint_positions(self) -> np.ndarray:
        """Joint angles [rad], in joint order, without reading the sensors.

        Unlike :meth:`joint_state` it draws no sensor noise, so calling it leaves the run's
        random sequence (and a lockstep run's results) as they were.

        :return: array (n_joints,).
        """
        return self.engine.joint_states()[0]

    def body_poses(self) -> Tuple[np.ndarray, np.ndarray]:
        """Centre-of-mass positions and orientations of all bodies (snake: head first).

        :return: positions (n_bodies, 3) [m] and quaternions (n_bodies, 4) (x, y, z, w).
        """
        base_pos, base_orn = self.engine.base_pose()
        pos, orn = self.engine.link_com_poses(self._link_idx)
        return np.vstack([base_pos, pos]), np.vstack([base_orn, orn])

    def link_positions(self) -> np.ndarray:
        """Centre-of-mass positions of all bodies, in :meth:`body_poses` order.

        :return: array (n_bodies, 3) [m] (snake: row 0 the head module, the last the tail cap).
        """
        return self.body_poses()[0]

    def base_pose(self) -> Tuple[np.ndarray, np.ndarray]:
        """Pose of the base body (the snake's head module, the hexapod's body).

        :return: position (3,) [m] and quaternion (4,) (x, y, z, w).
        """
        pos, orn = self.engine.base_pose()
        return np.array(pos), np.array(orn)

    def external_force(self) -> Tuple[float, np.ndarray]:
        """Magnitude of the scripted forces applied in the last step.

        :return: total over all pushes and bodies [N], and the sum per push [N].
        """
        return float(self._push_magnitudes.sum()), self._push_magnitudes.copy()


class SnakeSimulator(SEARobotSimulator):
    """The SEA snake, advanced in fixed physics steps.

    :param config: the run's configuration.
    """

    def __init__(self, config: SimConfig = SimConfig()) -> None:
        super().__init__(config, config.snake.n_joints, config.snake.n_bodies,
                         joint_names(config.snake.n_joints), config.snake.body_masses)
        self.reset()

    # ----------------------------------------------------------------------------- setup
    def reset(self, initial_joint_positions: Optional[Sequence[float]] = None,
              base_position: Optional[Sequence[float]] = None,
              base_yaw: Optional[float] = None) -> None:
        """Rebuild the world and put the snake at rest; time restarts at 0.

        The motors are placed at the initial joint angles and commanded to hold them.

        :param initial_joint_positions: joint angles [rad]; the config's when ``None``.
        :param base_position: head module centre [m]; the config's when ``None``.
        :param base_yaw: heading of the head module [rad]; the config's when ``None``.
        """
        cfg = self.config
        q0 = self._reset_world(initial_joint_positions)
        pos = base_position if base_position is not None else cfg.base_position
        if pos is None:
            # Half a millimetre of clearance so the first contact is not a penetration.
            pos = (0.0, 0.0, cfg.snake.module_radius + 5e-4)
        yaw = cfg.base_yaw if base_yaw is None else float(base_yaw)
        orn = quaternion_from_rpy((0.0, 0.0, yaw))
        build_snake(self.engine, cfg.snake, pos, orn, fixed_base=cfg.fixed_base,
                    visual=cfg.gui, sea=cfg.sea)
        self._place(q0)
        # A 'bend' is fixed in the world by the pose at reset.
        self._init_push_rows(cfg.pushes)

    # ----------------------------------------------------------------------------- stepping
    def step(self, n_substeps: int = 1) -> None:
        """Advance the physics by ``n_substeps`` fixed steps.

        :param n_substeps: number of physics steps.
        """
        for _ in range(n_substeps):
            self._sea_torques(self._steps * self.dt)
            if self.config.pushes:
                self._apply_pushes(self._steps * self.dt)
            self.engine.step()
            self._steps += 1

    def _init_push_rows(self, pushes: Sequence[Push]) -> None:
        # One row per (push, body) so a step handles all pushes with a few array operations.
        rows = []    # (push, body, force, direction or None for 'flatten')
        xy = axis = None  # the pose at reset and its principal axis, for the bends
        for i, p in enumerate(pushes):
            if p.mode == 'bend':
                if axis is None:
                    xy = self.link_positions()[:, :2]
                    axis = principal_axis(xy, self.masses)
                toward = _toward_axis(*axis, xy, p.links)
                rows += [(i, b, p.force, toward) for b in p.links]
                share = p.force * len(p.links) / len(p.flanks)
                rows += [(i, b, share, toward * (-1.0, -1.0, 1.0)) for b in p.flanks]
            else:
                direction = np.asarray(p.direction) if p.mode == 'world' else None
                rows += [(i, b, p.force, direction) for b in p.links]
        self._row_push = np.array([r[0] for r in rows], dtype=int)
        self._row_body = np.array([r[1] for r in rows], dtype=int)
        self._row_force = np.array([r[2] for r in rows])
        self._row_flatten = np.array([r[3] is None for r in rows], dtype=bool)
        self._row_dir = np.array([np.zeros(3) if r[3] is None else r[3] / np.linalg.norm(r[3])
                                  for r in rows]).reshape(-1, 3)
        self._row_balance = np.array([pushes[r[0]].balance for r in rows], dtype=bool)
        self._row_principal = self._row_flatten & np.array(
            [pushes[r[0]].line == 'principal' for r in rows], dtype=bool)
        # Only the bodies a push needs are read each step: the pushed ones, the head and tail
        # when a 'flatten' push needs the line through them, all for the principal axis.
        needed = set(self._row_body.tolist())
        if self._row_flatten.any():
            needed |= {0, self.n_bodies - 1}
        if self._row_principal.any():
            needed = set(range(self.n_bodies))
        self._read_bodies = np.array(sorted(needed), dtype=int)
        self._read_links = [int(b) - 1 for b in self._read_bodies if b > 0]
        self._read_base = 0 in needed

    def _read_positions(self) -> np.ndarray:
        """COM positions of the bodies the pushes need (other rows are left at zero)."""
        pos = np.zeros((self.n_bodies, 3))
        rows = []
        if self._read_base:
            rows.append(self.engine.base_pose()[0])
        if self._read_links:
            rows += list(self.engine.link_com_poses(self._read_links)[0])
        pos[self._read_bodies] = rows
        return pos

    def _apply_pushes(self, t: float) -> None:
        scales = np.array([p.scale(t) for p in self.config.pushes])
        self._push_magnitudes[:] = 0.0
        if not scales.any():
            return
        gain = scales[self._row_push] * self._row_force
        com = self._read_positions()
        forces = self._row_dir * gain[:, None]
        flat = self._row_flatten & (gain > 0.0)
        for principal in (False, True):
            rows = flat & (self._row_principal == principal)
            if rows.any():
                forces[rows, :2] = self._flatten_forces(com, rows, gain[rows], principal)
        balanced = self._row_balance & (gain > 0.0)
        if balanced.any():
            forces[balanced] = self._balanced(com[self._row_body[balanced]], forces[balanced])
        mags = np.linalg.norm(forces, axis=1)
        for row in np.flatnonzero(mags > 0.0):
            body = int(self._row_body[row])
            self.engine.apply_force(body - 1, forces[row].tolist(), com[body].tolist())
        self._push_magnitudes[:] = np.bincount(self._row_push, weights=mags,
                                               minlength=len(self.config.pushes))

    def _flatten_forces(self, com: np.ndarray, rows: np.ndarray, gain: np.ndarray,
                        principal: bool) -> np.ndarray:
        """Planar forces of magnitude ``gain`` from the rows' bodies toward the target line."""
        xy = com[:, :2]
        if principal:
            origin, u = principal_axis(xy, self.masses)
        else:
            origin = xy[0]
            axis = xy[-1] - origin
            axis_len = np.linalg.norm(axis)
            if axis_len < 1e-6:
                return np.zeros((int(rows.sum()), 2))  # head on tail: no line
            u = axis / axis_len
        rel = xy[self._row_body[rows]] - origin
        # Vector from each body to its foot on the line.
        to_line = (rel @ u)[:, None] * u[None, :] - rel
        dist = np.linalg.norm(to_line, axis=1)
        mag = gain * np.minimum(dist / FLATTEN_DEADBAND, 1.0)
        out = np.zeros_like(to_line)
        nz = dist > 0.0
        out[nz] = to_line[nz] * (mag[nz] / dist[nz])[:, None]
        return out

    @staticmethod
    def _balanced(points: np.ndarray, forces: np.ndarray) -> np.ndarray:
        """``forces`` at ``points`` minus the rigid-body correction that zeroes their sum.

        Row i gets f_i − (F/n + α ẑ × d_i), d_i its offset from the points' mean, with
        α = M_z / Σ |d_i|²: the corrected forces have zero sum and zero yaw moment, exactly.
        Vertical components are left alone.
        """
        out = forces.copy()
        d = points[:, :2] - points[:, :2].mean(axis=0)
        net = forces[:, :2].sum(axis=0)
        moment = float(np.sum(d[:, 0] * forces[:, 1] - d[:, 1] * forces[:, 0]))
        spread = float(np.einsum('ij,ij->', d, d))
        alpha = moment / spread if spread > 1e-12 else 0.0
        out[:, 0] -= net[0] / len(forces) - alpha * d[:, 1]
        out[:, 1] -= net[1] / len(forces) + alpha * d[:, 0]
        return out

    # ----------------------------------------------------------------------------- reading
    def joint_frames(self) -> Tuple[np.ndarray, np.ndarray]:
        """World positions and rotation axes of the joints (ground truth for lever arms).

        :return: positions (n_joints, 3) [m] and unit axes (n_joints, 3), head first.
        """
        pos, quat = self.engine.link_frame_poses(self._link_idx)
        return pos, _rotate(quat, joint_axes(self.n_joints))


def _rotate(quat: np.ndarray, vec: np.ndarray) -> np.ndarray:
    """Rotate rows of ``vec`` by the rows of ``quat`` (x, y, z, w)."""
    u, w = quat[:, :3], quat[:, 3:4]
    t = 2.0 * np.cross(u, vec)
    return vec + w * t + np.cross(u, t)


def config_from_dict(data: Mapping[str, Any]) -> SimConfig:
    """Build a :class:`SimConfig` from plain nested data (e.g. a YAML file).

    Keys are the fields of :class:`SimConfig`; ``sea`` and ``snake`` are mappings of the
    fields of :class:`SEAParams` and :class:`SnakeParams`; ``pushes``, ``pegs``,
    ``obstacles`` and ``stalls`` are lists as accepted by :func:`pushes_from_config`,
    :func:`pegs_from_config`, :func:`obstacles_from_config` and :func:`stalls_from_config`.

    :param data: the mapping.
    :return: the configuration.
    :raises ValueError: on unknown keys or bad values.
    """
    data = dict(data)
    kw = {}
    kw['pushes'] = pushes_from_config(data.pop('pushes', None) or [])
    kw['pegs'] = pegs_from_config(data.pop('pegs', None) or [])
    kw['obstacles'] = obstacles_from_config(data.pop('obstacles', None) or [])
    kw['stalls'] = stalls_from_config(data.pop('stalls', None) or [],
                                      joint_names((data.get('snake') or {}).get('n_joints', 18)))
    try:
        kw['sea'] = replace(SEAParams(), **(data.pop('sea', None) or {}))
        kw['snake'] = replace(SnakeParams(), **(data.pop('snake', None) or {}))
        return SimConfig(**kw, **data)
    except TypeError as exc:
        raise ValueError(str(exc)) from exc
