"""The floor under any Python control loop on this machine: waking on time, and publishing.

What bench_control_loop's figures cannot go below, measured without the controller:

1. wake lateness of a thread on 1 kHz absolute deadlines (``DeadlineLoop``, nothing else
   running in the process), sleeping to the deadline and with a 300 us poll before it;
2. the time ``publish()`` of an 18-joint JointState takes with no reader, and with a reliable
   reader in another process (what the controller's command costs), at 1 kHz from that
   thread while the process's executor also takes a 1 kHz JointState stream, as the
   controller's does.

Usage: python bench/bench_loop_floor.py [--seconds 10]
"""

import argparse
import os
from pathlib import Path
import subprocess
import sys
import threading
import time

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from shape_compliance.experiments.launch import private_ros_env, process_domain  # noqa: E402
from shape_compliance.supervision.deadline import DeadlineLoop  # noqa: E402

JOINTS = [f'joint_{i:02d}' for i in range(1, 19)]
# The other process: a reader of the commands, and a 1 kHz source of joint states.
PEER = r'''
import sys, threading, time
import rclpy
from rclpy.experimental import EventsExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
rclpy.init()
node = rclpy.create_node('floor_peer')
qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
node.create_subscription(JointState, '/floor/commands', lambda msg: None, qos)
pub = node.create_publisher(JointState, '/floor/joint_states', qos)
msg = JointState(name=[f'joint_{i:02d}' for i in range(1, 19)], position=[0.0] * 18,
                 velocity=[0.0] * 18, effort=[0.1] * 18)
executor = EventsExecutor()
executor.add_node(node)
threading.Thread(target=lambda: [executor.spin_once(timeout_sec=0.05) for _ in iter(int, 1)],
                 daemon=True).start()
start, k = time.perf_counter(), 0
while time.perf_counter() - start < float(sys.argv[1]):
    k += 1
    wait = start + k * 0.001 - time.perf_counter()
    if wait > 0:
        time.sleep(wait)
    pub.publish(msg)
'''


def percentiles(values_us: np.ndarray) -> str:
    """p50 / p99 / max of microseconds, as text."""
    return (f'p50 {np.median(values_us):7.1f}  p99 {np.percentile(values_us, 99):7.1f}  '
            f'max {values_us.max():8.1f} us')


def run_deadlines(seconds: float, spin_s: float, tick=None) -> np.ndarray:
    """Wake lateness [us] of a 1 kHz DeadlineLoop; `tick` runs in each tick if given."""
    late = []
    loop = None

    def on_tick():
        late.append(time.monotonic_ns() - loop.schedule.next_ns)
        if tick is not None:
            tick()

    loop = DeadlineLoop(0.001, on_tick, spin_s=spin_s)
    loop.start()
    time.sleep(seconds)
    loop.stop()
    return np.array(late[100:]) / 1e3


def main() -> int:
    """Print the floor figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seconds', type=float, default=10.0)
    args = parser.parse_args()
    print(f'{os.cpu_count()} cores, {args.seconds:g} s per case, 1 kHz')
    for spin in (0.0, 0.0003):
        late = run_deadlines(args.seconds, spin)
        print(f'  wake lateness, spin {spin * 1e6:3.0f} us, idle process   {percentiles(late)}')

    env = private_ros_env(process_domain())
    os.environ.update({k: env[k] for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')})
    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState

    rclpy.init()
    node = rclpy.create_node('floor')
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    newest = {}
    node.create_subscription(JointState, '/floor/joint_states',
                             lambda msg: newest.__setitem__('msg', msg), qos)
    msg = JointState(name=JOINTS, position=[0.0] * 18)
    alone = node.create_publisher(JointState, '/floor/unread', qos)
    spent = [time.perf_counter()]
    for _ in range(5000):
        alone.publish(msg)
        spent.append(time.perf_counter())
    unread = np.diff(spent)[500:] * 1e6
    print(f'  publish(), no reader                        {percentiles(unread)}')

    pub = node.create_publisher(JointState, '/floor/commands', qos)
    executor = EventsExecutor()
    executor.add_node(node)
    stop = threading.Event()
    spinner = threading.Thread(
        target=lambda: [executor.spin_once(timeout_sec=0.05) for _ in iter(stop.is_set, True)])
    spinner.start()
    peer = subprocess.Popen([sys.executable, '-c', PEER, str(args.seconds * 2 + 10)], env=env)
    try:
        while pub.get_subscription_count() == 0 or 'msg' not in newest:
            time.sleep(0.05)
        for spin in (0.0, 0.0003):
            times = []

            def tick():
                start = time.perf_counter()
                pub.publish(msg)
                times.append(time.perf_counter() - start)

            late = run_deadlines(args.seconds, spin, tick)
            print(f'  with a reader and a 1 kHz stream, spin {spin * 1e6:3.0f} us:')
            print(f'    wake lateness                             {percentiles(late)}')
            print(f'    publish() to the reader                   '
                  f'{percentiles(np.array(times[100:]) * 1e6)}')
    finally:
        peer.kill()
        peer.wait()
        stop.set()
        spinner.join()
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
