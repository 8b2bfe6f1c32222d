"""The README's main job end to end: the peg-array crossing through the real nodes, recorded."""

import subprocess

import numpy as np
import pytest

from shape_compliance.experiments.launch import executable
from shape_compliance.experiments.node_runs import trace_from_bag
from shape_compliance.recording.bag_reader import read_bag


@pytest.mark.ros
@pytest.mark.slow
def test_demo_crosses_pegs_and_leaves_a_complete_bag(ros_env, tmp_path):
    out = tmp_path / 'run'
    proc = subprocess.run([executable('demo'), '--output', str(out), '--duration', '8',
                           '--domain-id', ros_env['ROS_DOMAIN_ID']],
                          env=ros_env, capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert 'crossing done' in proc.stdout and 'commands non-finite or beyond the limit: 0' \
        in proc.stdout
    assert (out / 'demo_crossing.png').stat().st_size > 20_000
    assert (out / 'bag' / 'metadata.yaml').is_file()

    counts = {}
    for topic, _, _ in read_bag(out / 'bag'):
        counts[topic] = counts.get(topic, 0) + 1
    # Lockstep at 200 Hz for 8 s, the bridge starting once controller and recorder listen:
    # every tick is in the bag, with one command for each joint state.
    assert counts['/shape_controller/joint_commands'] >= 8.0 * 200
    assert 0 <= counts['/joint_states'] - counts['/shape_controller/joint_commands'] <= 2
    assert counts['/sim/body_poses'] >= 8.0 * 50 - 2
    first = next(msg for _, msg, _ in read_bag(out / 'bag', ['/joint_states']))
    assert len(first.name) == 18 and len(first.effort) == 18

    # From the bag alone: nine window amplitudes, the calibrated F_offset keeps them near
    # nominal, the pegs bend them (shape force), and the head moves forward through the pegs.
    trace = trace_from_bag(out / 'bag')
    assert trace.names == [f'A{i}' for i in range(1, 10)]
    assert np.all(np.isfinite(trace.desired))
    assert np.all(np.abs(trace.desired - trace.nominal) < 0.5)
    assert np.ptp(trace.desired[trace.t > 1.0], axis=0).max() > 0.01
    head = trace.positions[:, 0, :2]
    assert head[-1, 0] - head[0, 0] > 0.1

    # The same gait held rigid on the same layout: its own complete bag, sigma_d = sigma_0
    # throughout (the pegs' torques are measured but not obeyed), from the same start.
    rigid = trace_from_bag(out / 'rigid' / 'bag')
    assert rigid.names == trace.names
    assert np.allclose(rigid.desired, rigid.nominal, atol=1e-9)
    assert np.abs(rigid.external).max() > 0.0
    assert np.allclose(rigid.positions[0], trace.positions[0], atol=1e-3)
    assert 'compliance:' in proc.stdout and ' m rigid' in proc.stdout
    _robot_on_tf_where_the_simulator_has_it(out / 'bag')


def _robot_on_tf_where_the_simulator_has_it(bag):
    """Read with mcap's own reader: description and frames present, base_link on the head."""
    import xml.etree.ElementTree as ET

    from geometry_msgs.msg import PoseArray
    from mcap.reader import make_reader
    from rclpy.serialization import deserialize_message
    from std_msgs.msg import String
    from tf2_msgs.msg import TFMessage

    from sim_bridge.plant.kinematics import rotate
    types = {'/tf': TFMessage, '/tf_static': TFMessage, '/robot_description': String,
             '/sim/body_poses': PoseArray}
    got = {topic: [] for topic in types}
    for path in sorted(bag.glob('*.mcap')):
        with open(path, 'rb') as f:
            for _, channel, message in make_reader(f).iter_messages(topics=list(types)):
                got[channel.topic].append(deserialize_message(message.data,
                                                              types[channel.topic]))
    assert all(got.values()), {k: len(v) for k, v in got.items()}
    root = ET.fromstring(got['/robot_description'][0].data)
    offset = np.array([float(v) for v in root.find('link/inertial/origin').get('xyz').split()])
    bases = {}
    for msg in got['/tf']:
        for t in msg.transforms:
            if t.header.frame_id == 'world' and t.child_frame_id == 'base_link':
                v, q = t.transform.translation, t.transform.rotation
                bases[(t.header.stamp.sec, t.header.stamp.nanosec)] = (
                    np.array([v.x, v.y, v.z]), np.array([q.x, q.y, q.z, q.w]))
    matched = 0
    for poses in got['/sim/body_poses']:
        base = bases.get((poses.header.stamp.sec, poses.header.stamp.nanosec))
        if base is None:
            continue
        head = poses.poses[0].position
        assert np.allclose(base[0] + rotate(base[1], offset), [head.x, head.y, head.z],
                           atol=1e-9)
        matched += 1
    # Lockstep: every pose sample has its transform.
    assert matched == len(got['/sim/body_poses'])
