"""Benchmarks of the recording stack; prints figures, asserts nothing.

1. BagWriter throughput with 18-joint JointState messages (goal: >= 20,000 msg/s), already
   serialized and serialized on the fly, without and with chunk compression, and in batches
   (``write_records``, the recorder's path).
2. CPU share of the ``recorder`` node (a separate process) while this process publishes three
   topics at 1 kHz each, side by side with a subscriber that does nothing with the same traffic
   (what rclpy and the DDS layer cost before any recording): both run at once, so a load that
   comes and goes on the machine weighs on both alike. Measured from /proc, window by window;
   goal: recorder <= 1.3 x the do-nothing subscriber. Then whether every message reached the
   bag: kept / published per topic, and what the recorder said at stop (a full writer queue
   is counted and named there and in the bag; a loss in the middleware before the recorder
   took a message is not seen by it, only by this count).

``--burn N`` runs N CPU burners (busy loops, one process each, at normal priority) beside
it all the time: the busy-machine case (``--burn 2`` on two cores).

Usage: ``python bench/bench_recorder.py [--seconds 5] [--windows 6] [--messages 100000]
[--burn 2] [--skip-writer]``.
"""

import argparse
import os
from pathlib import Path
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Dict, List

from shape_compliance.experiments.launch import process_domain
from shape_compliance.recording.bag_reader import read_raw_messages
from shape_compliance.recording.bag_writer import BagWriter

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
            if not hasattr(BagWriter, 'write_records'):
                continue  # a BagWriter from before the batch path (a baseline run)
            bag = Path(root) / f'{compression}_batches'
            start = time.perf_counter()
            with BagWriter(bag, compression=compression) as writer:
                channel = writer.add_topic('/joint_states', 'sensor_msgs/msg/JointState')
                t0 = 1_700_000_000_000_000_000
                # 150 messages: what the recorder's writer thread takes per round at 3 kHz.
                for first in range(0, count, 150):
                    writer.write_records([(channel, t0 + i * 1000, t0 + i * 1000, payload)
                                          for i in range(first, min(first + 150, count))])
            elapsed = time.perf_counter() - start
            size = sum(p.stat().st_size for p in bag.iterdir())
            print(f'  {"write_records, 150 a batch":24s} compression={compression or "none":5s}: '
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


def _subscriber_commands(bag: Path, topics: List[str]) -> Dict[str, List[str]]:
    script = Path(sys.executable).with_name('recorder')
    recorder = [str(script)] if script.exists() else [
        sys.executable, '-m', 'shape_compliance.nodes.recorder_node']
    return {
        'recorder': recorder + ['--ros-args', '-p', f'output:={bag}', '-p', f'topics:={topics}'],
        'do-nothing': [sys.executable, '-c', _BASELINE] + topics,
    }


def bench_node(seconds: float, windows: int, burn: int = 0) -> None:
    """Recorder and do-nothing subscriber side by side on the same traffic, window by window.

    Both take the same three 1 kHz topics at the same time, so whatever else the machine does
    weighs on both alike; the figure is the ratio, per window and of the medians.
    """
    import rclpy
    from rclpy.context import Context
    from rclpy.qos import QoSProfile
    from sensor_msgs.msg import JointState
    from shape_compliance_msgs.msg import ShapeState
    from std_msgs.msg import Float64MultiArray

    domain = process_domain()
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    os.environ.update(ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    topics = ['/joint_states', '/shape_state', '/joint_commands']
    with tempfile.TemporaryDirectory() as root:
        bag = Path(root) / 'bench'
        said = open(Path(root) / 'recorder.log', 'w+')
        out = {'stdout': said, 'stderr': said}
        quiet = {'stdout': subprocess.DEVNULL, 'stderr': subprocess.DEVNULL}
        processes = {name: subprocess.Popen(command, env=env,
                                            **(out if name == 'recorder' else quiet))
                     for name, command in _subscriber_commands(bag, topics).items()}
        context = Context()
        rclpy.init(context=context, domain_id=domain)
        node = rclpy.create_node('bench_publisher', context=context)
        burners: List[subprocess.Popen] = []
        try:
            burners += [subprocess.Popen([sys.executable, '-c', 'while True: pass'])
                        for _ in range(burn)]
            qos = QoSProfile(depth=1000)
            publishers = [node.create_publisher(JointState, topics[0], qos),
                          node.create_publisher(ShapeState, topics[1], qos),
                          node.create_publisher(Float64MultiArray, topics[2], qos)]
            shape = ShapeState(shape_family='serpenoid', names=['kappa', 'A'],
                               nominal=[0.0, 0.5], desired=[0.0, 0.5])
            command_msg = Float64MultiArray(data=[0.1] * JOINTS)
            messages = [joint_state(1), shape, command_msg]
            deadline = time.monotonic() + 30.0
            while any(p.get_subscription_count() < len(processes) for p in publishers):
                if time.monotonic() > deadline or any(
                        p.poll() is not None for p in processes.values()):
                    print('the subscribers did not subscribe; node benchmark skipped')
                    return
                time.sleep(0.05)
            time.sleep(1.0)
            idle0 = {n: _cpu_seconds(p.pid) for n, p in processes.items()}
            idle_t0 = time.perf_counter()
            time.sleep(2.0)
            idle_wall = time.perf_counter() - idle_t0
            idle = {n: (_cpu_seconds(p.pid) - idle0[n]) / idle_wall
                    for n, p in processes.items()}
            sent = _publish_at(1000.0, 1.0, publishers, messages)  # warm-up, not measured
            rows = []
            print(f'recorder and a do-nothing raw rclpy subscriber side by side, three topics '
                  f'at 1 kHz each, {windows} windows of {seconds:.0f} s '
                  f'(% of one core; idle: recorder {100 * idle["recorder"]:.1f}, '
                  f'do-nothing {100 * idle["do-nothing"]:.1f})')
            for window in range(windows):
                cpu0 = {n: _cpu_seconds(p.pid) for n, p in processes.items()}
                t0 = time.perf_counter()
                sent_now = _publish_at(1000.0, seconds, publishers, messages)
                wall = time.perf_counter() - t0
                sent += sent_now
                busy = {n: (_cpu_seconds(p.pid) - cpu0[n]) / wall for n, p in processes.items()}
                rows.append(busy)
                print(f'  window {window + 1}: {sent_now / wall:,.0f} msg/s, recorder '
                      f'{100 * busy["recorder"]:5.1f} %, do-nothing '
                      f'{100 * busy["do-nothing"]:5.1f} %, '
                      f'ratio {busy["recorder"] / busy["do-nothing"]:.2f}', flush=True)
            time.sleep(0.5)
            for process in processes.values():
                process.send_signal(signal.SIGINT)
            for process in processes.values():
                process.wait(timeout=10)
            recorder = statistics.median(r['recorder'] for r in rows)
            floor = statistics.median(r['do-nothing'] for r in rows)
            ratios = [r['recorder'] / r['do-nothing'] for r in rows]
            print(f'  median: recorder {100 * recorder:.1f} % of one core, do-nothing '
                  f'{100 * floor:.1f} %: ratio {recorder / floor:.2f} (median of the windows\' '
                  f'ratios {statistics.median(ratios):.2f}, range {min(ratios):.2f}-'
                  f'{max(ratios):.2f}; goal <= 1.3)')
            kept: Dict[str, int] = dict.fromkeys(topics, 0)
            for message in read_raw_messages(bag):
                kept[message.topic] = kept.get(message.topic, 0) + 1
            each = sent // len(topics)
            print(f'  recorded {sum(kept.values())} of {sent} messages published (warm-up '
                  f'included), recorder exit code {processes["recorder"].returncode}'
                  f'{f", {burn} CPU burners beside it" if burn else ""}; kept / published: '
                  + ', '.join(f'{t} {kept[t]}/{each}' for t in topics))
            said.seek(0)
            for line in said.read().splitlines():
                if line.startswith('recorder:') or 'bag complete' in line:
                    print(f'  recorder said: {line}')
        finally:
            for burner in burners:
                burner.kill()
                burner.wait()
            for process in processes.values():
                if process.poll() is None:
                    process.kill()
                    process.wait()
            node.destroy_node()
            rclpy.try_shutdown(context=context)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--messages', type=int, default=100_000)
    parser.add_argument('--seconds', type=float, default=5.0, help='length of one window [s]')
    parser.add_argument('--windows', type=int, default=6)
    parser.add_argument('--skip-writer', action='store_true')
    parser.add_argument('--skip-node', action='store_true')
    parser.add_argument('--burn', type=int, default=0,
                        help='CPU burners (busy processes) beside the node benchmark')
    options = parser.parse_args()
    print(f'{os.cpu_count()} CPUs, Python {sys.version.split()[0]}')
    if not options.skip_writer:
        bench_writer(options.messages)
    if not options.skip_node:
        bench_node(options.seconds, options.windows, options.burn)


if __name__ == '__main__':
    main()
