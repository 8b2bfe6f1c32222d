"""Forward kinematics of a URDF tree, as robot_state_publisher does it. No ROS here.

For the PyPI venv, where robot_state_publisher does not exist: the bridge publishes the link
transforms itself from the joint states (:class:`TreeKinematics`), parent to child per joint,
the fixed joints once (``/tf_static``), the moving ones every joint state (``/tf``).
"""

from dataclasses import dataclass, field, replace
import math
from typing import List, Mapping, Sequence, Tuple
import xml.etree.ElementTree as ET

import numpy as np

Quaternion = Tuple[float, float, float, float]
MOVING = ('revolute', 'continuous', 'prismatic')


def quaternion_from_rpy(rpy: Sequence[float]) -> np.ndarray:
    """Unit quaternion (x, y, z, w) of URDF roll-pitch-yaw (fixed axes x, y, z).

    :param rpy: (roll, pitch, yaw) [rad].
    :return: array (4,).
    """
    r, p, y = (float(v) / 2.0 for v in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), \
        math.cos(y), math.sin(y)
    return np.array([sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy])


def quaternion_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product ``a * b`` of quaternions (x, y, z, w).

    :param a: (4,).
    :param b: (4,).
    :return: (4,).
    """
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz])


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Vector ``v`` rotated by the unit quaternion ``q`` (x, y, z, w).

    :param q: (4,).
    :param v: (3,).
    :return: (3,).
    """
    u, w = np.asarray(q[:3], dtype=float), float(q[3])
    t = 2.0 * np.cross(u, v)
    return np.asarray(v, dtype=float) + w * t + np.cross(u, t)


@dataclass(frozen=True)
class Transform:
    """A parent-to-child transform.

    :param parent: parent frame.
    :param child: child frame.
    :param translation: child origin in the parent frame [m], (3,).
    :param rotation: child orientation in the parent frame (x, y, z, w), (4,).
    """

    parent: str
    child: str
    translation: Tuple[float, float, float]
    rotation: Quaternion


@dataclass(frozen=True)
class _Joint:
    name: str
    kind: str
    parent: str
    child: str
    xyz: np.ndarray
    rpy_q: np.ndarray
    axis: np.ndarray
    # The same vectors as tuples of floats, for the per-joint-state path.
    xyz_t: Tuple[float, ...] = field(init=False)
    rpy_t: Tuple[float, ...] = field(init=False)
    axis_t: Tuple[float, ...] = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, 'xyz_t', tuple(float(v) for v in self.xyz))
        q = self.rpy_q / np.linalg.norm(self.rpy_q)
        object.__setattr__(self, 'rpy_t', tuple(float(v) for v in q))
        object.__setattr__(self, 'axis_t', tuple(float(v) for v in self.axis))


class TreeKinematics:
    """The joints of a URDF, and the transforms they give for joint positions.

    :param urdf: the URDF text.
    :raises ValueError: on a document that is not a URDF robot, or an unsupported joint.
    """

    def __init__(self, urdf: str) -> None:
        try:
            root = ET.fromstring(urdf)
        except ET.ParseError as exc:
            raise ValueError(f'not a URDF document: {exc}') from exc
        if root.tag != 'robot':
            raise ValueError(f'not a URDF robot: root element <{root.tag}>')
        self.joints: List[_Joint] = []
        for element in root.findall('joint'):
            kind = element.get('type', '')
            if kind not in MOVING + ('fixed',):
                raise ValueError(f'joint {element.get("name")!r}: type {kind!r} not supported')
            origin = element.find('origin')
            xyz = _floats(origin.get('xyz') if origin is not None else None)
            rpy = _floats(origin.get('rpy') if origin is not None else None)
            axis_el = element.find('axis')
            axis = _floats(axis_el.get('xyz') if axis_el is not None else '1 0 0')
            norm = np.linalg.norm(axis)
            self.joints.append(_Joint(element.get('name', ''), kind,
                                      element.find('parent').get('link'),
                                      element.find('child').get('link'), xyz,
                                      quaternion_from_rpy(rpy), axis / norm if norm else axis))
        children = {j.child for j in self.joints}
        links = [el.get('name') for el in root.findall('link')]
        roots = [name for name in links if name not in children]
        if len(roots) != 1:
            raise ValueError(f'a URDF tree has one root link, this one has {roots}')
        self.root = roots[0]

    @property
    def moving_joint_names(self) -> List[str]:
        """Names of the joints that move (revolute, continuous, prismatic)."""
        return [j.name for j in self.joints if j.kind in MOVING]

    def fixed_transforms(self) -> List[Transform]:
        """The transforms of the fixed joints (``/tf_static``)."""
        return [_transform(j, j.xyz, j.rpy_q) for j in self.joints if j.kind == 'fixed']

    def moving_transforms(self, positions: Mapping[str, float]) -> List[Transform]:
        """The transforms of the moving joints at these positions (``/tf``).

        :param positions: joint position by name [rad or m]; a joint not named is skipped,
            as robot_state_publisher skips it.
        :return: the transforms, in the URDF's joint order.
        """
        # Plain floats: numpy costs more than it saves on 3- and 4-vectors, every joint state.
        out = []
        for j in self.joints:
            if j.kind not in MOVING or j.name not in positions:
                continue
            q = float(positions[j.name])
            if j.kind == 'prismatic':
                out.append(_transform(j, j.xyz + rotate(j.rpy_q, j.axis * q), j.rpy_q))
                continue
            s, c = math.sin(q / 2.0), math.cos(q / 2.0)
            ax, ay, az = j.axis_t
            bx, by, bz, bw = ax * s, ay * s, az * s, c
            x, y, z, w = j.rpy_t
            out.append(Transform(j.parent, j.child, j.xyz_t,
                                 (w * bx + x * bw + y * bz - z * by,
                                  w * by - x * bz + y * bw + z * bx,
                                  w * bz + x * by - y * bx + z * bw,
                                  w * bw - x * bx - y * by - z * bz)))
        return out


def _floats(text) -> np.ndarray:
    if text is None:
        return np.zeros(3)
    values = np.array([float(v) for v in text.split()])
    if values.shape != (3,) or not np.all(np.isfinite(values)):
        raise ValueError(f'expected three finite numbers, got {text!r}')
    return values


def _transform(joint: _Joint, xyz: np.ndarray, q: np.ndarray) -> Transform:
    q = q / np.linalg.norm(q)
    return Transform(joint.parent, joint.child, tuple(float(v) for v in xyz),
                     tuple(float(v) for v in q))


def link_frame_pose(com_position: Sequence[float], com_orientation: Sequence[float],
                    inertial_offset: Sequence[float]) -> Tuple[np.ndarray, np.ndarray]:
    """A link frame's world pose from its centre of mass pose (what PyBullet reports).

    :param com_position: world position of the centre of mass [m].
    :param com_orientation: world orientation (x, y, z, w) (the inertial frame is unrotated).
    :param inertial_offset: the centre of mass in the link frame [m] (URDF inertial origin).
    :return: position (3,) and orientation (4,) of the link frame.
    """
    q = np.asarray(com_orientation, dtype=float)
    return np.asarray(com_position, dtype=float) - rotate(q, np.asarray(inertial_offset)), q


class RobotFrames:
    """What the bridge says on ``/tf`` and ``/tf_static`` for one robot.

    ``world_frame`` -> the root link from the simulator's ground truth (the base's centre of
    mass pose and the root's inertial offset), and, with ``link_transforms``, every joint's
    parent -> child transform as robot_state_publisher would publish it.

    :param urdf: the robot's URDF (the ``ros`` spelling, as published).
    :param root_com_offset: the root link's centre of mass in its frame [m].
    :param world_frame: the fixed frame.
    :param link_transforms: also give the joints' transforms.
    :param frame_prefix: put before every frame of the robot (not the world frame), as
        robot_state_publisher's ``frame_prefix`` does, so that robots share one TF tree.
    """

    def __init__(self, urdf: str, root_com_offset: Sequence[float], world_frame: str = 'world',
                 link_transforms: bool = True, frame_prefix: str = '') -> None:
        self.tree = TreeKinematics(urdf)
        self.world_frame = world_frame
        self.link_transforms = link_transforms
        self.frame_prefix = frame_prefix
        self._offset = np.asarray(root_com_offset, dtype=float)

    def _prefixed(self, transforms: List[Transform]) -> List[Transform]:
        if not self.frame_prefix:
            return transforms
        return [replace(t, child=self.frame_prefix + t.child,
                        parent=t.parent if t.parent == self.world_frame
                        else self.frame_prefix + t.parent) for t in transforms]

    def static(self) -> List[Transform]:
        """The fixed joints' transforms (empty without ``link_transforms``)."""
        return self._prefixed(self.tree.fixed_transforms()) if self.link_transforms else []

    def moving(self, root_com_position: Sequence[float], root_com_orientation: Sequence[float],
               positions: Mapping[str, float]) -> List[Transform]:
        """World -> root and, with ``link_transforms``, the moving joints' transforms.

        :param root_com_position: the base body's centre of mass in the world [m].
        :param root_com_orientation: its orientation (x, y, z, w).
        :param positions: joint positions by name.
        :return: the transforms.
        """
        pos, orn = link_frame_pose(root_com_position, root_com_orientation, self._offset)
        out = [Transform(self.world_frame, self.tree.root, tuple(float(v) for v in pos),
                         tuple(float(v) for v in orn))]
        if self.link_transforms:
            out += self.tree.moving_transforms(positions)
        return self._prefixed(out)
