"""The SEA hexapod (Section V, Figs. 8-9): a box body and six legs of three SEA modules each.

Joint order is leg-major, as in ``config/controllers/fig9_hexapod.yaml``: ``leg1_yaw, leg1_pitch1,
leg1_pitch2, leg2_yaw, ...``. Legs 1, 3, 5 are on the left (+y), 2, 4, 6 on the right; 1-2
front, 3-4 middle, 5-6 rear::

        +x (forward)
     1 ─┐    ┌─ 2
     3 ─┤body├─ 4
     5 ─┘    └─ 6
     +y ◀

Each leg, in its own frame (x out of the body, z up, y = z × x): the proximal joint yaws
about z at the hip, a coxa module (``coxa_length``) carries pitch joint 1, a femur
(``femur_length``) carries pitch joint 2, and the tibia reaches ``tibia_offset`` further out
and then, at a right angle, ``tibia_length`` straight down (at zero angle) to the centre of a
spherical foot. Pitch angles are positive counter-clockwise in the leg's x-z plane (they lift
the toe), the convention of :mod:`shape_compliance.shapes.hexapod`; the joint axis is −y. So
the nominal stance of Fig. 9, pitch 1 = −A and pitch 2 = +A (beta = (−1, +1)), turns the femur
down by A and leaves the tibia vertical under the knee.

Bodies (for poses and pushes): 0 = the body, then per leg coxa, femur, tibia:
body 1 + 3 (leg − 1) + j for joint j = 0 (yaw), 1, 2; the engine's link index = body − 1.

Geometry and masses are the Snake Monster's (KDC_Project ``SMPhysicalParameters.m``):
chassis 2.37 kg with the six hip modules on it, hips 0.093 m to the side and 0.097 m apart
fore and aft, 0.064 m from the hip joint to pitch joint 1 and 0.127 m to pitch joint 2, the
tibia 0.074 m out and 0.185 m down; per leg 0.205 kg (hip module), 0.205 (coxa: the second
module), 0.09 + 0.205 (femur link and knee module), 0.20 + 0.20 (tibia and foot), 9.0 kg in
all. The SEA modules are the snake's (:class:`sim_bridge.plant.sea.SeriesElasticActuators`), with
the Snake Monster's firmware loop, ``strategy4``, by default. The platform of Fig. 9 is a box
under the left feet whose top rises on a kinematic schedule (:class:`Platform`).
"""

from dataclasses import dataclass, field, replace
import math
from typing import Any, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .description import (ALONG_X, Joint, Link, quaternion_from_rpy, RobotDescription,
                          rpy_from_quaternion, Shape)
from ..faults import stalls_from_config
from .physics import PhysicsEngine, RobotContact
from .sea import HEBI_GAIN_RATE, lowpass_time_constant, SEAParams
from .simulator import _rotate, pushes_from_config, SEARobotSimulator, WorldConfig
from .terrain import obstacles_from_config, pegs_from_config, support_height

N_LEGS = 6
LEFT_LEGS = (0, 2, 4)  # 0-based: legs 1, 3, 5
# Fore-aft position of each leg's hip: +1 front, 0 middle, -1 rear.
LEG_ROW = (1, 1, 0, 0, -1, -1)
FOOT_CLEARANCE = 1e-3  # m between the lowest foot and its support at reset
# The Snake Monster's modules ran the cascaded position-torque loop with its own torque-loop
# gains (bsaund/KDC_Project quadrupedGait/setGainsSM.m: Kp 0.2, Kd 25 per sample, FF 0.15,
# output low-pass 0.25 per sample). Its torqueDOnError = 0 is not kept: with the derivative on
# the measurement this model's stance rocks and Fig. 9 tips over, so the derivative on the
# error is the hexapod's labelled stabiliser (docs/simulator.md).
HEXAPOD_SEA = SEAParams(control_strategy='strategy4', torque_kp=0.2,
                        torque_kd=25.0 / HEBI_GAIN_RATE, torque_ff=0.15,
                        torque_lowpass=lowpass_time_constant(0.25), torque_d_on_error=True)


@dataclass(frozen=True)
class HexapodParams:
    """Geometry, masses and contact of the hexapod (the Snake Monster, 9.0 kg).

    :param body_length: body box along x [m].
    :param body_width: body box along y [m]; the hips sit on its long sides.
    :param body_height: body box along z [m].
    :param body_mass: chassis with electronics, battery and the six hip modules [kg].
    :param hip_spacing: x of the front hips (rear: −hip_spacing, middle: 0) [m].
    :param coxa_length: hip yaw joint to pitch joint 1 (one module) [m].
    :param femur_length: pitch joint 1 to pitch joint 2 [m].
    :param tibia_offset: how far the tibia reaches out beyond pitch joint 2 [m].
    :param tibia_length: from there straight down to the centre of the foot [m].
    :param link_radius: radius of the leg capsules [m].
    :param foot_radius: radius of the spherical foot [m].
    :param coxa_mass: the coxa with the pitch-1 module [kg].
    :param femur_mass: the femur link with the knee module [kg].
    :param tibia_mass: tibia and foot [kg].
    :param leg_splay: front legs turned forward and rear legs backward by this [rad].
    :param foot_friction: friction of the tibia and foot (rubber), multiplied with the
        ground's 1.0.
    :param link_friction: friction of the body, coxa and femur.
    """

    body_length: float = 0.26
    body_width: float = 0.186
    body_height: float = 0.06
    body_mass: float = 2.37 + 6 * 0.205
    hip_spacing: float = 0.097
    coxa_length: float = 0.064
    femur_length: float = 0.127
    tibia_offset: float = 0.074
    tibia_length: float = 0.185
    link_radius: float = 0.026
    foot_radius: float = 0.02
    coxa_mass: float = 0.205
    femur_mass: float = 0.09 + 0.205
    tibia_mass: float = 0.20 + 0.20
    leg_splay: float = 0.0
    foot_friction: float = 1.0
    link_friction: float = 0.5

    def __post_init__(self) -> None:
        """Reject impossible values."""
        positive = ('body_length', 'body_width', 'body_height', 'body_mass', 'coxa_length',
                    'femur_length', 'tibia_offset', 'tibia_length', 'link_radius',
                    'foot_radius', 'coxa_mass', 'femur_mass', 'tibia_mass')
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'HexapodParams.{name} must be finite and > 0, got {value!r}')
        for name in ('hip_spacing', 'foot_friction', 'link_friction'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'HexapodParams.{name} must be finite and >= 0')
        if not math.isfinite(self.leg_splay) or abs(self.leg_splay) >= math.pi / 2:
            raise ValueError('HexapodParams.leg_splay must be in (-pi/2, pi/2)')
        if self.coxa_length < 2 * self.link_radius or self.femur_length < 2 * self.link_radius:
            raise ValueError('coxa and femur must be at least 2 * link_radius long')

    @property
    def n_joints(self) -> int:
        """18."""
        return 3 * N_LEGS

    @property
    def n_bodies(self) -> int:
        """19: the body and three links per leg."""
        return 1 + 3 * N_LEGS

    @property
    def body_masses(self) -> np.ndarray:
        """Mass of every body [kg], body first."""
        leg = [self.coxa_mass, self.femur_mass, self.tibia_mass]
        return np.array([self.body_mass] + leg * N_LEGS)

    @property
    def total_mass(self) -> float:
        """Whole robot [kg]."""
        return float(self.body_masses.sum())

    def hip(self, leg: int) -> Tuple[float, float, float]:
        """Hip position of ``leg`` (0-based) in the body frame [m]."""
        side = 1.0 if leg in LEFT_LEGS else -1.0
        return (LEG_ROW[leg] * self.hip_spacing, side * self.body_width / 2.0, 0.0)

    def leg_yaw(self, leg: int) -> float:
        """Direction of ``leg``'s x axis in the body frame at zero yaw [rad]."""
        side = 1.0 if leg in LEFT_LEGS else -1.0
        return side * (math.pi / 2.0 - LEG_ROW[leg] * self.leg_splay)


def joint_names() -> List[str]:
    """``leg1_yaw, leg1_pitch1, leg1_pitch2, ..., leg6_pitch2`` (leg-major)."""
    return [f'leg{i}_{j}' for i in range(1, N_LEGS + 1) for j in ('yaw', 'pitch1', 'pitch2')]


def joint_axes() -> np.ndarray:
    """Axis of each joint in its child link's frame: yaw +z, pitch −y (toe up is positive)."""
    axes = np.zeros((3 * N_LEGS, 3))
    axes[0::3, 2] = 1.0
    axes[1::3, 1] = -1.0
    axes[2::3, 1] = -1.0
    return axes


def leg_foot_position(params: HexapodParams, leg: int, q: Sequence[float],
                      body_xyz: Sequence[float] = (0.0, 0.0, 0.0),
                      body_yaw: float = 0.0) -> np.ndarray:
    """Foot centre of ``leg`` for its three joint angles ``q``, level body (forward kinematics).

    :param params: hexapod parameters.
    :param leg: leg index, 0-based.
    :param q: (yaw, pitch1, pitch2) [rad].
    :param body_xyz: body centre [m].
    :param body_yaw: body heading [rad].
    :return: (3,) world position [m].
    """
    yaw, p1, p2 = (float(v) for v in q)
    # In the leg's vertical plane (r outward, z up); the tibia reaches out along the femur's
    # line turned by p2, then hangs at -pi/2 from it.
    p = params
    r = p.coxa_length + p.femur_length * math.cos(p1) + p.tibia_offset * math.cos(p1 + p2) + \
        p.tibia_length * math.cos(p1 + p2 - math.pi / 2)
    z = p.femur_length * math.sin(p1) + p.tibia_offset * math.sin(p1 + p2) + \
        p.tibia_length * math.sin(p1 + p2 - math.pi / 2)
    heading = body_yaw + params.leg_yaw(leg) + yaw
    hx, hy, hz = params.hip(leg)
    c, s = math.cos(body_yaw), math.sin(body_yaw)
    base = np.asarray(body_xyz, dtype=float) + np.array([c * hx - s * hy, s * hx + c * hy, hz])
    return base + np.array([r * math.cos(heading), r * math.sin(heading), z])


def hexapod_link_names() -> List[str]:
    """``base_link`` (the chassis), then ``legN_coxa``, ``legN_femur``, ``legN_tibia``."""
    return ['base_link'] + [f'leg{i}_{part}' for i in range(1, N_LEGS + 1)
                            for part in ('coxa', 'femur', 'tibia')]


def hexapod_description(params: HexapodParams = HexapodParams(),
                        sea: SEAParams = SEAParams()) -> RobotDescription:
    """The hexapod of :mod:`sim_bridge.plant.hexapod`: chassis, three links per leg, feet.

    Each leg's coxa frame is at its hip, x out of the body; femur and tibia frames at pitch
    joints 1 and 2. The tibia carries the shin capsules and the spherical foot; ``legN_foot``
    is a fixed frame at the foot's centre.

    :param params: geometry and masses.
    :param sea: the modules (limits).
    :return: the description.
    """
    p = params
    r = p.link_radius
    names = hexapod_link_names()
    colours = ((0.2, 0.3, 0.8, 1.0), (0.2, 0.3, 0.8, 1.0), (0.3, 0.3, 0.3, 1.0))

    def capsule_x(span: float) -> Shape:
        return Shape('capsule', (r, span - 2 * r), (span / 2, 0.0, 0.0), ALONG_X)

    shaft = max(p.tibia_length - p.foot_radius - r, 1e-4)
    tibia = (Shape('capsule', (r, max(p.tibia_offset - 2 * r, 1e-4)),
                   (p.tibia_offset / 2, 0.0, 0.0), ALONG_X),
             Shape('capsule', (r, shaft), (p.tibia_offset, 0.0, -(r + shaft / 2))),
             Shape('sphere', (p.foot_radius,), (p.tibia_offset, 0.0, -p.tibia_length)))
    links = [Link(names[0], p.body_mass, (0.0, 0.0, 0.0),
                  (Shape('box', (p.body_length, p.body_width, p.body_height)),),
                  (0.9, 0.2, 0.1, 1.0))]
    joints, feet = [], []
    names_of_joints = joint_names()
    limit = (-sea.joint_limit, sea.joint_limit)
    for leg in range(N_LEGS):
        first = 1 + 3 * leg
        parts = (
            (p.coxa_mass, (p.coxa_length / 2, 0.0, 0.0), (capsule_x(p.coxa_length),),
             p.hip(leg), (0.0, 0.0, p.leg_yaw(leg)), (0.0, 0.0, 1.0), names[0]),
            (p.femur_mass, (p.femur_length / 2, 0.0, 0.0), (capsule_x(p.femur_length),),
             (p.coxa_length, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, -1.0, 0.0), names[first]),
            # Tibia and foot weigh the same: the shin's mass taken halfway down, the foot's
            # at its end.
            (p.tibia_mass, (p.tibia_offset, 0.0, -0.75 * p.tibia_length), tibia,
             (p.femur_length, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, -1.0, 0.0), names[first + 1]),
        )
        for j, (mass, com, shapes, xyz, rpy, axis, parent) in enumerate(parts):
            links.append(Link(names[first + j], mass, com, shapes, colours[j]))
            joints.append(Joint(names_of_joints[3 * leg + j], parent, names[first + j], xyz, rpy,
                                axis, limit=limit, effort=sea.torque_limit,
                                velocity=sea.no_load_speed))
        feet.append(Joint(f'leg{leg + 1}_foot_joint', names[first + 2], f'leg{leg + 1}_foot',
                          (p.tibia_offset, 0.0, -p.tibia_length), kind='fixed'))
    return RobotDescription('sea_hexapod', tuple(links), tuple(joints), tuple(feet))


def build_hexapod(engine: PhysicsEngine, params: HexapodParams,
                  base_position: Sequence[float],
                  base_orientation: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
                  visual: bool = False, sea: SEAParams = HEXAPOD_SEA) -> None:
    """Load the hexapod's description (:func:`hexapod_description`) into an engine.

    The joints are free, ready for torques.

    :param engine: the engine, its world built.
    :param params: geometry and masses.
    :param base_position: body centre [m].
    :param base_orientation: body orientation (x, y, z, w).
    :param visual: also load visual shapes (GUI only).
    :param sea: the modules (the description's joint limits; no effect on the physics).
    """
    friction = tuple(params.foot_friction if body > 0 and body % 3 == 0
                     else params.link_friction for body in range(params.n_bodies))
    engine.load_robot(hexapod_description(params, sea), base_position, base_orientation,
                      RobotContact(friction, restitution=0.0), visual=visual)


@dataclass(frozen=True)
class Platform:
    """Fig. 9's platform: a box whose top rises from ``initial_height`` by ``height``.

    The top moves linearly from ``start`` to ``end`` (sim time) and stays there. It is driven
    kinematically (position and velocity set every step), so contacts see its real velocity.
    The default sits under the default hexapod's left feet, its top flush with the ground.

    :param center: (x, y) of the footprint's centre [m].
    :param size: (x, y) footprint [m].
    :param thickness: box height [m] (it reaches that far below its top; it does not collide
        with the ground).
    :param initial_height: top at t = 0 [m].
    :param height: rise [m] (negative: it sinks).
    :param start: rise begins [s].
    :param end: rise ends [s].
    :param friction: lateral friction (multiplied with the feet's).
    """

    center: Tuple[float, float] = (0.0, 0.3358)
    size: Tuple[float, float] = (0.45, 0.14)
    thickness: float = 0.2
    initial_height: float = 0.0
    height: float = 0.05
    start: float = 2.0
    end: float = 3.0
    friction: float = 1.0

    def __post_init__(self) -> None:
        """Check and normalise the values."""
        object.__setattr__(self, 'center', tuple(float(v) for v in self.center))
        object.__setattr__(self, 'size', tuple(float(v) for v in self.size))
        values = self.center + self.size + (self.thickness, self.initial_height, self.height,
                                            self.start, self.end, self.friction)
        if len(self.center) != 2 or len(self.size) != 2 or \
                not all(math.isfinite(v) for v in values):
            raise ValueError('Platform needs finite center (x, y), size (x, y) and values')
        if min(self.size) <= 0.0 or self.thickness <= 0.0 or self.friction < 0.0:
            raise ValueError('Platform size and thickness must be > 0, friction >= 0')
        if self.end < self.start:
            raise ValueError('Platform needs end >= start')

    def top(self, t: float) -> float:
        """Height of the top at sim time ``t`` [m]."""
        if t <= self.start:
            return self.initial_height
        if t >= self.end or self.end == self.start:
            return self.initial_height + self.height
        return self.initial_height + self.height * (t - self.start) / (self.end - self.start)

    def velocity(self, t: float) -> float:
        """Vertical velocity of the top at ``t`` [m/s]."""
        if self.start <= t < self.end and self.end > self.start:
            return self.height / (self.end - self.start)
        return 0.0

    def covers(self, x: float, y: float) -> bool:
        """Whether (x, y) is over the platform."""
        return (abs(x - self.center[0]) <= self.size[0] / 2
                and abs(y - self.center[1]) <= self.size[1] / 2)


@dataclass(frozen=True)
class HexapodConfig(WorldConfig):
    """The hexapod's run (:class:`sim_bridge.plant.simulator.WorldConfig` and its description).

    Its modules are the snake's under firmware ``strategy4`` (``sea``); only 'world' pushes,
    whose ``links`` are body indices (0 the body, 1 + 3 (leg − 1) + j the links of leg
    ``leg``); ``base_position`` is the body centre (x, y) at reset, or (x, y, z): without z
    the body is lowered until the lowest foot is 1 mm above its support.

    :param hexapod: geometry and masses.
    :param platform: the rising platform of Fig. 9, or ``None``.
    """

    sea: SEAParams = field(default_factory=lambda: HEXAPOD_SEA)
    hexapod: HexapodParams = field(default_factory=HexapodParams)
    platform: Optional[Platform] = None

    @property
    def n_joints(self) -> int:
        """The hexapod's joints."""
        return self.hexapod.n_joints

    @property
    def n_bodies(self) -> int:
        """The hexapod's bodies, the body first."""
        return self.hexapod.n_bodies

    def __post_init__(self) -> None:
        """The checks of every robot's run, and the hexapod's own."""
        super().__post_init__()
        if self.base_position is not None:
            pos = tuple(float(v) for v in self.base_position)
            if len(pos) not in (2, 3) or not all(math.isfinite(v) for v in pos):
                raise ValueError('base_position needs (x, y) or (x, y, z)')
            object.__setattr__(self, 'base_position', pos)
        if any(push.mode != 'world' for push in self.pushes):
            raise ValueError("the hexapod takes only 'world' pushes")

    @property
    def robot(self) -> str:
        """'hexapod'."""
        return 'hexapod'


class HexapodSimulator(SEARobotSimulator):
    """The SEA hexapod; the API of :class:`sim_bridge.plant.simulator.SnakeSimulator`.

    :param config: the run's configuration.
    """

    def __init__(self, config: HexapodConfig = HexapodConfig()) -> None:
        self.params = config.hexapod
        super().__init__(config, self.params.n_joints, self.params.n_bodies, joint_names(),
                         self.params.body_masses)
        self.reset()

    # ----------------------------------------------------------------------------- setup
    def reset(self, initial_joint_positions: Optional[Sequence[float]] = None,
              base_position: Optional[Sequence[float]] = None,
              base_yaw: Optional[float] = None) -> None:
        """Rebuild the world and put the hexapod at rest on its feet; time restarts at 0.

        :param initial_joint_positions: joint angles [rad]; the config's when ``None``.
        :param base_position: body (x, y) or (x, y, z) [m]; the config's when ``None``.
        :param base_yaw: body heading [rad]; the config's when ``None``.
        """
        cfg = self.config
        # The platform after the ground, pegs and obstacles: the body ids stay as they were.
        q0 = self._reset_world(initial_joint_positions)
        if cfg.platform is not None:
            self.engine.add_platform(cfg.platform)
        pos = base_position if base_position is not None else cfg.base_position
        pos = (0.0, 0.0) if pos is None else tuple(float(v) for v in pos)
        yaw = cfg.base_yaw if base_yaw is None else float(base_yaw)
        if len(pos) == 2:
            pos = (pos[0], pos[1], self.standing_height(q0, pos, yaw))
        orn = quaternion_from_rpy((0.0, 0.0, yaw))
        build_hexapod(self.engine, self.params, pos, orn, visual=cfg.gui, sea=cfg.sea)
        self._place(q0)

    def standing_height(self, q: Sequence[float], xy: Sequence[float], yaw: float) -> float:
        """Body height that puts the lowest foot ``FOOT_CLEARANCE`` above its support.

        :param q: joint angles [rad].
        :param xy: body (x, y) [m].
        :param yaw: body heading [rad].
        :return: z of the body centre [m].
        """
        q = np.asarray(q, dtype=float)
        gaps = []
        for leg in range(N_LEGS):
            foot = leg_foot_position(self.params, leg, q[3 * leg:3 * leg + 3],
                                     (xy[0], xy[1], 0.0), yaw)
            support = support_height(self.config.obstacles, foot[0], foot[1])
            plat = self.config.platform
            if plat is not None and plat.covers(foot[0], foot[1]):
                support = max(support, plat.top(0.0))
            gaps.append(foot[2] - self.params.foot_radius - support)
        return FOOT_CLEARANCE - min(gaps)

    # ----------------------------------------------------------------------------- stepping
    def step(self, n_substeps: int = 1) -> None:
        """Advance the physics by ``n_substeps`` fixed steps.

        :param n_substeps: number of physics steps.
        """
        plat = self.config.platform
        for _ in range(n_substeps):
            t = self._steps * self.dt
            self._sea_torques(t)
            if plat is not None:
                # The top over the coming step: its position now and the velocity it keeps.
                self.engine.set_platform(plat.top(t), plat.velocity(t))
            if self.config.pushes:
                self._apply_pushes(t)
            self.engine.step()
            self._steps += 1

    def _apply_pushes(self, t: float) -> None:
        self._push_magnitudes[:] = 0.0
        com = None
        for k, push in enumerate(self.config.pushes):
            scale = push.scale(t)
            if scale <= 0.0:
                continue
            if com is None:
                com = self.link_positions()
            d = np.asarray(push.direction)
            force = (push.force * scale / np.linalg.norm(d)) * d
            for b in push.links:
                self.engine.apply_force(b - 1, force.tolist(), com[b].tolist())
            self._push_magnitudes[k] = push.force * scale * len(push.links)

    # ----------------------------------------------------------------------------- reading
    def joint_frames(self) -> Tuple[np.ndarray, np.ndarray]:
        """World positions and unit axes of the joints (18, 3) each."""
        pos, quat = self.engine.link_frame_poses(self._link_idx)
        return pos, _rotate(quat, joint_axes())

    def foot_positions(self) -> np.ndarray:
        """World centres of the six feet (6, 3) [m]."""
        pos, quat = self.engine.link_frame_poses(list(range(2, self.n_joints, 3)))
        down = np.tile([self.params.tibia_offset, 0.0, -self.params.tibia_length], (N_LEGS, 1))
        return pos + _rotate(quat, down)

    def body_roll_pitch(self) -> Tuple[float, float]:
        """Roll and pitch of the body [rad] (positive roll: the left side up)."""
        _, orn = self.engine.base_pose()
        roll, pitch, _ = rpy_from_quaternion(orn)
        return float(roll), float(pitch)

    def platform_height(self) -> Optional[float]:
        """Current top of the platform [m], ``None`` without one."""
        if self.config.platform is None:
            return None
        return self.engine.platform_height()


def hexapod_config_from_dict(data: Mapping[str, Any]) -> HexapodConfig:
    """Build a :class:`HexapodConfig` from plain nested data (e.g. YAML).

    Keys are its fields; ``sea`` and ``hexapod`` are mappings of the fields of
    :class:`SEAParams` and :class:`HexapodParams`; ``platform`` a mapping of
    :class:`Platform`'s (or null); ``pushes``, ``pegs``, ``obstacles``, ``stalls`` lists.

    :param data: the mapping.
    :return: the configuration.
    :raises ValueError: on unknown keys or bad values.
    """
    data = dict(data)
    kw: dict = {}
    kw['pushes'] = pushes_from_config(data.pop('pushes', None) or [])
    kw['pegs'] = pegs_from_config(data.pop('pegs', None) or [])
    kw['obstacles'] = obstacles_from_config(data.pop('obstacles', None) or [])
    kw['stalls'] = stalls_from_config(data.pop('stalls', None) or [], joint_names())
    try:
        plat = data.pop('platform', None)
        if plat is not None and not isinstance(plat, Platform):
            plat = Platform(**plat)
        kw['platform'] = plat
        kw['sea'] = replace(HEXAPOD_SEA, **(data.pop('sea', None) or {}))
        kw['hexapod'] = replace(HexapodParams(), **(data.pop('hexapod', None) or {}))
        return HexapodConfig(**kw, **data)
    except TypeError as exc:
        raise ValueError(str(exc)) from exc
