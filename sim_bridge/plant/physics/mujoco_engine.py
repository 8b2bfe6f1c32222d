"""The MuJoCo engine: the same description, terrain and SEA torques on MuJoCo's contacts.

The model is written as MJCF from the world that was added and the robot's
:class:`sim_bridge.plant.description.RobotDescription` (the same links, masses, centres of mass,
inertias, shapes and joints that the URDF gives PyBullet; capsules are MuJoCo's own) and
compiled when the robot is loaded. The base is a free joint (or welded), every other joint
a hinge without limit, damping or armature, driven through ``qfrc_applied``; pushes go to
``xfrc_applied``. The integrator is semi-implicit Euler, as Bullet's.

Where MuJoCo differs from Bullet by design (docs/simulator.md, Two engines):

* contacts are soft (MuJoCo's default ``solref``/``solimp``) and solved with its Newton
  solver on a pyramidal friction cone (``solver_iterations`` its iterations), then its
  no-slip solver (:data:`NOSLIP_ITERATIONS`), so that static friction holds; Bullet's are
  hard constraints of its sequential-impulse solver;
* MuJoCo takes the larger friction of two surfaces where Bullet multiplies them; the robot's
  geoms are given priority so the robot's coefficient wins against a world surface of 1, and a
  world surface of another coefficient gets the product when the robot has one coefficient
  (the snake); anisotropic friction and a non-unit surface under a robot of several
  coefficients are not modelled (a ValueError);
* the platform is a mocap body: it moves, but contacts see it at rest;
* no link damping (Bullet's multibodies damp every link's velocity by 0.04 /s).
"""

from typing import List, Sequence, Tuple

import mujoco
import numpy as np

from . import Contact, PhysicsEngine, RobotContact
from ..description import quaternion_from_rpy
from ..terrain import Box

# contype/conaffinity: the world touches the robot, never itself (the platform sinks into the
# ground freely); the robot touches itself only with self-collision.
WORLD_BITS = (1, 2)
ROBOT_BITS = (2, 1)
ROBOT_SELF_BITS = (3, 3)
# MuJoCo's soft friction lets a contact under a steady tangential load creep (the standing
# hexapod's feet spread 4 cm in 4 s and its body sank 3 cm); its no-slip solver, run after
# the main one, removes the creep (docs/simulator.md, Two engines).
NOSLIP_ITERATIONS = 10


def _num(value: float) -> str:
    return repr(float(value) + 0.0)


def _vec(values: Sequence[float]) -> str:
    return ' '.join(_num(v) for v in values)


def _wxyz(xyzw: Sequence[float]) -> str:
    return _vec((xyzw[3], xyzw[0], xyzw[1], xyzw[2]))


def _geom(kind: str, size: Sequence[float], pos: Sequence[float], quat: str = '',
          extra: str = '') -> str:
    orient = f' quat="{quat}"' if quat else ''
    return f'<geom type="{kind}" size="{_vec(size)}" pos="{_vec(pos)}"{orient}{extra}/>'


def _shape_geom(shape, extra: str) -> str:
    if shape.kind == 'box':
        size = [v / 2 for v in shape.size]
    elif shape.kind == 'capsule':
        size = [shape.size[0], shape.size[1] / 2]
    else:
        size = [shape.size[0]]
    return _geom(shape.kind, size, shape.xyz, _wxyz(quaternion_from_rpy(shape.rpy)), extra)


class MujocoEngine(PhysicsEngine):
    """A MuJoCo model and its data, rebuilt at every :meth:`reset`."""

    name = 'mujoco'

    def __init__(self) -> None:
        self.model = None
        self.data = None
        self._options = (0.001, 9.81, 50)
        # (kind, index, geom element, friction) of every static item, in the order added.
        self._world: List[Tuple[str, int, str, float]] = []
        self._platform = None
        # The robot's bodies (MuJoCo ids, base first), its joints' qpos and qvel slices, and
        # who owns each geom (for the contact reports); set when the robot is loaded.
        self._bodies = np.zeros(0, dtype=int)
        self._q = self._qd = slice(0, 0)
        self._geom_owner: dict = {}
        # Whether xpos and xipos belong to the current qpos (mj_step leaves them one behind).
        self._fresh = False

    # ------------------------------------------------------------------------- building
    def reset(self, dt: float, gravity: float, solver_iterations: int) -> None:
        """Forget the world; see :meth:`PhysicsEngine.reset`."""
        self.model = self.data = None
        self._options = (dt, gravity, solver_iterations)
        self._world = []
        self._platform = None

    def _add(self, kind: str, index: int, geom: str, friction: float) -> None:
        self._world.append((kind, index, geom, float(friction)))

    def add_ground(self, friction: float = 1.0) -> None:
        """The ground plane; see :meth:`PhysicsEngine.add_ground`."""
        self._add('ground', 0, _geom('plane', (0.0, 0.0, 1.0), (0.0, 0.0, 0.0)), friction)

    def add_pegs(self, pegs: Sequence, friction: float = 1.0) -> None:
        """Static cylinders; see :meth:`PhysicsEngine.add_pegs`."""
        for i, peg in enumerate(pegs):
            self._add('peg', i, _geom('cylinder', (peg.radius, peg.height / 2),
                                      (peg.x, peg.y, peg.height / 2)), friction)

    def add_obstacles(self, obstacles: Sequence) -> None:
        """Static boxes and spheres; see :meth:`PhysicsEngine.add_obstacles`."""
        for i, obs in enumerate(obstacles):
            if isinstance(obs, Box):
                geom = _geom('box', [v / 2 for v in obs.size], obs.position,
                             _wxyz(quaternion_from_rpy(obs.rpy)))
            else:
                geom = _geom('sphere', (obs.radius,), obs.position)
            self._add('obstacle', i, geom, obs.friction)

    def add_platform(self, platform) -> None:
        """A mocap body carrying the box, its frame at the top surface."""
        self._platform = platform

    def load_robot(self, description, base_position: Sequence[float],
                   base_orientation: Sequence[float], contact: RobotContact,
                   fixed_base: bool = False, self_collision: bool = False,
                   visual: bool = False) -> None:
        """Write the MJCF, compile it and start the data at rest."""
        if contact.anisotropy is not None and \
                any(tuple(a) != (1.0, 1.0, 1.0) for a in contact.anisotropy):
            raise ValueError('the mujoco engine does not model anisotropic friction; use '
                             'engine pybullet or an isotropic friction_mode')
        xml = self._mjcf(description, base_position, base_orientation, contact, fixed_base,
                         self_collision)
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._bodies = np.array([m.body(link.name).id for link in description.links])
        joints = [m.joint(j.name).id for j in description.joints]
        qadr, dadr = m.jnt_qposadr[joints], m.jnt_dofadr[joints]
        n = len(joints)
        if list(qadr) != list(range(qadr[0], qadr[0] + n)) or \
                list(dadr) != list(range(dadr[0], dadr[0] + n)):
            raise RuntimeError('MuJoCo ordered the joints unlike the description')
        self._q = slice(int(qadr[0]), int(qadr[0]) + n)
        self._qd = slice(int(dadr[0]), int(dadr[0]) + n)
        self._geom_owner = {}
        for g in range(m.ngeom):
            body = int(m.geom_bodyid[g])
            hits = np.flatnonzero(self._bodies == body)
            if hits.size:
                self._geom_owner[g] = ('robot', int(hits[0]))
        for i, (kind, index, _, _) in enumerate(self._world):
            self._geom_owner[m.geom(f'world_{i}').id] = (kind, index)
        if self._platform is not None:
            self._geom_owner[m.body('platform').geomadr[0]] = ('platform', 0)
        mujoco.mj_kinematics(m, self.data)
        self._fresh = True

    def _mjcf(self, description, base_position, base_orientation, contact: RobotContact,
              fixed_base: bool, self_collision: bool) -> str:
        dt, gravity, iterations = self._options
        friction = [float(v) for v in contact.friction]
        uniform = all(v == friction[0] for v in friction)

        def world_extra(surface: float) -> str:
            # The robot's geoms have priority 1: against a surface of 1 their own coefficient
            # is the product; another surface takes the product itself, over priority 2.
            bits = f' contype="{WORLD_BITS[0]}" conaffinity="{WORLD_BITS[1]}"'
            if surface == 1.0:
                return bits + ' friction="1 0 0"'
            if not uniform:
                raise ValueError('the mujoco engine multiplies a surface friction other than 1 '
                                 'only with a robot of one friction coefficient')
            return bits + f' priority="2" friction="{_num(surface * friction[0])} 0 0"'

        world = []
        for i, (_, _, geom, surface) in enumerate(self._world):
            world.append(geom[:-2] + f' name="world_{i}"' + world_extra(surface) + '/>')
        plat = self._platform
        if plat is not None:
            box = _geom('box', (plat.size[0] / 2, plat.size[1] / 2, plat.thickness / 2),
                        (0.0, 0.0, -plat.thickness / 2), extra=world_extra(plat.friction))
            world.append(f'<body name="platform" mocap="true" '
                         f'pos="{_vec((plat.center[0], plat.center[1], plat.initial_height))}">'
                         f'{box}</body>')
        bits = ROBOT_SELF_BITS if self_collision else ROBOT_BITS
        children = {}
        for joint in description.joints:
            children.setdefault(joint.parent, []).append(joint)
        index = {link.name: b for b, link in enumerate(description.links)}

        def body_xml(link, pos, quat, joint) -> str:
            b = index[link.name]
            extra = (f' contype="{bits[0]}" conaffinity="{bits[1]}" priority="1" '
                     f'friction="{_num(friction[b])} 0 0"')
            parts = [f'<body name="{link.name}" pos="{_vec(pos)}" quat="{quat}">']
            if joint is None:
                if not fixed_base:
                    parts.append('<freejoint name="base_free"/>')
            else:
                parts.append(f'<joint name="{joint.name}" type="hinge" '
                             f'axis="{_vec(joint.axis)}"/>')
            parts.append(f'<inertial pos="{_vec(link.com)}" mass="{_num(link.mass)}" '
                         f'diaginertia="{_vec(link.inertia)}"/>')
            parts += [_shape_geom(shape, extra) for shape in link.shapes]
            for child in children.get(link.name, []):
                parts.append(body_xml(description.link(child.child), child.xyz,
                                      _wxyz(quaternion_from_rpy(child.rpy)), child))
            parts.append('</body>')
            return ''.join(parts)

        robot = body_xml(description.links[0], base_position, _wxyz(base_orientation), None)
        return (f'<mujoco model="{description.name}">'
                '<compiler angle="radian"/>'
                f'<option timestep="{_num(dt)}" gravity="0 0 {_num(-gravity)}" '
                f'iterations="{int(iterations)}" integrator="Euler" cone="pyramidal" '
                f'noslip_iterations="{NOSLIP_ITERATIONS}"/>'
                '<default><geom condim="3"/></default>'
                f'<worldbody>{"".join(world)}{robot}</worldbody></mujoco>')

    def set_joint_states(self, q: Sequence[float], qd: Sequence[float]) -> None:
        """Set qpos and qvel of the joints; see :meth:`PhysicsEngine.set_joint_states`."""
        self.data.qpos[self._q] = q
        self.data.qvel[self._qd] = qd
        mujoco.mj_kinematics(self.model, self.data)
        self._fresh = True

    # ------------------------------------------------------------------------- stepping
    def set_joint_torques(self, tau: np.ndarray) -> None:
        """``qfrc_applied`` of the joints for the next step."""
        self.data.qfrc_applied[self._qd] = tau

    def _kinematics(self) -> None:
        if not self._fresh:
            mujoco.mj_kinematics(self.model, self.data)
            self._fresh = True

    def apply_force(self, link: int, force: Sequence[float], position: Sequence[float]
                    ) -> None:
        """``xfrc_applied``: the force at the centre of mass and its moment about it."""
        self._kinematics()
        b = self._bodies[link + 1]
        fx, fy, fz = (float(v) for v in force)
        com = self.data.xipos[b]
        rx, ry, rz = (float(position[i]) - float(com[i]) for i in range(3))
        # Plain floats: numpy's cross of two 3-vectors costs more than the physics step.
        self.data.xfrc_applied[b] += (fx, fy, fz, ry * fz - rz * fy, rz * fx - rx * fz,
                                      rx * fy - ry * fx)

    def set_platform(self, top: float, velocity: float) -> None:
        """Move the mocap platform's top to ``top`` (contacts see it at rest)."""
        self.data.mocap_pos[0, 2] = top

    def step(self) -> None:
        """``mj_step``; the pushes are cleared after it, as Bullet's are."""
        mujoco.mj_step(self.model, self.data)
        self.data.xfrc_applied[:] = 0.0
        self._fresh = False

    # ------------------------------------------------------------------------- reading
    def joint_states(self) -> Tuple[np.ndarray, np.ndarray]:
        """Joint angles and velocities; see :meth:`PhysicsEngine.joint_states`."""
        return self.data.qpos[self._q].copy(), self.data.qvel[self._qd].copy()

    def _poses(self, bodies: np.ndarray, frame: bool) -> Tuple[np.ndarray, np.ndarray]:
        self._kinematics()
        d = self.data
        pos = (d.xpos if frame else d.xipos)[bodies]
        # The inertial frames are not rotated against the link frames (diagonal inertias).
        wxyz = d.xquat[bodies]
        return pos.copy(), np.concatenate([wxyz[:, 1:], wxyz[:, :1]], axis=1)

    def base_pose(self) -> Tuple[Sequence[float], Sequence[float]]:
        """The base's centre of mass and orientation."""
        pos, quat = self._poses(self._bodies[:1], False)
        return pos[0], quat[0]

    def link_com_poses(self, links: Sequence[int]) -> Tuple[np.ndarray, np.ndarray]:
        """Centres of mass of links; see :meth:`PhysicsEngine.link_com_poses`."""
        return self._poses(self._bodies[np.asarray(links, dtype=int) + 1], False)

    def link_frame_poses(self, links: Sequence[int]) -> Tuple[np.ndarray, np.ndarray]:
        """Link frames; see :meth:`PhysicsEngine.link_frame_poses`."""
        return self._poses(self._bodies[np.asarray(links, dtype=int) + 1], True)

    def platform_height(self) -> float:
        """The mocap platform's top [m]."""
        return float(self.data.mocap_pos[0, 2])

    def body_dynamics(self, body: int) -> Tuple[float, Tuple[float, float, float]]:
        """Mass and inertia of the compiled model."""
        b = self._bodies[body]
        return float(self.model.body_mass[b]), tuple(float(v) for v in self.model.body_inertia[b])

    def contacts(self) -> List[Contact]:
        """``data.contact`` of the last step with ``mj_contactForce``'s normal force."""
        out = []
        wrench = np.zeros(6)
        for i in range(self.data.ncon):
            con = self.data.contact[i]
            one = self._geom_owner.get(int(con.geom1), ('unknown', int(con.geom1)))
            two = self._geom_owner.get(int(con.geom2), ('unknown', int(con.geom2)))
            normal = np.array(con.frame[:3])      # from geom1 toward geom2
            if one[0] == 'robot' and two[0] != 'robot':
                one, two, normal = two, one, -normal
            if two[0] != 'robot':
                continue
            mujoco.mj_contactForce(self.model, self.data, i, wrench)
            out.append(Contact(two[1], one[0], one[1], tuple(float(v) for v in con.pos),
                               tuple(float(v) for v in normal), float(wrench[0])))
        return out

    @property
    def native(self) -> Tuple[object, object]:
        """``(model, data)``."""
        return self.model, self.data

    def close(self) -> None:
        """Drop the model and data."""
        self.model = self.data = None
