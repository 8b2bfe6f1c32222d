"""Benchmarks of the recording stack; prints figures, asserts nothing.

1. BagWriter throughput with 18-joint JointState messages (goal: >= 20,000 msg/s), already
   serialized and serialized on the fly, without and with chunk compression.
2. CPU share of the ``recorder`` node (a separate process) while this process publishes three
   topics at 1 kHz each (goal: <= 5 % of one core), measured from /proc over a steady window;
   then, for comparison, that of a subscriber that does nothing with the same traffic (what
   rclpy and the DDS layer cost before any recording).

Usage: ``python bench/bench_recorder.py [--seconds 10] [--messages 100000]``.
"""

import argparse
import os
from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import time

from shape_compliance.recording.bag_reader import read_raw_messages
from shape_compliance.recording.bag_writer import BagWriter

DOMAIN_ID = 64
JOINTS = 18

# The floor under any rclpy recorder: raw subscriptions whose callbacks do nothing, spun the
# way the recorder spins.
_BASELINE = """
import signal, sys, threading
import rclpy
from rclpy.experimental import EventsExecutor
from rclpy.qos import QoSProfile
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from sensor_msgs.msg import JointState
from shape_compliance_msgs.msg import ShapeState
from std_msgs.msg import Float64MultiArray
stop = threading.Event()
signal.signal(signal.SIGINT, lambda *_: stop.set())
rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
node = rclpy.create_node('baseline_subscriber')
for topic, kind in zip(sys.argv[1:], (JointState, ShapeState, Float64MultiArray)):
    node.create_subscription(kind, topic, lambda data: None, QoSProfile(depth=1000), raw=True)
executor = EventsExecutor()
executor.add_node(node)
never = Future()
while not stop.is_set():
    executor.spin_until_future_complete(never, timeout_sec=0.05)
"""


def joint_state(i: int):
    from sensor_msgs.msg import JointState
    msg = JointState()
    msg.header.stamp.sec = i // 1000
    msg.header.stamp.nanosec = (i % 1000) * 1_000_000
    msg.name = [f'joint_{k}' for k in range(JOINTS)]
    msg.position = [0.001 * i + k for k in range(JOINTS)]
    msg.velocity = [0.5] * JOINTS
    msg.effort = [0.1 * k for k in range(JOINTS)]
    return msg


def bench_writer(count: int) -> None:
    from rclpy.serialization import serialize_message
    message = joint_state(1)
    payload = serialize_message(message)
    print(f'BagWriter, {JOINTS}-joint JointState ({len(payload)} bytes CDR), {count} messages')
    with tempfile.TemporaryDirectory() as root:
        for compression in (None, 'zstd'):
            for serialize in (False, True):
                bag = Path(root) / f'{compression}_{serialize}'
                start = time.perf_counter()
                with BagWriter(bag, compression=compression) as writer:
                    writer.add_topic('/joint_states', 'sensor_msgs/msg/JointState')
                    write = writer.write
                    t0 = 1_700_000_000_000_000_000
                    if serialize:
                        for i in range(count):
                            write('/joint_states', serialize_message(message), t0 + i * 1000)
                    else:
                        for i in range(count):
                            write('/joint_states', payload, t0 + i * 1000)
                elapsed = time.perf_counter() - start
                size = sum(p.stat().st_size for p in bag.iterdir())
                label = 'serialize + write' if serialize else 'write (pre-serialized)'
                print(f'  {label:24s} compression={compression or "none":5s}: '
                      f'{count / elapsed:10,.0f} msg/s, {size / 2**20:6.1f} MiB on disk '
                      f'(close included)')


def _cpu_seconds(pid: int) -> float:
    with open(f'/proc/{pid}/stat') as stream:
        fields = stream.read().rsplit(')', 1)[1].split()
    # utime and stime are fields 14 and 15 of the full line, 12 and 13 after the name.
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def _publish_at(rate_hz: float, seconds: float, publishers, messages) -> int:
    period = 1.0 / rate_hz
    next_time = time.perf_counter()
    end = next_time + seconds
    sent = 0
    while next_time < end:
        for publisher, message in zip(publishers, messages):
            publisher.publish(message)
            sent += 1
        next_time += period
        delay = next_time - time.perf_counter()
        if delay > 0:
            time.sleep(delay)
    return sent


def bench_node(seconds: float, baseline: bool = False) -> None:
    import rclpy
    from rclpy.context import Context
    from rclpy.qos import QoSProfile
    from sensor_msgs.msg import JointState
    from shape_compliance_msgs.msg import ShapeState
    from std_msgs.msg import Float64MultiArray

    env = dict(os.environ, ROS_DOMAIN_ID=str(DOMAIN_ID), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    os.environ.update(ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    script = Path(sys.executable).with_name('recorder')
    command = [str(script)] if script.exists() else [
        sys.executable, '-m', 'shape_compliance.nodes.recorder_node']
    topics = ['/joint_states', '/shape_state', '/joint_commands']
    if baseline:
        command = [sys.executable, '-c', _BASELINE] + topics
    with tempfile.TemporaryDirectory() as root:
        bag = Path(root) / 'bench'
        arguments = [] if baseline else [
            '--ros-args', '-p', f'output:={bag}', '-p', f'topics:={topics}']
        process = subprocess.Popen(command + arguments, env=env, stdout=subprocess.DEVNULL,
                                   stderr=subprocess.DEVNULL)
        context = Context()
        rclpy.init(context=context, domain_id=DOMAIN_ID)
        node = rclpy.create_node('bench_publisher', context=context)
        try:
            qos = QoSProfile(depth=1000)
            publishers = [node.create_publisher(JointState, topics[0], qos),
                          node.create_publisher(ShapeState, topics[1], qos),
                          node.create_publisher(Float64MultiArray, topics[2], qos)]
            shape = ShapeState(shape_family='serpenoid', names=['kappa', 'A'],
                               nominal=[0.0, 0.5], desired=[0.0, 0.5])
            command_msg = Float64MultiArray(data=[0.1] * JOINTS)
            messages = [joint_state(1), shape, command_msg]
            deadline = time.monotonic() + 30.0
            while any(p.get_subscription_count() < 1 for p in publishers):
                if time.monotonic() > deadline or process.poll() is not None:
                    print('recorder did not subscribe; node benchmark skipped')
                    return
                time.sleep(0.05)
            time.sleep(1.0)
            idle_cpu0, idle_t0 = _cpu_seconds(process.pid), time.perf_counter()
            time.sleep(2.0)
            idle = (_cpu_seconds(process.pid) - idle_cpu0) / (time.perf_counter() - idle_t0)
            _publish_at(1000.0, 1.0, publishers, messages)  # warm-up, not measured
            cpu0, t0 = _cpu_seconds(process.pid), time.perf_counter()
            sent = _publish_at(1000.0, seconds, publishers, messages)
            wall = time.perf_counter() - t0
            busy = (_cpu_seconds(process.pid) - cpu0) / wall
            time.sleep(0.5)
            process.send_signal(signal.SIGINT)
            process.wait(timeout=10)
            if baseline:
                print(f'baseline: do-nothing raw rclpy subscriber, same traffic: '
                      f'{100 * busy:5.1f} % of one core ({100 * idle:.1f} % idle)')
                return
            recorded = sum(1 for _ in read_raw_messages(bag))
            print(f'recorder node, three topics published at 1 kHz each for {wall:.1f} s '
                  f'({sent / wall:,.0f} msg/s achieved by the publisher)')
            print(f'  recorder CPU while recording: {100 * busy:5.1f} % of one core')
            print(f'  recorder CPU idle (no traffic): {100 * idle:5.1f} % of one core')
            print(f'  recorded {recorded} messages in total (warm-up second included), '
                  f'exit code {process.returncode}')
        finally:
            if process.poll() is None:
                process.kill()
                process.wait()
            node.destroy_node()
            rclpy.try_shutdown(context=context)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--messages', type=int, default=100_000)
    parser.add_argument('--seconds', type=float, default=10.0)
    parser.add_argument('--skip-node', action='store_true')
    parser.add_argument('--skip-baseline', action='store_true',
                        help='do not measure the do-nothing subscriber for comparison')
    options = parser.parse_args()
    print(f'{os.cpu_count()} CPUs, Python {sys.version.split()[0]}')
    bench_writer(options.messages)
    if not options.skip_node:
        bench_node(options.seconds)
        if not options.skip_baseline:
            bench_node(options.seconds, baseline=True)


if __name__ == '__main__':
    main()
