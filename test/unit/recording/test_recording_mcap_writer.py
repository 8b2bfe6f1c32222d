"""The batch MCAP writer writes what the mcap library's own writer and readers agree on."""

import io
from pathlib import Path
import struct

from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer
import pytest

from shape_compliance.recording.bag_writer import BagWriter
from shape_compliance.recording.mcap_writer import McapWriter

T0 = 1_700_000_000_000_000_000
COMPRESSIONS = {'': CompressionType.NONE, 'zstd': CompressionType.ZSTD,
                'lz4': CompressionType.LZ4}


def messages(count: int):
    """(channel, log time, publish time, data): two channels, times not in order."""
    out = []
    for i in range(count):
        channel = 1 + i % 2
        # Time jumps back once, as sim time does when a simulation restarts.
        log_time = T0 + (i if i < count // 2 else i - count // 2) * 1000
        out.append((channel, log_time, log_time + 7, bytes([i % 256]) * (10 + i % 37)))
    return out


def write_ours(stream, records, compression: str, chunks: int) -> None:
    writer = McapWriter(stream, compression)
    writer.start('ros2', 'test')
    schema = writer.register_schema('pkg/msg/A', 'ros2msg', b'int32 a')
    writer.register_channel('/a', 'cdr', schema, {'k': 'v'})
    writer.register_channel('/b', 'cdr', schema, {})
    step = len(records) // chunks
    for start in range(0, len(records), step):
        assert writer.add_messages(records[start:start + step]) == len(records[start:start + step])
        writer.flush()
    writer.add_metadata('note', {'a': '1'})
    writer.finish()


def write_library(stream, records, compression: str, chunks: int) -> None:
    writer = Writer(stream, chunk_size=2**62, compression=COMPRESSIONS[compression])
    writer.start('ros2', 'test')
    schema = writer.register_schema('pkg/msg/A', 'ros2msg', b'int32 a')
    writer.register_channel('/a', 'cdr', schema, {'k': 'v'})
    writer.register_channel('/b', 'cdr', schema, {})
    step = len(records) // chunks
    for start in range(0, len(records), step):
        for channel, log_time, publish_time, data in records[start:start + step]:
            writer.add_message(channel, log_time, data, publish_time)
        writer.flush()
    writer.add_metadata('note', {'a': '1'})
    writer.finish()


def read_all(data: bytes, seekable: bool):
    stream = io.BytesIO(data)
    if not seekable:
        stream.seekable = lambda: False
    reader = make_reader(stream, validate_crcs=True)
    found = [(c.id, m.log_time, m.publish_time, m.data)
             for _, c, m in reader.iter_messages(log_time_order=False)]
    return reader, found


@pytest.mark.parametrize('compression', ['', 'zstd', 'lz4'])
def test_same_messages_summary_and_statistics_as_the_library(compression):
    records = messages(600)
    ours, theirs = io.BytesIO(), io.BytesIO()
    write_ours(ours, records, compression, chunks=3)
    write_library(theirs, records, compression, chunks=3)
    for seekable in (True, False):
        _, found = read_all(ours.getvalue(), seekable)
        assert found == records
    reader, _ = read_all(ours.getvalue(), True)
    summary = reader.get_summary()
    expected = make_reader(io.BytesIO(theirs.getvalue())).get_summary()
    assert summary.statistics == expected.statistics
    assert summary.statistics.message_start_time == T0
    assert summary.statistics.channel_message_counts == {1: 300, 2: 300}
    assert summary.channels == expected.channels
    assert summary.schemas == expected.schemas
    # The library also puts the schema and channel records into its first chunk; these go
    # before it, so the chunks' sizes differ and their times and channels do not.
    ours_index = [(i.message_start_time, i.message_end_time, i.compression,
                   sorted(i.message_index_offsets)) for i in summary.chunk_indexes]
    their_index = [(i.message_start_time, i.message_end_time, i.compression,
                    sorted(i.message_index_offsets)) for i in expected.chunk_indexes]
    assert ours_index == their_index
    assert [i.uncompressed_size for i in summary.chunk_indexes] == [
        sum(31 + len(r[3]) for r in records[k:k + 200]) for k in (0, 200, 400)]
    assert [m.name for m in reader.iter_metadata()] == ['note']
    # Time order through the chunk and message indexes, as an indexed reader seeks them.
    ordered = [(m.log_time, m.data) for _, _, m in reader.iter_messages(log_time_order=True)]
    assert [t for t, _ in ordered] == sorted(t for _, t, _, _ in records)


def test_chunk_limit_and_unknown_channel():
    stream = io.BytesIO()
    writer = McapWriter(stream)
    writer.start('ros2', 'test')
    writer.register_channel('/a', 'cdr', 0, {})
    records = [(1, T0 + i, T0 + i, b'x' * 100) for i in range(10)]
    # 100 bytes of data and 31 of record: the third message fills 300 bytes.
    assert writer.add_messages(records, 0, chunk_limit=300) == 3
    assert writer.chunk_bytes == 3 * 131
    assert writer.message_count == 3
    writer.flush()
    assert writer.chunk_bytes == 0
    with pytest.raises(KeyError, match='channel 2'):
        writer.add_messages(records[3:5] + [(2, T0, T0, b'y')] + records[5:])
    assert writer.message_count == 5  # those before the bad one are in
    with pytest.raises(struct.error):
        writer.add_messages([(1, T0 + 50, -1, b'negative publish time')])
    assert writer.message_count == 5
    writer.add_message(1, T0 + 99, b'z', T0 + 100, sequence=42)
    writer.finish()
    reader = make_reader(io.BytesIO(stream.getvalue()), validate_crcs=True)
    found = [(m.log_time, m.sequence, m.data) for _, _, m in reader.iter_messages()]
    assert found[:5] == [(T0 + i, 0, b'x' * 100) for i in range(5)]
    assert found[5] == (T0 + 99, 42, b'z')
    assert reader.get_summary().statistics.chunk_count == 2


def test_unknown_compression():
    with pytest.raises(ValueError, match='brotli'):
        McapWriter(io.BytesIO(), 'brotli')


def test_bag_write_records_bounds_chunks_and_counts(tmp_path: Path):
    bag = tmp_path / 'bag'
    with BagWriter(bag, chunk_size=1000, chunk_interval=None) as writer:
        a = writer.add_topic('/a', 'std_msgs/msg/String')
        b = writer.add_topic('/b', 'std_msgs/msg/String')
        writer.write_records([(a if i % 3 else b, T0 + i, T0 + i + 1, b'\0' * 200)
                              for i in range(30)])
        with pytest.raises(KeyError):
            writer.write_records([(a, T0 + 30, T0 + 30, b''), (b + 1, T0, T0, b'')])
        assert writer.topic_message_counts() == {'/a': 21, '/b': 10}
        assert writer.message_count == 31
    with open(writer.mcap_path, 'rb') as stream:
        summary = make_reader(stream, validate_crcs=True).get_summary()
    # Each chunk closes at the first message that takes it to 1000 bytes: 5 of 231 bytes.
    assert summary.statistics.chunk_count == 7
    assert all(i.uncompressed_size == 5 * 231 for i in summary.chunk_indexes[:6])
    assert writer.metadata()['message_count'] == 31
    assert writer.metadata()['duration'] == {'nanoseconds': 30}
