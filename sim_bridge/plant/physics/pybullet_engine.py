"""The PyBullet engine (the default): every PyBullet call the simulators make is here.

The calls and their order are those the simulators made before the engine interface existed,
so runs are the same to the last bit: the world is ``resetSimulation`` with a fixed step and
``deterministicOverlappingPairs``, static bodies are ``createMultiBody`` with mass 0, the robot
is its description's URDF (:mod:`.bullet_urdf`), joints are driven by ``TORQUE_CONTROL``.

Friction in Bullet is the product of the two bodies' coefficients, so a world surface of
coefficient 1 leaves the robot's own.
"""

from typing import List, Sequence, Tuple

import numpy as np
import pybullet
from pybullet_utils import bullet_client

from . import Contact, PhysicsEngine, RobotContact
from .bullet_urdf import load_robot
from ..description import quaternion_from_rpy
from ..terrain import Box


class PybulletEngine(PhysicsEngine):
    """A PyBullet physics server of this process (DIRECT, or the GUI).

    :param gui: open the PyBullet GUI instead of DIRECT mode.
    """

    name = 'pybullet'

    def __init__(self, gui: bool = False) -> None:
        mode = pybullet.GUI if gui else pybullet.DIRECT
        self._client = bullet_client.BulletClient(connection_mode=mode)
        # BulletClient builds a functools.partial on every attribute access; bind the
        # functions of the per-step path once.
        c = self._client
        self._get_joint_states = c.getJointStates
        self._set_joint_array = c.setJointMotorControlArray
        self._get_link_states = c.getLinkStates
        self._get_base = c.getBasePositionAndOrientation
        self._apply_force = c.applyExternalForce
        self._step_sim = c.stepSimulation
        self.body = -1
        self.ground = -1
        self.platform = -1
        self._others: dict = {}
        self._joint_idx: List[int] = []

    def reset(self, dt: float, gravity: float, solver_iterations: int) -> None:
        """Empty the world; see :meth:`PhysicsEngine.reset`."""
        c = self._client
        c.resetSimulation()
        c.setPhysicsEngineParameter(fixedTimeStep=dt, numSolverIterations=solver_iterations,
                                    deterministicOverlappingPairs=1)
        c.setGravity(0.0, 0.0, -gravity)
        self.body = self.ground = self.platform = -1
        self._others = {}

    def add_ground(self, friction: float = 1.0) -> None:
        """The ground plane; see :meth:`PhysicsEngine.add_ground`."""
        c = self._client
        shape = c.createCollisionShape(pybullet.GEOM_PLANE)
        self.ground = c.createMultiBody(0.0, shape)
        c.changeDynamics(self.ground, -1, lateralFriction=friction, restitution=0.0)
        self._others[self.ground] = ('ground', 0)

    def add_pegs(self, pegs: Sequence, friction: float = 1.0) -> None:
        """Static cylinders; see :meth:`PhysicsEngine.add_pegs`."""
        c = self._client
        for i, peg in enumerate(pegs):
            shape = c.createCollisionShape(pybullet.GEOM_CYLINDER, radius=peg.radius,
                                           height=peg.height)
            body = c.createMultiBody(0.0, shape, -1, [peg.x, peg.y, peg.height / 2])
            c.changeDynamics(body, -1, lateralFriction=friction, restitution=0.0)
            self._others[body] = ('peg', i)

    def add_obstacles(self, obstacles: Sequence) -> None:
        """Static boxes and spheres; see :meth:`PhysicsEngine.add_obstacles`."""
        c = self._client
        for i, obs in enumerate(obstacles):
            if isinstance(obs, Box):
                shape = c.createCollisionShape(pybullet.GEOM_BOX,
                                               halfExtents=[v / 2 for v in obs.size])
                orn = list(quaternion_from_rpy(obs.rpy))
            else:
                shape = c.createCollisionShape(pybullet.GEOM_SPHERE, radius=obs.radius)
                orn = [0.0, 0.0, 0.0, 1.0]
            body = c.createMultiBody(0.0, shape, -1, list(obs.position), orn)
            c.changeDynamics(body, -1, lateralFriction=obs.friction, restitution=0.0)
            self._others[body] = ('obstacle', i)

    def add_platform(self, platform) -> None:
        """A fixed base with one prismatic link, the box, its frame at the top surface."""
        c = self._client
        half = [platform.size[0] / 2, platform.size[1] / 2, platform.thickness / 2]
        col = c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half,
                                     collisionFramePosition=[0, 0, -platform.thickness / 2])
        body = c.createMultiBody(
            baseMass=0.0, baseCollisionShapeIndex=-1,
            basePosition=[platform.center[0], platform.center[1], 0.0],
            linkMasses=[20.0], linkCollisionShapeIndices=[col], linkVisualShapeIndices=[-1],
            linkPositions=[[0, 0, 0]], linkOrientations=[[0, 0, 0, 1]],
            linkInertialFramePositions=[[0, 0, -platform.thickness / 2]],
            linkInertialFrameOrientations=[[0, 0, 0, 1]], linkParentIndices=[0],
            linkJointTypes=[pybullet.JOINT_PRISMATIC], linkJointAxis=[[0, 0, 1]])
        c.changeDynamics(body, 0, lateralFriction=platform.friction, restitution=0.0)
        c.setCollisionFilterPair(body, self.ground, 0, -1, 0)
        c.resetJointState(body, 0, platform.initial_height, 0.0)
        self.platform = body
        self._others[body] = ('platform', 0)

    def load_robot(self, description, base_position: Sequence[float],
                   base_orientation: Sequence[float], contact: RobotContact,
                   fixed_base: bool = False, self_collision: bool = False,
                   visual: bool = False) -> None:
        """The description's URDF with ``loadURDF``; see :meth:`PhysicsEngine.load_robot`."""
        c = self._client
        self.body = load_robot(c, description, base_position, base_orientation,
                               fixed_base=fixed_base, self_collision=self_collision,
                               visual=visual)
        self._joint_idx = list(range(len(description.joints)))
        for link in range(-1, len(description.links) - 1):
            kw = {'lateralFriction': contact.friction[link + 1]}
            if contact.anisotropy is not None:
                kw['anisotropicFriction'] = list(contact.anisotropy[link + 1])
            if contact.restitution is not None:
                kw['restitution'] = contact.restitution
            c.changeDynamics(self.body, link, **kw)

    def set_joint_states(self, q: Sequence[float], qd: Sequence[float]) -> None:
        """Reset the joints; see :meth:`PhysicsEngine.set_joint_states`."""
        for j, angle in enumerate(q):
            self._client.resetJointState(self.body, j, float(angle), float(qd[j]))

    def set_joint_torques(self, tau: np.ndarray) -> None:
        """Torques for the next step; see :meth:`PhysicsEngine.set_joint_torques`."""
        self._set_joint_array(self.body, self._joint_idx, pybullet.TORQUE_CONTROL,
                              forces=tau.tolist())

    def apply_force(self, link: int, force: Sequence[float], position: Sequence[float]
                    ) -> None:
        """A world-frame force for the next step; see :meth:`PhysicsEngine.apply_force`."""
        self._apply_force(self.body, link, list(force), list(position), pybullet.WORLD_FRAME)

    def set_platform(self, top: float, velocity: float) -> None:
        """Position and velocity of the platform's joint; a stiff motor keeps the velocity."""
        c = self._client
        c.resetJointState(self.platform, 0, top, velocity)
        c.setJointMotorControl2(self.platform, 0, pybullet.VELOCITY_CONTROL,
                                targetVelocity=velocity, force=1e6)

    def step(self) -> None:
        """``stepSimulation``."""
        self._step_sim()

    def joint_states(self) -> Tuple[np.ndarray, np.ndarray]:
        """Joint angles and velocities; see :meth:`PhysicsEngine.joint_states`."""
        states = self._get_joint_states(self.body, self._joint_idx)
        n = len(self._joint_idx)
        return (np.fromiter((s[0] for s in states), float, n),
                np.fromiter((s[1] for s in states), float, n))

    def base_pose(self) -> Tuple[Sequence[float], Sequence[float]]:
        """The base's centre of mass and orientation."""
        return self._get_base(self.body)

    def link_com_poses(self, links: Sequence[int]) -> Tuple[np.ndarray, np.ndarray]:
        """Centres of mass of links; see :meth:`PhysicsEngine.link_com_poses`."""
        states = self._get_link_states(self.body, links, computeForwardKinematics=1)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def link_frame_poses(self, links: Sequence[int]) -> Tuple[np.ndarray, np.ndarray]:
        """Link frames; see :meth:`PhysicsEngine.link_frame_poses`."""
        states = self._get_link_states(self.body, links, computeForwardKinematics=1)
        return np.array([s[4] for s in states]), np.array([s[5] for s in states])

    def platform_height(self) -> float:
        """The platform's joint position, its top [m]."""
        return float(self._client.getJointState(self.platform, 0)[0])

    def body_dynamics(self, body: int) -> Tuple[float, Tuple[float, float, float]]:
        """Mass and inertia from ``getDynamicsInfo``."""
        info = self._client.getDynamicsInfo(self.body, body - 1)
        return float(info[0]), tuple(float(v) for v in info[2])

    def contacts(self) -> List[Contact]:
        """``getContactPoints`` of the robot, nearest first as PyBullet orders them."""
        out = []
        for point in self._client.getContactPoints(bodyA=self.body):
            other, index = ('robot', point[4] + 1) if point[2] == self.body else \
                self._others.get(point[2], ('unknown', point[2]))
            out.append(Contact(point[3] + 1, other, index, tuple(point[6]), tuple(point[7]),
                               float(point[9])))
        return out

    @property
    def native(self) -> bullet_client.BulletClient:
        """The PyBullet client."""
        return self._client

    def close(self) -> None:
        """Disconnect from PyBullet."""
        if self._client is not None:
            try:
                self._client.disconnect()
            except pybullet.error:
                pass
            self._client = None
