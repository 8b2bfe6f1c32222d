"""One robot description (URDF) for the physics engines, ``/robot_description`` and TF. No ROS.

:func:`snake_description` and :func:`hexapod_description` build a :class:`RobotDescription`
from the simulator's own parameters (:class:`sim_bridge.plant.snake.SnakeParams`,
:class:`sim_bridge.plant.hexapod.HexapodParams`): the bodies, their masses, centres of mass and
inertias, the collision shapes, the joints with their axes and limits. The simulators load
its URDF with ``loadURDF``; the bridge publishes the same description, so the robot that is
simulated and the one that is displayed cannot drift apart.

Two spellings of one model (:meth:`RobotDescription.urdf`):

* ``target='ros'`` (``/robot_description``, robot_state_publisher, RViz, Foxglove): standard
  URDF only. A capsule, which urdfdom does not know, is written as a cylinder and two
  spheres; the fixed frames (the snake's ``head_camera``, the hexapod's feet) are there.
* ``target='bullet'`` (``loadURDF``, :mod:`.physics.bullet_urdf`): capsules as Bullet's
  ``<capsule>``, the collision shape the simulator has always used; no massless fixed frames,
  which would add PyBullet links and renumber the bodies; the joints ``continuous``, because
  Bullet turns a revolute joint's limits into a joint-limit constraint, and the modules' range
  has only ever limited the commands (:class:`.sea.SEAParams` ``joint_limit``), never the
  simulated joints. Visuals only when asked for (the GUI).

Frames follow REP 103/105: x forward, z up, ``base_link`` on the base body (the snake's head
module, the hexapod's chassis), one link frame per module at its joint.

Inertias are what Bullet computes from the collision shapes (the box around each body's
shapes, seen from its centre of mass; :func:`bullet_inertia`), so the file states the
inertia the simulation has always used, and PyBullet reads it from the file.
"""

from dataclasses import dataclass, field
import math
from typing import List, Optional, Sequence, Tuple
from xml.sax.saxutils import escape, quoteattr


Vector = Tuple[float, float, float]
SHAPE_KINDS = ('box', 'capsule', 'sphere')
TARGETS = ('ros', 'bullet')
#: Bullet's margin of shapes made by its URDF importer and by createCollisionShape [m].
BULLET_MARGIN = 0.001
#: Bullet's initial margin of convex shapes (a box's dimensions are stored without it) [m].
BULLET_CONVEX_MARGIN = 0.04
#: A capsule along x: URDF capsules and cylinders lie along z.
ALONG_X = (0.0, math.pi / 2, 0.0)

#: The topic-based ros2_control hardware plugin the ``<ros2_control>`` block names: Jazzy's
#: ``joint_state_topic_hardware_interface`` (ros-controls/topic_based_hardware_interfaces) from
#: 1.1.0 on, the first release that publishes every command interface.
TOPIC_BASED_PLUGIN = 'joint_state_topic_hardware_interface/JointStateTopicSystem'
#: The lowest release of that package the block is written for.
TOPIC_BASED_MIN_VERSION = '1.1.0'


@dataclass(frozen=True)
class Shape:
    """A collision (and visual) primitive in its link's frame.

    :param kind: 'box', 'capsule' or 'sphere'.
    :param size: box: full extents (x, y, z); capsule: (radius, length of the cylinder between
        the two half spheres), along the shape's z; sphere: (radius,) [m].
    :param xyz: origin in the link frame [m].
    :param rpy: orientation in the link frame (roll, pitch, yaw) [rad].
    """

    kind: str
    size: Tuple[float, ...]
    xyz: Vector = (0.0, 0.0, 0.0)
    rpy: Vector = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        """Check the kind and the number of sizes."""
        wanted = {'box': 3, 'capsule': 2, 'sphere': 1}
        if self.kind not in wanted:
            raise ValueError(f'Shape.kind must be one of {SHAPE_KINDS}, got {self.kind!r}')
        if len(self.size) != wanted[self.kind] or not all(v > 0.0 for v in self.size):
            raise ValueError(f'a {self.kind} needs {wanted[self.kind]} sizes > 0, '
                             f'got {self.size!r}')


@dataclass(frozen=True)
class Link:
    """A rigid body: mass, centre of mass and shapes.

    :param name: frame name.
    :param mass: [kg]; 0 for a massless frame.
    :param com: centre of mass in the link frame [m] (the inertial frame is not rotated).
    :param shapes: collision shapes, in Bullet's order (they are also the visuals).
    :param colour: RGBA of the visuals.
    """

    name: str
    mass: float = 0.0
    com: Vector = (0.0, 0.0, 0.0)
    shapes: Tuple[Shape, ...] = ()
    colour: Tuple[float, float, float, float] = (0.6, 0.6, 0.6, 1.0)

    @property
    def inertia(self) -> Vector:
        """Principal moments about the centre of mass (ixx, iyy, izz) [kg m²]."""
        return bullet_inertia(self.mass, self.com, self.shapes)


@dataclass(frozen=True)
class Joint:
    """A joint between two links.

    :param name: joint name (those of ``/joint_states`` for the moving ones).
    :param parent: parent link.
    :param child: child link.
    :param xyz: child frame origin in the parent frame at zero angle [m].
    :param rpy: child frame orientation in the parent frame at zero angle [rad].
    :param axis: rotation axis in the child frame (revolute joints).
    :param kind: 'revolute' or 'fixed'.
    :param limit: (lower, upper) [rad] of a revolute joint.
    :param effort: largest torque [N m] of a revolute joint.
    :param velocity: largest speed [rad/s] of a revolute joint.
    """

    name: str
    parent: str
    child: str
    xyz: Vector = (0.0, 0.0, 0.0)
    rpy: Vector = (0.0, 0.0, 0.0)
    axis: Vector = (0.0, 0.0, 1.0)
    kind: str = 'revolute'
    limit: Tuple[float, float] = (-math.pi / 2, math.pi / 2)
    effort: float = 7.0
    velocity: float = 3.46

    def __post_init__(self) -> None:
        """Check the kind."""
        if self.kind not in ('revolute', 'fixed'):
            raise ValueError(f"Joint.kind must be 'revolute' or 'fixed', got {self.kind!r}")


@dataclass(frozen=True)
class Ros2Control:
    """The ``<ros2_control>`` block: a topic-based system with position commands.

    Every revolute joint gets a ``position`` command interface and ``position``, ``velocity``
    and ``effort`` state interfaces; the plugin publishes commands as sensor_msgs/JointState
    on ``joint_commands_topic`` and reads the robot's on ``joint_states_topic``.

    :param plugin: the hardware plugin.
    :param joint_commands_topic: where the plugin publishes the commanded positions.
    :param joint_states_topic: where the plugin reads the joint states.
    :param trigger_joint_command_threshold: the plugin skips a command whose summed
        difference from the joint states is at most this [rad]; -1: never skip (a compliant
        robot is commanded every cycle, also when it stands where it is told).
    :param name: the system's name.
    """

    plugin: str = TOPIC_BASED_PLUGIN
    joint_commands_topic: str = '/robot_joint_commands'
    joint_states_topic: str = '/robot_joint_states'
    trigger_joint_command_threshold: float = -1.0
    name: str = 'shape_compliance_system'


@dataclass(frozen=True)
class RobotDescription:
    """A robot as links and joints, written as URDF by :meth:`urdf`.

    :param name: the robot's name.
    :param links: its links, the root (``base_link``) first, in Bullet's link order.
    :param joints: its joints; joint ``k`` of the moving ones is Bullet's joint ``k``.
    :param fixed_joints: massless frames on the links (ROS only).
    """

    name: str
    links: Tuple[Link, ...]
    joints: Tuple[Joint, ...]
    fixed_joints: Tuple[Joint, ...] = field(default=())

    def __post_init__(self) -> None:
        """Check that the joints form a tree over the links."""
        names = [link.name for link in self.links]
        if len(set(names)) != len(names):
            raise ValueError('link names must be distinct')
        known = set(names)
        children = set()
        for joint in self.joints + self.fixed_joints:
            if joint.parent not in known or joint.child in known and joint in self.fixed_joints:
                raise ValueError(f'joint {joint.name!r}: unknown parent or a frame that is a '
                                 f'link')
            if joint.child in children:
                raise ValueError(f'link {joint.child!r} has two parents')
            children.add(joint.child)
            known.add(joint.child)
        if names[0] in children or any(n not in children for n in names[1:]):
            raise ValueError('the first link must be the root and every other one a child')

    @property
    def joint_names(self) -> List[str]:
        """Names of the moving joints, in Bullet's (and ``/joint_states``') order."""
        return [joint.name for joint in self.joints]

    @property
    def link_names(self) -> List[str]:
        """Names of the bodies, base first (Bullet's link ``k`` is entry ``k + 1``)."""
        return [link.name for link in self.links]

    def link(self, name: str) -> Link:
        """The link called ``name``.

        :param name: a link name.
        :return: the link.
        :raises KeyError: if there is none.
        """
        for link in self.links:
            if link.name == name:
                return link
        raise KeyError(name)

    def urdf(self, target: str = 'ros', visuals: bool = True,
             ros2_control: Optional[Ros2Control] = None) -> str:
        """The URDF text.

        :param target: 'ros' (standard URDF, with the fixed frames) or 'bullet' (Bullet's
            capsules, without the massless frames).
        :param visuals: write visual elements (they never matter to the physics).
        :param ros2_control: add this ``<ros2_control>`` block.
        :return: the document.
        :raises ValueError: on an unknown target.
        """
        if target not in TARGETS:
            raise ValueError(f'target must be one of {TARGETS}, got {target!r}')
        out = ['<?xml version="1.0"?>',
               '<!-- Generated by sim_bridge.plant.description from the simulator\'s '
               'parameters. -->',
               f'<robot name={quoteattr(self.name)}>']
        for link in self.links:
            out.extend(_link_xml(link, target, visuals))
        for joint in self.joints:
            out.extend(_joint_xml(joint, target))
        if target == 'ros':
            for joint in self.fixed_joints:
                out.append(f'  <link name={quoteattr(joint.child)}/>')
                out.extend(_joint_xml(joint))
        if ros2_control is not None:
            out.extend(_ros2_control_xml(ros2_control, self.joints))
        out.append('</robot>')
        return '\n'.join(out) + '\n'


def _num(value: float) -> str:
    # repr round-trips a double exactly, so Bullet reads the very numbers the model holds.
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f'not a finite number: {value!r}')
    return repr(value + 0.0)


def _vec(values: Sequence[float]) -> str:
    return ' '.join(_num(v) for v in values)


def _origin(xyz: Sequence[float], rpy: Sequence[float]) -> str:
    return f'<origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>'


def _geometry_xml(shape: Shape, target: str) -> List[Tuple[str, Vector]]:
    # (geometry element, origin offset along the shape's z) per primitive.
    if shape.kind == 'box':
        return [(f'<box size="{_vec(shape.size)}"/>', 0.0)]
    if shape.kind == 'sphere':
        return [(f'<sphere radius="{_num(shape.size[0])}"/>', 0.0)]
    radius, length = shape.size
    if target == 'bullet':
        return [(f'<capsule radius="{_num(radius)}" length="{_num(length)}"/>', 0.0)]
    sphere = f'<sphere radius="{_num(radius)}"/>'
    return [(f'<cylinder radius="{_num(radius)}" length="{_num(length)}"/>', 0.0),
            (sphere, length / 2), (sphere, -length / 2)]


def _shape_elements(tag: str, shape: Shape, target: str, extra: str = '') -> List[str]:
    out = []
    rot = rotation_matrix(shape.rpy)
    for geometry, along in _geometry_xml(shape, target):
        xyz = tuple(shape.xyz[i] + rot[i][2] * along for i in range(3)) if along else shape.xyz
        out += [f'    <{tag}>', f'      {_origin(xyz, shape.rpy)}',
                f'      <geometry>{geometry}</geometry>']
        if extra:
            out.append(f'      {extra}')
        out.append(f'    </{tag}>')
    return out


def _link_xml(link: Link, target: str, visuals: bool) -> List[str]:
    out = [f'  <link name={quoteattr(link.name)}>']
    if link.mass > 0.0:
        ixx, iyy, izz = link.inertia
        out += ['    <inertial>', f'      {_origin(link.com, (0.0, 0.0, 0.0))}',
                f'      <mass value="{_num(link.mass)}"/>',
                f'      <inertia ixx="{_num(ixx)}" ixy="0.0" ixz="0.0" iyy="{_num(iyy)}" '
                f'iyz="0.0" izz="{_num(izz)}"/>', '    </inertial>']
    if visuals:
        colour = f'<material name={quoteattr(link.name + "_colour")}>' \
                 f'<color rgba="{_vec(link.colour)}"/></material>'
        for shape in link.shapes:
            out += _shape_elements('visual', shape, target, colour)
    for shape in link.shapes:
        out += _shape_elements('collision', shape, target)
    out.append('  </link>')
    return out


def _joint_xml(joint: Joint, target: str = 'ros') -> List[str]:
    kind = 'continuous' if target == 'bullet' and joint.kind == 'revolute' else joint.kind
    out = [f'  <joint name={quoteattr(joint.name)} type="{kind}">',
           f'    <parent link={quoteattr(joint.parent)}/>',
           f'    <child link={quoteattr(joint.child)}/>',
           f'    {_origin(joint.xyz, joint.rpy)}']
    if joint.kind == 'revolute':
        out += [f'    <axis xyz="{_vec(joint.axis)}"/>',
                f'    <limit lower="{_num(joint.limit[0])}" upper="{_num(joint.limit[1])}" '
                f'effort="{_num(joint.effort)}" velocity="{_num(joint.velocity)}"/>']
    out.append('  </joint>')
    return out


def _ros2_control_xml(block: Ros2Control, joints: Sequence[Joint]) -> List[str]:
    def param(name: str, value: str, indent: str) -> str:
        return f'{indent}<param name="{name}">{escape(value)}</param>'

    out = [f'  <ros2_control name={quoteattr(block.name)} type="system">', '    <hardware>',
           f'      <plugin>{escape(block.plugin)}</plugin>',
           param('joint_commands_topic', block.joint_commands_topic, '      '),
           param('joint_states_topic', block.joint_states_topic, '      '),
           param('trigger_joint_command_threshold',
                 _num(block.trigger_joint_command_threshold), '      '),
           '    </hardware>']
    for joint in joints:
        out += [f'    <joint name={quoteattr(joint.name)}>',
                '      <command_interface name="position">',
                param('min', _num(joint.limit[0]), '        '),
                param('max', _num(joint.limit[1]), '        '),
                '      </command_interface>',
                '      <state_interface name="position"/>',
                '      <state_interface name="velocity"/>',
                '      <state_interface name="effort"/>',
                '    </joint>']
    out.append('  </ros2_control>')
    return out


# ----------------------------------------------------------------------------- Bullet's inertia
def quaternion_from_rpy(rpy: Sequence[float]) -> Tuple[float, float, float, float]:
    """The quaternion (x, y, z, w) of a URDF ``rpy``, computed as Bullet's URDF parser does.

    :param rpy: (roll, pitch, yaw) [rad].
    :return: the unit quaternion.
    """
    phi, the, psi = (float(v) / 2.0 for v in rpy)
    sp, cp, st, ct, ss, cs = (math.sin(phi), math.cos(phi), math.sin(the), math.cos(the),
                              math.sin(psi), math.cos(psi))
    q = (sp * ct * cs - cp * st * ss, cp * st * cs + sp * ct * ss,
         cp * ct * ss - sp * st * cs, cp * ct * cs + sp * st * ss)
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return tuple(v / norm for v in q)


def rpy_from_quaternion(quat: Sequence[float]) -> Vector:
    """Roll, pitch and yaw of a quaternion (x, y, z, w), as PyBullet's getEulerFromQuaternion.

    :param quat: a unit quaternion.
    :return: (roll, pitch, yaw) [rad].
    """
    x, y, z, w = (float(v) for v in quat)
    sarg = -2.0 * (x * z - w * y)
    # At pitch ±pi/2 only roll + yaw is defined: roll is taken as 0.
    if sarg <= -0.99999:
        return (0.0, -0.5 * math.pi, 2.0 * math.atan2(x, -y))
    if sarg >= 0.99999:
        return (0.0, 0.5 * math.pi, 2.0 * math.atan2(-x, y))
    return (math.atan2(2.0 * (y * z + w * x), w * w - x * x - y * y + z * z), math.asin(sarg),
            math.atan2(2.0 * (x * y + w * z), w * w + x * x - y * y - z * z))


def rotation_matrix(rpy: Sequence[float]) -> List[List[float]]:
    """The rotation matrix of a URDF ``rpy``, as Bullet computes it (``btMatrix3x3``).

    :param rpy: (roll, pitch, yaw) [rad].
    :return: rows of the 3 x 3 matrix.
    """
    # btMatrix3x3::setRotation, operation for operation.
    x, y, z, w = quaternion_from_rpy(rpy)
    s = 2.0 / (x * x + y * y + z * z + w * w)
    xs, ys, zs = x * s, y * s, z * s
    wx, wy, wz = w * xs, w * ys, w * zs
    xx, xy, xz = x * xs, x * ys, x * zs
    yy, yz, zz = y * ys, y * zs, z * zs
    return [[1.0 - (yy + zz), xy - wz, xz + wy],
            [xy + wz, 1.0 - (xx + zz), yz - wx],
            [xz - wy, yz + wx, 1.0 - (xx + yy)]]


def _box_half_extents(size: Sequence[float]) -> List[float]:
    # btBoxShape keeps its extents less the margin: made with the convex default, then
    # given Bullet's 0.001.
    return [((v / 2 - BULLET_CONVEX_MARGIN) + BULLET_CONVEX_MARGIN - BULLET_MARGIN)
            + BULLET_MARGIN for v in size]


def _shape_aabb(shape: Shape, origin: Sequence[float]) -> Tuple[List[float], List[float]]:
    if shape.kind == 'sphere':
        half = [shape.size[0]] * 3
        return [origin[i] - half[i] for i in range(3)], [origin[i] + half[i] for i in range(3)]
    if shape.kind == 'capsule':
        radius, length = shape.size
        half = [radius, radius, radius + 0.5 * length]
    else:
        half = _box_half_extents(shape.size)
    rot = rotation_matrix(shape.rpy)
    extent = [half[0] * abs(rot[i][0]) + half[1] * abs(rot[i][1]) + half[2] * abs(rot[i][2])
              for i in range(3)]
    return [origin[i] - extent[i] for i in range(3)], [origin[i] + extent[i] for i in range(3)]


def bullet_inertia(mass: float, com: Sequence[float], shapes: Sequence[Shape]) -> Vector:
    """The principal moments Bullet gives a body of ``mass`` with these collision shapes.

    Bullet takes the inertia of the box that bounds the shapes, seen from the centre of mass
    (``btCompoundShape::calculateLocalInertia``), or a lone box's own when it sits on the
    centre of mass unrotated. The arithmetic is Bullet's, step for step, so the numbers are
    the ones it computes itself.

    :param mass: [kg].
    :param com: centre of mass in the link frame [m].
    :param shapes: the collision shapes.
    :return: (ixx, iyy, izz) [kg m²]; zeros for a massless or shapeless body.
    :raises ValueError: for a lone capsule or sphere on the centre of mass (not modelled).
    """
    if not mass > 0.0 or not shapes:
        return (0.0, 0.0, 0.0)
    offsets = [[s.xyz[i] + -float(com[i]) for i in range(3)] for s in shapes]
    if len(shapes) == 1 and offsets[0] == [0.0, 0.0, 0.0] and shapes[0].rpy == (0, 0, 0):
        if shapes[0].kind != 'box':
            raise ValueError('a lone capsule or sphere on the centre of mass is not modelled')
        lo = [-v for v in _box_half_extents(shapes[0].size)]
        hi = [-v for v in lo]
    else:
        lo, hi = [math.inf] * 3, [-math.inf] * 3
        for shape, origin in zip(shapes, offsets):
            a, b = _shape_aabb(shape, origin)
            lo = [min(lo[i], a[i]) for i in range(3)]
            hi = [max(hi[i], b[i]) for i in range(3)]
        half = [0.5 * (hi[i] - lo[i]) for i in range(3)]
        centre = [0.5 * (hi[i] + lo[i]) for i in range(3)]
        lo = [centre[i] - half[i] for i in range(3)]
        hi = [centre[i] + half[i] for i in range(3)]
    lx, ly, lz = (2.0 * ((hi[i] - lo[i]) * 0.5) for i in range(3))
    return (mass / 12.0 * (ly * ly + lz * lz), mass / 12.0 * (lx * lx + lz * lz),
            mass / 12.0 * (lx * lx + ly * ly))
