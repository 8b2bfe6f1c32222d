"""Model of the 18-module series-elastic snake: its description (URDF), loaded into an engine.

Layout (``N`` = ``n_joints``, 18 by default, head first)::

    body 0                    body 1        ...   body N-1       body N
    (head cap)[module 1]-j1-[module 2]-j2- ... -[module N]-jN-(tail cap)

There are N modules and N joints, as in the paper: the actuator of module i drives joint i,
whose output is the next module (or, for the last one, the tail cap). So the robot has
N + 1 bodies; the head cap (camera and connector) is part of body 0. Body 0 (the head module)
is the engine's base; body b >= 1 is the engine's link ``b - 1``, which is also the child link
of joint b (joint index ``b - 1``).

Frames: in the straight pose the head points along the base's +x, the body extends toward
−x, +z is up. Odd joints (1, 3, ...) rotate about the local +z axis (yaw, in the ground plane),
even joints about the local +y axis (pitch, out of the plane). A positive angle rotates the
tail side counter-clockwise about that axis: for a yaw joint it swings the tail toward −y,
for a pitch joint it lifts the tail.

Geometry and masses are the CMU SEA snake's: modules of 0.205 kg, 0.0639 m joint to joint,
radius 0.026 m; a 16-module snake is 1.174 m and 3.657 kg, so head and tail caps (with the
cables) are 0.152 m and 0.38 kg together, split equally here (the split is an estimate).

Collision shapes are capsules along the body axis. Self-collision is off by default (adjacent
capsules overlap at the joint by construction; non-adjacent collisions can be enabled).
"""

from dataclasses import dataclass
import math
from typing import List, Sequence, Tuple

import numpy as np

from .description import ALONG_X, Joint, Link, RobotDescription, Shape
from .physics import PhysicsEngine, RobotContact
from .sea import SEAParams

FRICTION_MODES = ('isotropic', 'anisotropic')


@dataclass(frozen=True)
class SnakeParams:
    """Geometry, mass and contact parameters of the snake.

    Friction is the product of the two bodies' coefficients (:mod:`sim_bridge.plant.physics`); the
    ground and pegs are given 1.0 so that the values below are the effective link-ground
    coefficients.

    :param n_joints: number of modules = number of joints.
    :param module_length: length of one module along the body [m].
    :param module_radius: radius of the capsule [m].
    :param module_mass: mass of one module [kg].
    :param head_cap_length: length of the head cap ahead of module 1 [m].
    :param head_cap_mass: mass of the head cap [kg].
    :param tail_cap_length: length of the tail cap behind the last joint [m].
    :param tail_cap_mass: mass of the tail cap [kg].
    :param friction_mode: 'isotropic' (braided sleeve: no progress on open ground) or
        'anisotropic' (low friction along the body axis, high sideways).
    :param friction: isotropic Coulomb coefficient.
    :param friction_axial: anisotropic mode: nominal coefficient along the body axis.
    :param friction_lateral: anisotropic mode: nominal coefficient sideways (and vertical).
    :param self_collision: collide non-adjacent bodies with each other.
    """

    n_joints: int = 18
    module_length: float = 0.0639
    module_radius: float = 0.026
    module_mass: float = 0.205
    head_cap_length: float = 0.076
    head_cap_mass: float = 0.19
    tail_cap_length: float = 0.076
    tail_cap_mass: float = 0.19
    friction_mode: str = 'isotropic'
    friction: float = 0.2
    friction_axial: float = 0.1
    friction_lateral: float = 0.6
    self_collision: bool = False

    def __post_init__(self) -> None:
        """Reject impossible values."""
        if self.n_joints < 1:
            raise ValueError('n_joints must be >= 1')
        for name in ('module_length', 'module_radius', 'module_mass', 'head_cap_length',
                     'head_cap_mass', 'tail_cap_length', 'tail_cap_mass'):
            if not getattr(self, name) > 0.0:
                raise ValueError(f'SnakeParams.{name} must be > 0')
        for name in ('module_length', 'head_cap_length', 'tail_cap_length'):
            if getattr(self, name) < 2 * self.module_radius:
                raise ValueError(f'{name} must be >= 2 * module_radius (capsule)')
        if self.friction_mode not in FRICTION_MODES:
            raise ValueError(f'friction_mode must be one of {FRICTION_MODES}, '
                             f'got {self.friction_mode!r}')
        for name in ('friction', 'friction_axial', 'friction_lateral'):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f'SnakeParams.{name} must be >= 0')

    @property
    def n_bodies(self) -> int:
        """Number of rigid bodies: the modules plus the tail cap."""
        return self.n_joints + 1

    @property
    def body_masses(self) -> np.ndarray:
        """Mass of every body, head first [kg]."""
        masses = np.full(self.n_joints + 1, self.module_mass)
        masses[0] += self.head_cap_mass
        masses[-1] = self.tail_cap_mass
        return masses

    @property
    def head_com_offset(self) -> float:
        """How far ahead of module 1's centre the head body's centre of mass lies [m]."""
        arm = (self.module_length + self.head_cap_length) / 2
        return self.head_cap_mass * arm / (self.module_mass + self.head_cap_mass)

    @property
    def length(self) -> float:
        """Total length of the straight snake, head tip to tail tip [m]."""
        return self.n_joints * self.module_length + self.head_cap_length + self.tail_cap_length


def joint_names(n_joints: int = 18) -> List[str]:
    """Joint names ``joint_01`` ... head first.

    :param n_joints: number of joints.
    :return: the names.
    """
    return [f'joint_{i:02d}' for i in range(1, n_joints + 1)]


def joint_axes(n_joints: int = 18) -> np.ndarray:
    """Rotation axis of every joint in its child's frame: odd joints z (yaw), even y (pitch).

    :param n_joints: number of joints.
    :return: array (n_joints, 3).
    """
    axes = np.zeros((n_joints, 3))
    axes[0::2, 2] = 1.0
    axes[1::2, 1] = 1.0
    return axes


SNAKE_COLOURS = {'head': (0.9, 0.2, 0.1, 1.0), 'module': (0.2, 0.3, 0.8, 1.0),
                 'tail': (0.3, 0.3, 0.3, 1.0)}


def snake_link_names(n_joints: int = 18) -> List[str]:
    """``base_link`` (module 1 with the head cap), ``module_02`` ... , ``tail_cap``.

    :param n_joints: number of joints (= modules).
    :return: the names, head first: entry ``b`` is body ``b`` of :mod:`sim_bridge.plant.snake`.
    """
    return ['base_link'] + [f'module_{i:02d}' for i in range(2, n_joints + 1)] + ['tail_cap']


def snake_description(params: SnakeParams = SnakeParams(),
                      sea: SEAParams = SEAParams()) -> RobotDescription:
    """The SEA snake of :mod:`sim_bridge.plant.snake`: its bodies, frames and joints.

    ``base_link`` is module 1 with the head cap, one capsule, its frame at module 1's centre;
    ``module_k`` and ``tail_cap`` have their frames at their (front) joint, ``joint_k``. Odd
    joints yaw about z, even joints pitch about y. Joint limits are the modules' range
    (``sea.joint_limit``), effort their peak torque, velocity their no-load speed.

    :param params: geometry and masses.
    :param sea: the modules (limits).
    :return: the description.
    """
    n, length, radius = params.n_joints, params.module_length, params.module_radius
    head, tail = params.head_cap_length, params.tail_cap_length
    names = snake_link_names(n)

    def capsule(centre: float, span: float) -> Shape:
        return Shape('capsule', (radius, span - 2 * radius), (centre, 0.0, 0.0), ALONG_X)

    links = [Link(names[0], params.module_mass + params.head_cap_mass,
                  (params.head_com_offset, 0.0, 0.0), (capsule(head / 2, length + head),),
                  SNAKE_COLOURS['head'])]
    for k in range(1, n):
        links.append(Link(names[k], params.module_mass, (-length / 2, 0.0, 0.0),
                          (capsule(-length / 2, length),), SNAKE_COLOURS['module']))
    links.append(Link(names[n], params.tail_cap_mass, (-tail / 2, 0.0, 0.0),
                      (capsule(-tail / 2, tail),), SNAKE_COLOURS['tail']))
    joints = []
    for k, name in enumerate(joint_names(n)):
        axis = (0.0, 0.0, 1.0) if k % 2 == 0 else (0.0, 1.0, 0.0)
        joints.append(Joint(name, names[k], names[k + 1],
                            (-length / 2 if k == 0 else -length, 0.0, 0.0), axis=axis,
                            limit=(-sea.joint_limit, sea.joint_limit),
                            effort=sea.torque_limit, velocity=sea.no_load_speed))
    camera = Joint('head_camera_joint', names[0], 'head_camera',
                   (length / 2 + head, 0.0, 0.0), kind='fixed')
    return RobotDescription('sea_snake', tuple(links), tuple(joints), (camera,))


def build_snake(engine: PhysicsEngine, params: SnakeParams, base_position: Sequence[float],
                base_orientation: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
                fixed_base: bool = False, visual: bool = False,
                sea: SEAParams = SEAParams()) -> None:
    """Load the snake's description (:func:`snake_description`) into an engine.

    :param engine: the engine, its world built.
    :param params: snake parameters.
    :param base_position: world position of the head module's centre [m].
    :param base_orientation: world orientation of the head module (x, y, z, w).
    :param fixed_base: weld the head module to the world (cantilever experiments).
    :param visual: also load visual shapes (only useful with the GUI).
    :param sea: the modules (the description's joint limits; no effect on the physics).
    """
    engine.load_robot(snake_description(params, sea), base_position, base_orientation,
                      snake_contact(params), fixed_base=fixed_base,
                      self_collision=params.self_collision, visual=visual)


def snake_contact(params: SnakeParams) -> RobotContact:
    """The snake's friction: one coefficient for every body, or the anisotropic pair.

    :param params: snake parameters.
    :return: the contact parameters.
    """
    n = params.n_bodies
    if params.friction_mode == 'isotropic':
        return RobotContact((params.friction,) * n, ((1.0, 1.0, 1.0),) * n)
    lateral = max(params.friction_lateral, 1e-9)
    # The directions are scaled in the link's inertial frame, whose x is the body axis.
    return RobotContact((lateral,) * n, ((params.friction_axial / lateral, 1.0, 1.0),) * n)


def straight_body_positions(params: SnakeParams, base_position: Sequence[float],
                            yaw: float = 0.0) -> Tuple[np.ndarray, np.ndarray]:
    """Centres of mass and joint positions of the straight snake lying along its heading.

    :param params: snake parameters.
    :param base_position: head module centre [m].
    :param yaw: heading of the head about world z [rad].
    :return: (body COMs (n_bodies, 3), joint positions (n_joints, 3)).
    """
    n, length = params.n_joints, params.module_length
    back = -np.arange(n + 1, dtype=float) * length
    back[0] = params.head_com_offset
    back[-1] = -(n - 0.5) * length - params.tail_cap_length / 2
    joints = -(np.arange(n, dtype=float) + 0.5) * length
    heading = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    base = np.asarray(base_position, dtype=float)
    return base + back[:, None] * heading, base + joints[:, None] * heading


def planar_body_positions(params: SnakeParams, joint_positions: Sequence[float],
                          base_xy: Sequence[float] = (0.0, 0.0),
                          yaw: float = 0.0) -> np.ndarray:
    """Centres of mass of all bodies in the ground plane for a pose with level pitch joints.

    Planar forward kinematics of :func:`build_snake`'s chain: only the yaw (odd) joints bend
    it; the pitch joints are taken as 0. Used to place a shaped snake before it is built.

    :param params: snake parameters.
    :param joint_positions: joint angles, head first [rad] (pitch entries are ignored).
    :param base_xy: head module centre [m].
    :param yaw: heading of the head module [rad].
    :return: array (n_bodies, 2) [m], head first.
    """
    q = np.asarray(joint_positions, dtype=float).reshape(-1)
    n, length = params.n_joints, params.module_length
    if q.shape != (n,):
        raise ValueError(f'expected {n} joint positions, got {q.size}')
    out = np.zeros((n + 1, 2))
    heading = float(yaw)
    ahead = np.array([math.cos(heading), math.sin(heading)])
    out[0] = np.asarray(base_xy, dtype=float) + params.head_com_offset * ahead
    joint = np.asarray(base_xy, dtype=float) - 0.5 * length * ahead
    for j in range(n):
        if j % 2 == 0:
            heading += q[j]
        back = -np.array([math.cos(heading), math.sin(heading)])
        if j < n - 1:
            out[j + 1] = joint + 0.5 * length * back
            joint = joint + length * back
        else:
            out[j + 1] = joint + params.tail_cap_length / 2 * back
    return out


def principal_axis(xy: np.ndarray, masses: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """The bodies' mass-weighted least-squares axis in the ground plane.

    :param xy: (bodies, 2) positions [m].
    :param masses: (bodies,) masses [kg].
    :return: the centroid (2,) [m] and the axis' unit direction (2,) (its sign arbitrary).
    """
    origin = masses @ xy / masses.sum()
    d = xy - origin
    _, vecs = np.linalg.eigh((d * masses[:, None]).T @ d)
    return origin, vecs[:, -1]


def centred_base_pose(params: SnakeParams, joint_positions: Sequence[float],
                      center: Sequence[float] = (0.0, 0.0),
                      heading: float = 0.0) -> Tuple[Tuple[float, float], float]:
    """Head position and yaw that put a shaped snake's centroid at ``center``, facing ``heading``.

    The body's mass-weighted principal axis is turned to ``heading``, the head on the
    positive side, so that a wave lies along the direction of travel.

    :param params: snake parameters.
    :param joint_positions: the pose (see :func:`planar_body_positions`).
    :param center: where the mass-weighted centroid goes [m].
    :param heading: direction of the principal axis, head-ward [rad].
    :return: ((x, y) of the head module centre, its yaw [rad]).
    """
    xy = planar_body_positions(params, joint_positions)
    c, u = principal_axis(xy, params.body_masses)
    if (xy[0] - c) @ u < 0.0:
        u = -u
    turn = float(heading) - math.atan2(u[1], u[0])
    rot = np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]])
    # planar_body_positions put module 1's centre, the base frame, at the origin.
    head = rot @ -c + np.asarray(center, dtype=float)
    return (float(head[0]), float(head[1])), turn
