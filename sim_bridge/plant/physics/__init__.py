"""The physics engines behind the simulators: one interface, PyBullet (the default) and MuJoCo.

:class:`sim_bridge.plant.simulator.SEARobotSimulator` and its robots talk to an engine only
through :class:`PhysicsEngine`; the SEA modules (:mod:`sim_bridge.plant.sea`), the robots'
descriptions (:mod:`sim_bridge.plant.description`), the terrain (:mod:`sim_bridge.plant.terrain`)
and the scenarios are shared by both. Only :mod:`.pybullet_engine` (with :mod:`.bullet_urdf`)
imports PyBullet and only :mod:`.mujoco_engine` imports MuJoCo (test/system/test_architecture.py
checks it).

Indices: a robot's bodies are numbered base first (body 0, then the description's links in
order); the engine's *links* are the bodies after the base, link ``b - 1`` being body ``b``
and the child of joint ``b - 1``, PyBullet's numbering. Quaternions are (x, y, z, w), world
frame throughout.

A world is built in one order, which both engines keep: :meth:`PhysicsEngine.reset`, then
the ground, pegs, obstacles and platform, then the robot (:meth:`PhysicsEngine.load_robot`),
then :meth:`PhysicsEngine.set_joint_states`. MuJoCo compiles its model when the robot comes.
"""

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, List, Optional, Sequence, Tuple

import numpy as np

#: The engines a simulator can run on, the default first.
ENGINES = ('pybullet', 'mujoco')
DEFAULT_ENGINE = ENGINES[0]

Vector = Tuple[float, float, float]


@dataclass(frozen=True)
class Contact:
    """One contact point between the robot and the world, as the engine reports it.

    :param body: the robot's body (0 = base).
    :param other: what it touches: 'ground', 'peg', 'obstacle', 'platform' or 'robot'.
    :param index: which one of them (the peg's or obstacle's index, the robot's body; 0
        for the ground and the platform).
    :param position: the contact point in the world [m].
    :param normal: unit normal, pointing from ``other`` onto ``body``.
    :param normal_force: the normal force's magnitude [N].
    """

    body: int
    other: str
    index: int
    position: Tuple[float, float, float]
    normal: Tuple[float, float, float]
    normal_force: float


@dataclass(frozen=True)
class RobotContact:
    """How the robot's bodies touch the world.

    :param friction: Coulomb coefficient of every body, base first, against a world surface
        of coefficient 1 (world coefficients multiply it).
    :param anisotropy: per body, the coefficient's scale along its inertial frame's x, y, z
        (PyBullet's anisotropic friction); ``None``: isotropic.
    :param restitution: the bodies' restitution; ``None``: the engine's default.
    """

    friction: Tuple[float, ...]
    anisotropy: Optional[Tuple[Vector, ...]] = None
    restitution: Optional[float] = None


class PhysicsEngine(ABC):
    """A world with one robot of revolute joints, driven by joint torques and pushes.

    Joint torques (:meth:`set_joint_torques`) and external forces (:meth:`apply_force`) act
    during the next :meth:`step` only.
    """

    #: The engine's name (an entry of :data:`ENGINES`).
    name = ''

    # ------------------------------------------------------------------------- building
    @abstractmethod
    def reset(self, dt: float, gravity: float, solver_iterations: int) -> None:
        """Empty the world and set its fixed step, gravity (toward −z) and solver iterations.

        :param dt: the fixed physics step [s].
        :param gravity: [m/s²].
        :param solver_iterations: iterations of the constraint solver.
        """

    @abstractmethod
    def add_ground(self, friction: float = 1.0) -> None:
        """Add the infinite ground plane at z = 0.

        :param friction: its coefficient (multiplied with the robot's).
        """

    @abstractmethod
    def add_pegs(self, pegs: Sequence[Any], friction: float = 1.0) -> None:
        """Add static vertical cylinders standing on the ground.

        :param pegs: :class:`sim_bridge.plant.terrain.Peg` items.
        :param friction: their coefficient (multiplied with the robot's).
        """

    @abstractmethod
    def add_obstacles(self, obstacles: Sequence[Any]) -> None:
        """Add static boxes and spheres (:class:`sim_bridge.plant.terrain.Box`, ``Sphere``).

        :param obstacles: the obstacles, each with its own friction.
        """

    @abstractmethod
    def add_platform(self, platform: Any) -> None:
        """Add Fig. 9's platform, a box driven kinematically (:meth:`set_platform`).

        It does not collide with the ground.

        :param platform: a :class:`sim_bridge.plant.hexapod.Platform`.
        """

    @abstractmethod
    def load_robot(self, description: Any, base_position: Sequence[float],
                   base_orientation: Sequence[float], contact: RobotContact,
                   fixed_base: bool = False, self_collision: bool = False,
                   visual: bool = False) -> None:
        """Add the robot; its joints are free (no motors, no limits), ready for torques.

        :param description: a :class:`sim_bridge.plant.description.RobotDescription`.
        :param base_position: world position of its base link's frame [m].
        :param base_orientation: its orientation (x, y, z, w).
        :param contact: the bodies' friction.
        :param fixed_base: weld the base to the world.
        :param self_collision: collide non-adjacent bodies with each other.
        :param visual: load the visual shapes too (only for a GUI).
        :raises RuntimeError: if the engine's joints are not the description's, in order.
        """

    @abstractmethod
    def set_joint_states(self, q: Sequence[float], qd: Sequence[float]) -> None:
        """Put the joints at angles ``q`` [rad] with velocities ``qd`` [rad/s].

        :param q: one angle per joint.
        :param qd: one velocity per joint.
        """

    # ------------------------------------------------------------------------- stepping
    @abstractmethod
    def set_joint_torques(self, tau: np.ndarray) -> None:
        """Torques on the joints during the next step [N·m] (positive along the axis).

        :param tau: one per joint.
        """

    @abstractmethod
    def apply_force(self, link: int, force: Sequence[float], position: Sequence[float]
                    ) -> None:
        """A force on a body during the next step, in the world frame.

        :param link: the body's link index (-1: the base).
        :param force: [N].
        :param position: where it acts [m].
        """

    @abstractmethod
    def set_platform(self, top: float, velocity: float) -> None:
        """Drive the platform's top to ``top`` [m], moving at ``velocity`` [m/s].

        :param top: height of the top surface.
        :param velocity: its vertical velocity over the coming step.
        """

    @abstractmethod
    def step(self) -> None:
        """Advance one fixed step."""

    # ------------------------------------------------------------------------- reading
    @abstractmethod
    def joint_states(self) -> Tuple[np.ndarray, np.ndarray]:
        """Joint angles [rad] and velocities [rad/s], in joint order.

        :return: two arrays of length n_joints.
        """

    @abstractmethod
    def base_pose(self) -> Tuple[Sequence[float], Sequence[float]]:
        """Centre of mass and orientation of the base body.

        :return: position (3) [m] and quaternion (4).
        """

    @abstractmethod
    def link_com_poses(self, links: Sequence[int]) -> Tuple[np.ndarray, np.ndarray]:
        """Centres of mass and inertial-frame orientations of some links.

        :param links: link indices (body - 1).
        :return: positions (k, 3) [m] and quaternions (k, 4).
        """

    @abstractmethod
    def link_frame_poses(self, links: Sequence[int]) -> Tuple[np.ndarray, np.ndarray]:
        """Link frames (at their joints) of some links.

        :param links: link indices (body - 1).
        :return: positions (k, 3) [m] and quaternions (k, 4).
        """

    @abstractmethod
    def platform_height(self) -> float:
        """The platform's top [m]."""

    @abstractmethod
    def body_dynamics(self, body: int) -> Tuple[float, Vector]:
        """Mass and principal moments of inertia the engine uses for a robot body.

        :param body: body index (0 = base).
        :return: mass [kg] and (ixx, iyy, izz) about the centre of mass [kg m²].
        """

    @abstractmethod
    def contacts(self) -> List[Contact]:
        """The robot's contacts after the last step.

        :return: one entry per contact point.
        """

    @property
    @abstractmethod
    def native(self) -> Any:
        """The engine's own handle (PyBullet: the client; MuJoCo: (model, data))."""

    @abstractmethod
    def close(self) -> None:
        """Release the engine (idempotent)."""


def make_engine(name: str = DEFAULT_ENGINE, gui: bool = False) -> PhysicsEngine:
    """A new, empty engine.

    :param name: an entry of :data:`ENGINES`.
    :param gui: open the engine's viewer (PyBullet only).
    :return: the engine; :meth:`PhysicsEngine.reset` it before use.
    :raises ValueError: on an unknown name, or a viewer the engine does not have.
    """
    check_engine(name)
    if name == 'mujoco':
        if gui:
            raise ValueError('the mujoco engine has no GUI here; use engine pybullet for gui')
        from sim_bridge.plant.physics.mujoco_engine import MujocoEngine
        return MujocoEngine()
    from sim_bridge.plant.physics.pybullet_engine import PybulletEngine
    return PybulletEngine(gui)


def check_engine(name: str) -> str:
    """``name`` if it is an engine's.

    :param name: an engine's name.
    :return: ``name``.
    :raises ValueError: if it is none of :data:`ENGINES`.
    """
    if name not in ENGINES:
        raise ValueError(f'engine must be one of {ENGINES}, got {name!r}')
    return name
