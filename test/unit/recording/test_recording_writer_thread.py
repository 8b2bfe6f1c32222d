"""BagWriterThread: queued records reach the bag, errors reach the caller, the bag is closed."""

import errno
import math
import threading
import time

import pytest

from shape_compliance.recording.bag_reader import is_finished_mcap, read_raw_messages
from shape_compliance.recording.bag_writer import BagWriter
from shape_compliance.recording.writer_thread import BagWriterThread

T0 = 1_700_000_000_000_000_000


def wait_for(condition, what: str, timeout: float = 20.0) -> None:
    """Poll until `condition()` holds; the deadline only bounds a broken run."""
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, what
        time.sleep(0.01)


def payloads(bag_path):
    return [(m.topic, m.log_time_ns, m.publish_time_ns, m.data)
            for m in read_raw_messages(bag_path)]


def test_close_writes_everything_queued_in_order(tmp_path):
    bag = BagWriter(tmp_path / 'bag', chunk_size=500)
    # A period far beyond the test: only close() can have written these.
    writer = BagWriterThread(bag, period=3600.0)
    a = writer.add_topic('/a', 'std_msgs/msg/String')
    b = writer.add_topic('/b', 'std_msgs/msg/String')
    expected = []
    for i in range(1000):
        channel, topic = (a, '/a') if i % 3 else (b, '/b')
        writer.append((channel, T0 + i, T0 + 2 * i, b'%d' % i))
        expected.append((topic, T0 + i, T0 + 2 * i, b'%d' % i))
    assert bag.message_count == 0 and writer.queued == 1000
    writer.close()
    assert writer.closed and bag.closed and writer.failure is None
    assert writer.unwritten == 0
    assert is_finished_mcap(bag.mcap_path)
    assert payloads(tmp_path / 'bag') == expected
    writer.close()  # again: nothing happens


def test_thread_writes_while_running_and_takes_new_topics(tmp_path):
    bag = BagWriter(tmp_path / 'bag', chunk_interval=None)
    writer = BagWriterThread(bag, period=0.01)
    try:
        a = writer.add_topic('/a', 'std_msgs/msg/String')
        writer.append((a, T0, T0, b'first'))
        wait_for(lambda: bag.message_count == 1, 'the thread never wrote')
        assert writer.queued == 0
        # A topic added while the thread runs: its records follow it.
        b = writer.add_topic('/b', 'std_msgs/msg/String')
        for i in range(200):
            writer.append((b, T0 + i, T0 + i, b'b'))
        wait_for(lambda: bag.message_count == 201, 'the second topic was not written')
    finally:
        writer.close()
    assert bag.topic_message_counts() == {'/a': 1, '/b': 200}


def test_write_error_reaches_on_error_and_the_bag_is_still_closed(tmp_path):
    bag = BagWriter(tmp_path / 'bag', chunk_interval=None)
    errors = []
    reported = threading.Event()

    def on_error(exc):
        errors.append((exc, threading.current_thread().name))
        reported.set()

    writer = BagWriterThread(bag, period=0.01, on_error=on_error)
    a = writer.add_topic('/a', 'std_msgs/msg/String')
    writer.append((a, T0, T0, b'kept'))
    wait_for(lambda: bag.message_count == 1, 'the thread never wrote')
    write_records = bag.write_records

    def disk_full(records):
        raise OSError(errno.ENOSPC, 'No space left on device')

    bag.write_records = disk_full
    writer.append((a, T0 + 1, T0 + 1, b'lost'))
    assert reported.wait(20.0), 'the error never reached on_error'
    [(error, thread)] = errors
    assert isinstance(error, OSError) and error.errno == errno.ENOSPC
    assert thread == 'bag_writer'
    assert writer.failure is error
    bag.write_records = write_records
    # What arrives after the failure is not written, and is counted.
    writer.append((a, T0 + 2, T0 + 2, b'late'))
    writer.close()
    assert writer.unwritten == 1
    assert bag.closed and is_finished_mcap(bag.mcap_path)
    assert [p[3] for p in payloads(tmp_path / 'bag')] == [b'kept']
    assert len(errors) == 1


def test_unexpected_error_is_reported_too(tmp_path):
    bag = BagWriter(tmp_path / 'bag')
    errors = []
    writer = BagWriterThread(bag, period=0.01, on_error=errors.append)
    writer.append((99, T0, T0, b'no such channel'))
    wait_for(lambda: writer.failure is not None, 'the bad record never failed')
    writer.close()
    assert isinstance(writer.failure, KeyError) and errors == [writer.failure]
    assert is_finished_mcap(bag.mcap_path)


def test_error_in_the_last_batch_is_kept(tmp_path):
    bag = BagWriter(tmp_path / 'bag')
    writer = BagWriterThread(bag, period=3600.0)
    writer.append((5, T0, T0, b'no such channel'))
    writer.close()
    assert isinstance(writer.failure, KeyError)
    assert bag.closed and is_finished_mcap(bag.mcap_path)


def test_bad_period(tmp_path):
    bag = BagWriter(tmp_path / 'bag')
    with pytest.raises(ValueError, match='period'):
        BagWriterThread(bag, period=0.0)
    bag.close()


def test_a_stalled_writer_fills_a_bounded_queue_and_counts_what_it_drops(tmp_path):
    from mcap.reader import make_reader
    from shape_compliance.recording.writer_thread import OVERFLOW_RECORD
    bag = BagWriter(tmp_path / 'bag', chunk_interval=None)
    writer = BagWriterThread(bag, period=0.01, queue_seconds=1.0, min_capacity=100)
    a = writer.add_topic('/a', 'std_msgs/msg/String')
    b = writer.add_topic('/b', 'std_msgs/msg/String')
    writer.append((a, T0, T0, b'before'))
    wait_for(lambda: bag.message_count == 1, 'the thread never wrote')
    # The disk stalls: the thread blocks inside its next batch until it is released.
    stalled, release = threading.Event(), threading.Event()
    write_records = bag.write_records

    def stalled_disk(records):
        stalled.set()
        release.wait(20.0)
        write_records(records)

    bag.write_records = stalled_disk
    writer.append((a, T0 + 1, T0 + 1, b'in the stalled batch'))
    assert stalled.wait(20.0), 'the thread never took the batch'
    capacity = writer.capacity
    assert capacity == 100  # nothing measured yet beyond the floor: a few records a round
    sent = []
    for i in range(capacity + 50):
        channel, topic = (a, '/a') if i % 2 else (b, '/b')
        writer.append((channel, T0 + 10 + i, T0 + 10 + i, b'%d' % i))
        sent.append((topic, b'%d' % i))
    assert writer.queued == capacity
    assert writer.dropped() == {'/a': 25, '/b': 25}
    assert 'dropped by a full writer queue (/a 25, /b 25)' in writer.overflow_text()
    release.set()
    writer.close()
    assert writer.failure is None and is_finished_mcap(bag.mcap_path)
    got = [(p[0], p[3]) for p in payloads(tmp_path / 'bag')]
    # Everything before the stall, then exactly what fitted, in order; the rest is counted.
    assert got == [('/a', b'before'), ('/a', b'in the stalled batch')] + sent[:capacity]
    with open(bag.mcap_path, 'rb') as stream:
        records = {m.name: m.metadata for m in make_reader(stream).iter_metadata()}
    assert records[OVERFLOW_RECORD]['dropped:/a'] == '25'
    assert records[OVERFLOW_RECORD]['dropped:/b'] == '25'
    assert records[OVERFLOW_RECORD]['capacity'] == str(writer.capacity)


def test_a_writer_that_keeps_up_drops_nothing_and_sizes_its_queue_by_the_rate(tmp_path):
    bag = BagWriter(tmp_path / 'bag', chunk_interval=None)
    writer = BagWriterThread(bag, period=0.01, queue_seconds=2.0, min_capacity=100)
    a = writer.add_topic('/a', 'std_msgs/msg/String')
    count = 0
    # Batches within the queue, each taken before the next: none is dropped.
    for _ in range(40):
        for _ in range(50):
            writer.append((a, T0 + count, T0 + count, b'x'))
            count += 1
        wait_for(lambda: writer.queued == 0, 'the thread never took the batch')
    writer.close()
    assert writer.dropped() == {} and writer.overflow_text() == ''
    assert bag.message_count == count
    assert writer.peak_rate > 0.0
    assert writer.capacity == max(100, math.ceil(2.0 * writer.peak_rate))


def test_bad_queue_bounds(tmp_path):
    bag = BagWriter(tmp_path / 'bag')
    with pytest.raises(ValueError, match='queue_seconds'):
        BagWriterThread(bag, queue_seconds=0.0)
    with pytest.raises(ValueError, match='min_capacity'):
        BagWriterThread(bag, min_capacity=0)
    bag.close()
