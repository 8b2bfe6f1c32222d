"""Tests of BagWriter, the bag readers and recovery of unfinished bags."""

import errno
import os
from pathlib import Path
import shutil

from mcap.reader import make_reader
import numpy as np
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from shape_compliance_msgs.msg import ShapeState
import yaml

from shape_compliance.recording.bag_reader import (is_finished_mcap, read_bag, read_raw_messages,
                                                   topic_arrays)
from shape_compliance.recording.bag_writer import BagWriter, METADATA_VERSION
from shape_compliance.recording.recovery import recover
from shape_compliance.recording.schema import msg_definition_text

JOINTS = [f'joint_{i}' for i in range(18)]
T0 = 1_700_000_000_000_000_000


def joint_state(i: int) -> JointState:
    msg = JointState()
    msg.header.stamp.sec = 1000 + i
    msg.header.stamp.nanosec = 7 * i
    msg.header.frame_id = 'base'
    msg.name = JOINTS
    msg.position = [0.01 * i + j for j in range(18)]
    msg.velocity = [-0.5 * i] * 18
    msg.effort = [float(j) for j in range(18)]
    return msg


def shape_state(i: int) -> ShapeState:
    msg = ShapeState()
    msg.shape_family = 'serpenoid'
    msg.names = ['kappa', 'A']
    msg.nominal = [0.1, 0.2 + i]
    msg.desired = [0.3, 0.4]
    msg.phase = 0.5 * i
    msg.feedback_stale = bool(i % 2)
    return msg


def metadata(bag: Path) -> dict:
    with open(bag / 'metadata.yaml') as stream:
        return yaml.safe_load(stream)['rosbag2_bagfile_information']


def write_bag(bag: Path, count: int, **kwargs) -> list:
    payloads = [serialize_message(joint_state(i)) for i in range(count)]
    with BagWriter(bag, **kwargs) as writer:
        writer.add_topic('/joint_states', 'sensor_msgs/msg/JointState',
                         [QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)])
        writer.add_topic('/shape_state', 'shape_compliance_msgs/msg/ShapeState')
        for i, payload in enumerate(payloads):
            writer.write('/joint_states', payload, T0 + i * 1_000_000, T0 + i * 1_000_000 - 5)
            if i % 10 == 0:
                writer.write('/shape_state', serialize_message(shape_state(i)),
                             T0 + i * 1_000_000 + 1)
    return payloads


@pytest.mark.parametrize('compression', [None, 'zstd', 'lz4'])
def test_round_trip_bytes_and_messages(tmp_path, compression):
    bag = tmp_path / 'run'
    payloads = write_bag(bag, 300, compression=compression, chunk_size=16 * 1024)
    assert sorted(p.name for p in bag.iterdir()) == ['metadata.yaml', 'run_0.mcap']

    raw = [m for m in read_raw_messages(bag) if m.topic == '/joint_states']
    assert [m.data for m in raw] == payloads  # stored exactly as given
    assert [m.log_time_ns for m in raw] == [T0 + i * 1_000_000 for i in range(300)]
    assert raw[3].publish_time_ns == T0 + 3 * 1_000_000 - 5

    messages = list(read_bag(bag, topics=['/joint_states']))
    assert len(messages) == 300
    assert all(msg == joint_state(i) for i, (_, msg, _) in enumerate(messages))
    shapes = [msg for topic, msg, _ in read_bag(bag) if topic == '/shape_state']
    assert shapes == [shape_state(i) for i in range(0, 300, 10)]


def test_metadata_yaml_like_jazzy(tmp_path):
    bag = tmp_path / 'run'
    write_bag(bag, 100)
    info = metadata(bag)
    assert info['version'] == METADATA_VERSION == 9
    assert info['storage_identifier'] == 'mcap'
    assert info['message_count'] == 110
    assert info['starting_time']['nanoseconds_since_epoch'] == T0
    assert info['duration']['nanoseconds'] == 99 * 1_000_000
    assert info['relative_file_paths'] == ['run_0.mcap']
    assert info['files'][0]['path'] == 'run_0.mcap'
    assert info['files'][0]['message_count'] == 110
    assert info['compression_format'] == '' and info['compression_mode'] == ''
    topics = {t['topic_metadata']['name']: t for t in info['topics_with_message_count']}
    joints = topics['/joint_states']
    assert joints['message_count'] == 100
    assert topics['/shape_state']['message_count'] == 10
    meta = joints['topic_metadata']
    assert meta['type'] == 'sensor_msgs/msg/JointState'
    assert meta['serialization_format'] == 'cdr'
    assert meta['type_description_hash'].startswith('RIHS01_')
    qos = meta['offered_qos_profiles']
    assert qos[0]['reliability'] == 'best_effort' and qos[0]['history'] == 'keep_last'
    assert qos[0]['depth'] == 10 and set(qos[0]['deadline']) == {'sec', 'nsec'}
    assert topics['/shape_state']['topic_metadata']['offered_qos_profiles'] == []


def test_mcap_file_readable_with_summary(tmp_path):
    bag = tmp_path / 'run'
    write_bag(bag, 50, compression='zstd')
    with open(bag / 'run_0.mcap', 'rb') as stream:
        reader = make_reader(stream)
        header = reader.get_header()
        summary = reader.get_summary()
        assert header.profile == 'ros2'
        assert summary is not None and summary.statistics.message_count == 55
        assert summary.chunk_indexes
        schemas = {s.name: s for s in summary.schemas.values()}
        joint_schema = schemas['sensor_msgs/msg/JointState']
        assert joint_schema.encoding == 'ros2msg'
        assert joint_schema.data.decode() == msg_definition_text('sensor_msgs/msg/JointState')
        for channel in summary.channels.values():
            assert channel.message_encoding == 'cdr'
            assert 'offered_qos_profiles' in channel.metadata
        stored = {m.name: m.metadata for m in reader.iter_metadata()}
        inner = yaml.safe_load(stored['rosbag2']['serialized_metadata'])
        assert inner['version'] == 9 and inner['message_count'] == 55


def test_metadata_written_at_open(tmp_path):
    bag = tmp_path / 'run'
    writer = BagWriter(bag)
    try:
        assert metadata(bag)['message_count'] == 0
        assert (bag / 'run_0.mcap').stat().st_size > 0
    finally:
        writer.close()
    writer.close()  # idempotent
    with pytest.raises(ValueError):
        writer.write('/x', b'', 0)


def test_topic_arrays(tmp_path):
    bag = tmp_path / 'run'
    write_bag(bag, 40)
    arrays = topic_arrays(bag, '/joint_states', ['position', 'header.stamp', 'header.frame_id'])
    assert arrays['position'].shape == (40, 18)
    np.testing.assert_allclose(arrays['position'][:, 0], 0.01 * np.arange(40))
    assert arrays['header.stamp'][2] == 1002 * 10**9 + 14
    assert arrays['header.frame_id'][0] == 'base'
    assert arrays['log_time_ns'].dtype == np.int64 and len(arrays['log_time_ns']) == 40


def test_refuses_non_empty_directory(tmp_path):
    bag = tmp_path / 'run'
    bag.mkdir()
    (bag / 'keep.txt').write_text('precious')
    with pytest.raises(FileExistsError) as info:
        BagWriter(bag)
    assert str(bag) in str(info.value)
    assert (bag / 'keep.txt').read_text() == 'precious'
    empty = tmp_path / 'empty'
    empty.mkdir()
    BagWriter(empty).close()  # an empty directory is fine


def test_refuses_unwritable_paths(tmp_path):
    blocker = tmp_path / 'file'
    blocker.write_text('')
    with pytest.raises(OSError) as info:
        BagWriter(blocker / 'run')
    assert str(blocker / 'run') in str(info.value)
    with pytest.raises(FileExistsError):
        BagWriter(blocker)
    # Root ignores permission bits; /proc refuses everybody.
    with pytest.raises(OSError) as info:
        BagWriter('/proc/shape_compliance_bag')
    assert '/proc/shape_compliance_bag' in str(info.value)
    if os.geteuid() != 0:
        locked = tmp_path / 'locked'
        locked.mkdir(mode=0o500)
        with pytest.raises(PermissionError):
            BagWriter(locked / 'run')


def test_refuses_too_little_free_space(tmp_path):
    free = shutil.disk_usage(tmp_path).free
    with pytest.raises(OSError) as info:
        BagWriter(tmp_path / 'run', min_free_space=free * 2 + 2**30)
    assert info.value.errno == errno.ENOSPC
    assert str(tmp_path / 'run') in str(info.value)
    assert not (tmp_path / 'run').exists()


def test_bad_arguments(tmp_path):
    with pytest.raises(ValueError):
        BagWriter(tmp_path / 'a', compression='gzip')
    with BagWriter(tmp_path / 'b') as writer:
        writer.add_topic('/j', 'sensor_msgs/msg/JointState')
        assert writer.add_topic('/j', 'sensor_msgs/JointState') == 1
        with pytest.raises(ValueError):
            writer.add_topic('/j', 'std_msgs/msg/Header')
        with pytest.raises(KeyError):
            writer.write('/unknown', b'\x00', 1)


def test_chunks_close_on_age(tmp_path):
    with BagWriter(tmp_path / 'run', chunk_interval=0.0) as writer:
        writer.add_topic('/j', 'sensor_msgs/msg/JointState')
        size = writer.mcap_path.stat().st_size
        writer.write('/j', serialize_message(joint_state(0)), T0)
        # An age bound of zero closes the chunk at once: the message is on disk already.
        assert writer.mcap_path.stat().st_size > size


def _write_in_chunks(bag: Path, chunks: int, per_chunk: int) -> list:
    """Write `chunks` chunks of `per_chunk` messages, plus a last one left half on disk.

    :return: file sizes after each chunk
    """
    sizes = []
    writer = BagWriter(bag, chunk_size=2**30, chunk_interval=None)
    writer.add_topic('/joint_states', 'sensor_msgs/msg/JointState', [QoSProfile(depth=5)])
    index = 0
    for _ in range(chunks + 1):
        for _ in range(per_chunk):
            writer.write('/joint_states', serialize_message(joint_state(index)), T0 + index)
            index += 1
        writer.flush()
        sizes.append(writer.mcap_path.stat().st_size)
    writer.close()
    return sizes


def test_recover_truncated_file_keeps_complete_chunks(tmp_path):
    bag = tmp_path / 'run'
    sizes = _write_in_chunks(bag, chunks=10, per_chunk=25)
    mcap = bag / 'run_0.mcap'
    data = mcap.read_bytes()
    # The recorder was killed while writing chunk 11: it is on disk only in part.
    mcap.write_bytes(data[:(sizes[-2] + sizes[-1]) // 2])
    (bag / 'metadata.yaml').write_text(yaml.safe_dump(
        {'rosbag2_bagfile_information': {'version': 9, 'message_count': 0,
                                         'ros_distro': 'jazzy', 'custom_data': {'run': '7'}}}))
    assert not is_finished_mcap(mcap)
    # Readable as it is, up to the last complete chunk.
    assert len(list(read_bag(bag))) == 250

    result = recover(bag)
    assert result.message_count == 250
    assert result.recovered_files == [mcap]
    assert result.dropped_bytes > 0
    assert (bag / 'run_0.mcap.unfinished').is_file()
    assert is_finished_mcap(mcap)
    messages = list(read_bag(bag))
    assert [m for _, m, _ in messages] == [joint_state(i) for i in range(250)]
    assert [t for _, _, t in messages] == [T0 + i for i in range(250)]
    info = metadata(bag)
    assert info['message_count'] == 250 and info['version'] == 9
    assert info['custom_data'] == {'run': '7'}
    topic = info['topics_with_message_count'][0]
    assert topic['message_count'] == 250
    assert topic['topic_metadata']['offered_qos_profiles'][0]['depth'] == 5
    assert topic['topic_metadata']['type_description_hash'].startswith('RIHS01_')
    with open(mcap, 'rb') as stream:
        assert make_reader(stream).get_summary().statistics.message_count == 250


def test_recover_cut_inside_record_header_and_finished_bag(tmp_path):
    bag = tmp_path / 'run'
    sizes = _write_in_chunks(bag, chunks=3, per_chunk=10)
    mcap = bag / 'run_0.mcap'
    mcap.write_bytes(mcap.read_bytes()[:sizes[2] + 4])
    result = recover(bag, keep_original=False)
    assert result.message_count == 30
    assert not (bag / 'run_0.mcap.unfinished').exists()
    # A finished bag is left alone, its metadata rebuilt.
    (bag / 'metadata.yaml').unlink()
    again = recover(bag)
    assert again.recovered_files == [] and again.message_count == 30
    assert metadata(bag)['message_count'] == 30


def test_recover_header_only_file(tmp_path):
    bag = tmp_path / 'run'
    writer = BagWriter(bag)
    writer.add_topic('/j', 'sensor_msgs/msg/JointState')
    # Killed before the first chunk: only the MCAP header reached the disk.
    writer._stream.close()
    result = recover(bag)
    assert result.message_count == 0
    assert is_finished_mcap(bag / 'run_0.mcap')
