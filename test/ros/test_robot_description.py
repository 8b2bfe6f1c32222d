"""The one robot description: URDF from the simulator's parameters, loaded by PyBullet, on TF."""

import math
from pathlib import Path
import xml.etree.ElementTree as ET

from mcap.reader import make_reader
import numpy as np
import pytest

from sim_bridge.plant.description import Ros2Control
from sim_bridge.plant.hexapod import HexapodConfig, hexapod_description, HexapodSimulator
from sim_bridge.plant.kinematics import quaternion_multiply, RobotFrames, rotate, TreeKinematics
from sim_bridge.plant_config import robot_description_urdf
from sim_bridge.plant.simulator import SimConfig, SnakeSimulator
from sim_bridge.plant.snake import snake_description
from sim_bridge.write_urdf import INSTALLED, main as write_urdf

REPO = Path(__file__).resolve().parents[2]


def _compose(a, b):
    return a[0] + rotate(a[1], b[0]), quaternion_multiply(a[1], b[1])


def _world_links(frames: RobotFrames, sim):
    """Every frame's world pose from the published transforms (what a TF listener computes)."""
    com, orn = sim.base_pose()
    q, _, _ = sim.joint_state()
    poses = {}
    for t in frames.moving(com, orn, dict(zip(sim.joint_names, q))) + frames.static():
        parent = (np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0])) if t.parent == 'world' \
            else poses[t.parent]
        poses[t.child] = _compose(parent, (np.array(t.translation), np.array(t.rotation)))
    return poses


@pytest.mark.parametrize('robot', ['snake', 'hexapod'])
def test_tf_of_the_urdf_puts_every_link_where_pybullet_has_it(robot):
    if robot == 'snake':
        sim = SnakeSimulator(SimConfig())
        desc = snake_description()
    else:
        sim = HexapodSimulator(HexapodConfig())
        desc = hexapod_description()
    try:
        rng = np.random.default_rng(3)
        for j in range(sim.n_joints):
            sim.client.resetJointState(sim.engine.body, j, float(rng.uniform(-1.2, 1.2)))
        frames = RobotFrames(desc.urdf('ros'), desc.links[0].com)
        poses = _world_links(frames, sim)
        for k, link in enumerate(desc.links[1:]):
            state = sim.client.getLinkState(sim.engine.body, k, computeForwardKinematics=1)
            # PyBullet reports link states in single precision.
            assert np.allclose(poses[link.name][0], state[4], atol=1e-6), link.name
            assert abs(abs(np.dot(poses[link.name][1], state[5])) - 1.0) < 1e-6
        # The inertias PyBullet uses are the file's, and those it computes from the shapes.
        for k, link in enumerate(desc.links):
            info = sim.client.getDynamicsInfo(sim.engine.body, k - 1)
            assert info[0] == link.mass and tuple(info[2]) == link.inertia
            assert tuple(info[3]) == link.com
        names = [sim.client.getJointInfo(sim.engine.body, j)[1].decode()
                 for j in range(sim.n_joints)]
        assert names == sim.joint_names == desc.joint_names
    finally:
        sim.close()


def test_ros_urdf_is_standard_and_bullet_urdf_keeps_bullets_shapes():
    desc = snake_description()
    ros = ET.fromstring(desc.urdf('ros'))
    bullet = ET.fromstring(desc.urdf('bullet', visuals=False))
    tags = {el.tag for el in ros.iter('geometry') for el in el}
    assert tags <= {'box', 'cylinder', 'sphere', 'mesh'}
    assert {el.tag for g in bullet.iter('geometry') for el in g} == {'capsule'}
    assert [j.get('type') for j in ros.iter('joint')].count('revolute') == 18
    assert {j.get('type') for j in bullet.iter('joint')} == {'continuous'}
    assert ros.find('link').get('name') == 'base_link'
    assert 'head_camera' in [link.get('name') for link in ros.iter('link')]
    # The head module's capsule (module 1 and head cap, one body) as a cylinder and two caps.
    base = [c for c in ros.iter('link') if c.get('name') == 'base_link'][0]
    cylinder = base.find('collision/geometry/cylinder')
    length = float(cylinder.get('length')) + 2 * float(cylinder.get('radius'))
    assert math.isclose(length, 0.0639 + 0.076)
    limit = ros.find('joint/limit')
    assert float(limit.get('upper')) == pytest.approx(math.pi / 2)
    assert TreeKinematics(desc.urdf('ros')).moving_joint_names == desc.joint_names


def test_ros2_control_block_names_every_joint_and_the_plugins_topics():
    text = robot_description_urdf({'description': {'ros2_control': True,
                                                   'joint_states_topic': '/sim/states'}})
    block = ET.fromstring(text).find('ros2_control')
    assert block.find('hardware/plugin').text == \
        'joint_state_topic_hardware_interface/JointStateTopicSystem'
    params = {p.get('name'): p.text for p in block.findall('hardware/param')}
    assert params['joint_states_topic'] == '/sim/states'
    # Upstream skips a command when diff <= threshold: only a negative one sends every command.
    assert float(params['trigger_joint_command_threshold']) < 0.0
    assert params['joint_commands_topic'] == Ros2Control().joint_commands_topic
    joints = block.findall('joint')
    assert [j.get('name') for j in joints] == [f'joint_{i:02d}' for i in range(1, 19)]
    for joint in joints:
        assert [c.get('name') for c in joint.findall('command_interface')] == ['position']
        assert [s.get('name') for s in joint.findall('state_interface')] == \
            ['position', 'velocity', 'effort']
    assert ET.fromstring(robot_description_urdf({})).find('ros2_control') is None


@pytest.mark.parametrize('name', sorted(INSTALLED))
def test_the_installed_urdfs_are_what_write_urdf_writes_now(name, tmp_path):
    file, overrides = INSTALLED[name]
    out = tmp_path / name
    args = ['--params-file', str(REPO / 'config' / file), '-o', str(out)]
    for key, value in overrides.items():
        args += ['-p', f'{key}:={str(value).lower()}']
    assert write_urdf(args) == 0
    assert (REPO / 'urdf' / name).read_text(encoding='utf-8') == out.read_text(), \
        f'urdf/{name} is stale: run write_urdf --installed urdf'
    root = ET.fromstring(out.read_text())
    assert root.find('ros2_control/hardware/plugin') is not None
    assert TreeKinematics(out.read_text()).moving_joint_names == \
        (snake_description() if name == 'snake.urdf' else hexapod_description()).joint_names


def test_write_urdf_refuses_a_bad_parameter_in_one_line(tmp_path, capsys):
    assert write_urdf(['-p', 'snake.n_modules:=1', '-o', str(tmp_path / 'x.urdf')]) == 2
    err = capsys.readouterr().err
    assert err.startswith('error: ') and err.count('\n') == 1 and 'snake.n_modules' in err, err
    assert not (tmp_path / 'x.urdf').exists()


def test_a_frame_prefix_names_every_robot_frame_but_the_world():
    desc = snake_description()
    urdf = desc.urdf('ros')
    positions = {name: 0.1 for name in desc.joint_names}
    plain = RobotFrames(urdf, (0.0, 0.0, 0.0))
    prefixed = RobotFrames(urdf, (0.0, 0.0, 0.0), frame_prefix='robot1/')
    pose = ((1.0, 2.0, 0.1), (0.0, 0.0, 0.0, 1.0))
    ours = prefixed.moving(*pose, positions) + prefixed.static()
    theirs = plain.moving(*pose, positions) + plain.static()
    assert ours[0].parent == 'world' and ours[0].child == 'robot1/base_link'
    for mine, other in zip(ours, theirs):
        assert mine.child == 'robot1/' + other.child
        assert mine.parent in ('world', 'robot1/' + other.parent)
        assert mine.translation == other.translation and mine.rotation == other.rotation


@pytest.mark.ros
def test_a_recorded_run_shows_the_robot_on_tf_where_the_simulator_has_it(ros_env, tmp_path):
    from rclpy.serialization import deserialize_message
    from geometry_msgs.msg import PoseArray
    from std_msgs.msg import String
    from tf2_msgs.msg import TFMessage

    from shape_compliance.experiments.launch import executable, ProcessGroup, wait_for
    from shape_compliance.experiments.node_runs import BRIDGE_TOPICS, TOPICS

    bag = tmp_path / 'bag'
    with ProcessGroup(ros_env, tmp_path / 'logs') as group:
        group.start('recorder', [executable('recorder'), '--ros-args', '-p', f'output:={bag}',
                                 '-p', f'topics:={TOPICS}'])
        assert wait_for(lambda: bag.exists(), 60)
        group.start('sim_bridge', [executable('sim_bridge'), '--ros-args',
                                   '-p', 'scenario:=fig3b_random_pegs', '-p', 'duration:=2.0',
                                   '-p', 'wait_for_subscribers:=1',
                                   '-p', f'wait_for_topics:={" ".join(BRIDGE_TOPICS)}'])
        assert group.wait('sim_bridge', timeout=120) == 0, group.log('sim_bridge')
        group.stop(['recorder'])
    files = list(bag.glob('*.mcap'))
    assert len(files) == 1
    types = {'/tf': TFMessage, '/tf_static': TFMessage, '/robot_description': String,
             '/sim/body_poses': PoseArray}
    got = {topic: [] for topic in types}
    with open(files[0], 'rb') as f:
        for _, channel, message in make_reader(f).iter_messages(topics=list(types)):
            got[channel.topic].append(deserialize_message(message.data, types[channel.topic]))
    assert all(got.values()), {k: len(v) for k, v in got.items()}
    urdf = got['/robot_description'][0].data
    root = ET.fromstring(urdf)
    assert root.find('link').get('name') == 'base_link'
    offset = np.array([float(v) for v in root.find('link/inertial/origin').get('xyz').split()])
    bases = {}
    for msg in got['/tf']:
        for t in msg.transforms:
            if t.header.frame_id == 'world' and t.child_frame_id == 'base_link':
                stamp = t.header.stamp.sec * 10 ** 9 + t.header.stamp.nanosec
                v, q = t.transform.translation, t.transform.rotation
                bases[stamp] = (np.array([v.x, v.y, v.z]), np.array([q.x, q.y, q.z, q.w]))
    # How many a realtime run publishes depends on the machine's speed (pacing drops ticks
    # under load); what is tested is that every one agrees with the simulator.
    assert bases
    children = {t.child_frame_id for msg in got['/tf'][-1:] for t in msg.transforms}
    assert {'module_02', 'tail_cap'} <= children
    assert {t.child_frame_id for t in got['/tf_static'][0].transforms} == {'head_camera'}
    matched = 0
    for poses in got['/sim/body_poses']:
        stamp = poses.header.stamp.sec * 10 ** 9 + poses.header.stamp.nanosec
        if stamp not in bases:
            continue
        pos, orn = bases[stamp]
        head = poses.poses[0]
        com = pos + rotate(orn, offset)
        assert np.allclose(com, [head.position.x, head.position.y, head.position.z],
                           atol=1e-9)
        matched += 1
    assert matched >= 1 and matched == len(set(bases) & {
        p.header.stamp.sec * 10 ** 9 + p.header.stamp.nanosec for p in got['/sim/body_poses']})
