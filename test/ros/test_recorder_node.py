"""End-to-end tests of the ``recorder`` node, run as a separate process on its own domain."""

from pathlib import Path
import shutil
import signal
import subprocess
import sys
import time

import pytest
import rclpy
from rclpy.context import Context
from rclpy.duration import Duration
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from shape_compliance_msgs.msg import ShapeState

from shape_compliance.recording.bag_reader import is_finished_mcap, read_bag
from shape_compliance.recording.recovery import recover

pytestmark = pytest.mark.ros

JOINT_COUNT = 200
SHAPE_COUNT = 5
# Test-specific names: another test run that happens to share the domain cannot mix in.
JOINTS_TOPIC = '/recorder_test/joint_states'
SHAPE_TOPIC = '/recorder_test/shape_state'


@pytest.fixture
def ros(ros_env):
    """Environment for the recorder process, and a node of ours on the same leased domain."""
    env = dict(ros_env)
    context = Context()
    rclpy.init(context=context, domain_id=int(env['ROS_DOMAIN_ID']))
    node = rclpy.create_node('recorder_test_publisher', context=context)
    try:
        yield env, node
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)


def recorder_command(*parameters: str) -> list:
    script = Path(sys.executable).with_name('recorder')
    command = [str(script)] if script.exists() else [
        sys.executable, '-m', 'shape_compliance.nodes.recorder_node']
    arguments = ['--ros-args']
    for parameter in parameters:
        arguments += ['-p', parameter]
    return command + arguments


def start_recorder(env: dict, *parameters: str) -> subprocess.Popen:
    return subprocess.Popen(recorder_command(*parameters), env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def stop(process: subprocess.Popen) -> None:
    if process.poll() is None:
        process.kill()
    process.communicate(timeout=60)


def joint_state(i: int) -> JointState:
    msg = JointState()
    msg.header.stamp.sec = i
    msg.header.frame_id = 'snake'
    msg.name = [f'j{k}' for k in range(18)]
    msg.position = [0.001 * i * k for k in range(18)]
    msg.velocity = [float(i)] * 18
    msg.effort = [-float(k) for k in range(18)]
    return msg


def shape_state(i: int) -> ShapeState:
    msg = ShapeState()
    msg.shape_family = 'windows'
    msg.names = ['A_1', 'A_2', 'A_3']
    msg.nominal = [0.5, 0.5, 0.5]
    msg.desired = [0.5 + i, 0.4, 0.3]
    msg.external_force = [0.1 * i, 0.0, -0.1]
    msg.phase = 0.25 * i
    return msg


def publish_run(node, process: subprocess.Popen) -> None:
    """Wait until the recorder subscribed, then publish both topics."""
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    joints = node.create_publisher(JointState, JOINTS_TOPIC, qos)
    shapes = node.create_publisher(ShapeState, SHAPE_TOPIC, qos)
    deadline = time.monotonic() + 60.0
    while joints.get_subscription_count() < 1 or shapes.get_subscription_count() < 1:
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, 'recorder never subscribed'
        time.sleep(0.05)
    for i in range(JOINT_COUNT):
        joints.publish(joint_state(i))
        if i % 40 == 0:
            shapes.publish(shape_state(i // 40))
        time.sleep(0.0005)
    # Reliable delivery: until the recorder has acknowledged every sample.
    for publisher in (joints, shapes):
        assert publisher.wait_for_all_acked(Duration(seconds=60)), 'samples never acknowledged'


def wait_on_disk(bag: Path, tmp_path: Path) -> None:
    """Wait until the unfinished bag on disk holds the whole run (read from a recovered copy)."""
    deadline = time.monotonic() + 60.0
    while True:
        copy = tmp_path / f'copy-{time.monotonic_ns()}'
        shutil.copytree(bag, copy)
        try:
            recover(copy)
            count = sum(1 for t, _, _ in read_bag(copy, topics=[JOINTS_TOPIC]))
        except Exception:  # noqa: B902 - a file caught mid-write: look again
            count = -1
        shutil.rmtree(copy)
        if count == JOINT_COUNT:
            return
        assert time.monotonic() < deadline, f'{count} of {JOINT_COUNT} joint states on disk'
        time.sleep(0.1)


def assert_bag_has_run(bag: Path) -> None:
    messages = list(read_bag(bag, topics=[JOINTS_TOPIC, SHAPE_TOPIC]))
    joints = [m for t, m, _ in messages if t == JOINTS_TOPIC]
    shapes = [m for t, m, _ in messages if t == SHAPE_TOPIC]
    assert joints == [joint_state(i) for i in range(JOINT_COUNT)]
    assert shapes == [shape_state(i) for i in range(SHAPE_COUNT)]
    times = [t for _, _, t in messages]
    assert times == sorted(times)
    assert abs(times[-1] - time.time_ns()) < 60 * 10**9  # receive times on the wall clock


@pytest.mark.parametrize('signum, topics', [
    (signal.SIGINT, f"topics:=['{JOINTS_TOPIC}', '{SHAPE_TOPIC[1:]}']"),  # relative name too
    (signal.SIGTERM, 'topics:=[]'),  # every topic, found by discovery
])
def test_records_and_stops_cleanly(ros, tmp_path, signum, topics):
    env, node = ros
    bag = tmp_path / 'bag'
    process = start_recorder(env, f'output:={bag}', topics)
    try:
        publish_run(node, process)
        process.send_signal(signum)
        out, err = process.communicate(timeout=60)
        assert process.returncode == 0, err
        assert out.count(str(bag)) == 2, out  # printed at start and at end
        assert is_finished_mcap(bag / 'bag_0.mcap')
        assert (bag / 'metadata.yaml').is_file()
        assert_bag_has_run(bag)
    finally:
        stop(process)


def test_output_that_cannot_be_opened_exits_2(ros, tmp_path):
    env, _ = ros
    bag = tmp_path / 'taken'
    bag.mkdir()
    (bag / 'other.txt').write_text('not a bag')
    process = start_recorder(env, f'output:={bag}')
    try:
        _, err = process.communicate(timeout=60)
        assert process.returncode == 2
        assert str(bag) in err
        assert sorted(p.name for p in bag.iterdir()) == ['other.txt']
    finally:
        stop(process)


def test_log_time_follows_sim_time(ros, tmp_path):
    from rosgraph_msgs.msg import Clock
    env, node = ros
    bag = tmp_path / 'bag'
    process = start_recorder(env, f'output:={bag}', 'use_sim_time:=true',
                             f"topics:=['{JOINTS_TOPIC}']")
    try:
        clock = node.create_publisher(Clock, '/clock', 10)
        joints = node.create_publisher(JointState, JOINTS_TOPIC, QoSProfile(depth=100))
        deadline = time.monotonic() + 60.0
        while joints.get_subscription_count() < 1 or clock.get_subscription_count() < 1:
            assert process.poll() is None, process.communicate()
            assert time.monotonic() < deadline, 'recorder never subscribed'
            time.sleep(0.05)
        sim = Clock()
        sim.clock.sec = 42
        for i in range(20):
            clock.publish(sim)
            time.sleep(0.01)
        for i in range(10):
            joints.publish(joint_state(i))
            clock.publish(sim)
            time.sleep(0.01)
        assert joints.wait_for_all_acked(Duration(seconds=60)), 'samples never acknowledged'
        process.send_signal(signal.SIGINT)
        process.communicate(timeout=60)
        assert process.returncode == 0
        times = [t for _, _, t in read_bag(bag)]
        assert len(times) == 10
        assert all(42 * 10**9 <= t < 43 * 10**9 for t in times), times
    finally:
        stop(process)


def test_killed_recorder_loses_at_most_the_last_interval(ros, tmp_path):
    env, node = ros
    bag = tmp_path / 'bag'
    process = start_recorder(env, f'output:={bag}', 'chunk_interval:=0.2',
                             f"topics:=['{JOINTS_TOPIC}', '{SHAPE_TOPIC}']")
    try:
        publish_run(node, process)
        wait_on_disk(bag, tmp_path)
        process.kill()
        process.communicate(timeout=60)
        assert not is_finished_mcap(bag / 'bag_0.mcap')
        result = recover(bag)
        assert result.recovered_files == [bag / 'bag_0.mcap']
        assert_bag_has_run(bag)
    finally:
        stop(process)


def test_write_failure_in_a_batch_stops_the_node_and_keeps_the_bag(ros_env, tmp_path, capsys):
    """In process: a disk error in a batch reaches the node, which stops without draining."""
    import errno
    import threading

    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from shape_compliance.nodes.recorder_node import Recorder

    context = Context()
    rclpy.init(context=context, domain_id=int(ros_env['ROS_DOMAIN_ID']))
    executor = SingleThreadedExecutor(context=context)
    source = rclpy.create_node('recorder_failure_source', context=context)
    recorder = None
    try:
        # The publisher first: the recorder takes a named topic once it has one.
        joints = source.create_publisher(JointState, JOINTS_TOPIC, QoSProfile(depth=100))
        stops = []
        stopped = threading.Event()

        def request_stop(drain: bool = True) -> None:
            stops.append((drain, threading.current_thread().name))
            stopped.set()

        bag = tmp_path / 'bag'
        recorder = Recorder(request_stop, context=context, parameter_overrides=[
            Parameter('output', value=str(bag)),
            Parameter('topics', value=[JOINTS_TOPIC])])
        executor.add_node(source)
        executor.add_node(recorder)

        def spin_until(condition, what: str) -> None:
            deadline = time.monotonic() + 60.0
            while not condition():
                assert time.monotonic() < deadline, what
                executor.spin_once(timeout_sec=0.01)

        spin_until(lambda: joints.get_subscription_count() == 1, 'recorder never subscribed')
        for i in range(10):
            joints.publish(joint_state(i))
        spin_until(lambda: recorder.bag.message_count == 10, 'the first messages never landed')

        def disk_full(records):
            raise OSError(errno.ENOSPC, 'No space left on device')

        recorder.bag.write_records = disk_full
        joints.publish(joint_state(10))
        spin_until(stopped.is_set, 'the write error never stopped the recorder')
        assert stops == [(False, 'bag_writer')]  # no draining after a write error
        assert isinstance(recorder.failure, OSError)
        assert recorder.failure.errno == errno.ENOSPC
        recorder.close_bag()
        assert is_finished_mcap(bag / 'bag_0.mcap')
        assert [m for _, m, _ in read_bag(bag)] == [joint_state(i) for i in range(10)]
        out = capsys.readouterr().out
        assert 'bag complete' in out and '(10 messages)' in out
    finally:
        executor.shutdown()
        if recorder is not None:
            recorder.destroy_node()  # closes the bag too, had the test failed before
        source.destroy_node()
        rclpy.try_shutdown(context=context)


def test_a_stalled_disk_overflows_the_bounded_queue_and_says_so(ros_env, tmp_path, capsys):
    """In process: with the writer stalled, a full queue drops and counts, never silently."""
    import threading

    from diagnostic_msgs.msg import DiagnosticArray
    from mcap.reader import make_reader
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from shape_compliance.nodes.recorder_node import Recorder
    from shape_compliance.recording.writer_thread import DEFAULT_MIN_CAPACITY, OVERFLOW_RECORD

    context = Context()
    rclpy.init(context=context, domain_id=int(ros_env['ROS_DOMAIN_ID']))
    executor = SingleThreadedExecutor(context=context)
    source = rclpy.create_node('recorder_overflow_source', context=context)
    recorder = None
    release = threading.Event()
    try:
        joints = source.create_publisher(JointState, JOINTS_TOPIC, QoSProfile(depth=100))
        reports = []
        source.create_subscription(DiagnosticArray, '/diagnostics',
                                   lambda m: reports.extend(m.status), 10)
        bag = tmp_path / 'bag'
        recorder = Recorder(lambda drain=True: None, context=context, parameter_overrides=[
            Parameter('output', value=str(bag)), Parameter('topics', value=[JOINTS_TOPIC]),
            Parameter('queue_seconds', value=0.001)])
        executor.add_node(source)
        executor.add_node(recorder)

        def spin_until(condition, what: str) -> None:
            deadline = time.monotonic() + 30.0
            while not condition():
                assert time.monotonic() < deadline, what
                executor.spin_once(timeout_sec=0.01)

        spin_until(lambda: joints.get_subscription_count() == 1, 'recorder never subscribed')
        joints.publish(joint_state(0))
        spin_until(lambda: recorder.bag.message_count == 1, 'the first message never landed')
        stalled = threading.Event()
        write_records = recorder.bag.write_records

        def stalled_disk(records):
            stalled.set()
            release.wait(30.0)
            write_records(records)

        recorder.bag.write_records = stalled_disk
        joints.publish(joint_state(1))
        spin_until(stalled.is_set, 'the writer never took the stalled batch')
        # With the writer stalled, publish the queue's floor and 30 more, each delivered.
        extra = 30
        for i in range(2, 2 + DEFAULT_MIN_CAPACITY + extra):
            joints.publish(joint_state(i))
            received = i - 1
            spin_until(lambda: recorder.writer.queued + sum(
                recorder.writer.dropped().values()) >= received, 'a message was not taken')
        # A report may come while the drops are still being counted (a loaded machine
        # publishes slowly): the one to read is the first that has all of them.

        def full_report():
            return next((s for s in reports if s.level == b'\x01' and int(
                {kv.key: kv.value for kv in s.values}.get(f'dropped {JOINTS_TOPIC}', 0)) >=
                extra), None)

        spin_until(lambda: full_report() is not None, 'no overflow report with every drop')
        warn = full_report()
        values = {kv.key: kv.value for kv in warn.values}
        assert values[f'dropped {JOINTS_TOPIC}'] == str(extra)
        assert values['capacity'] == str(DEFAULT_MIN_CAPACITY)
        assert 'dropped by a full writer queue' in warn.message
        release.set()
        recorder.close_bag()
        err = capsys.readouterr().err
        assert f'recorder: {extra} messages dropped by a full writer queue ({JOINTS_TOPIC} ' \
               f'{extra})' in err
        assert is_finished_mcap(bag / 'bag_0.mcap')
        kept = [m for _, m, _ in read_bag(bag)]
        assert kept == [joint_state(i) for i in range(2 + DEFAULT_MIN_CAPACITY)]
        with open(bag / 'bag_0.mcap', 'rb') as stream:
            records = {m.name: m.metadata for m in make_reader(stream).iter_metadata()}
        assert records[OVERFLOW_RECORD][f'dropped:{JOINTS_TOPIC}'] == str(extra)
    finally:
        release.set()
        executor.shutdown()
        if recorder is not None:
            recorder.destroy_node()
        source.destroy_node()
        rclpy.try_shutdown(context=context)
