"""The controller against a joint-state source in another process, at 1 kHz or any rate.

The source publishes sensor_msgs/JointState at ``--rate`` (wall clock), stamped with its send
time, and listens for the controller's commands and ShapeState: both carry the tick's stamp,
and ShapeState also the stamp of the joint state the tick integrated (`feedback_stamp`).
Figures:

- ticks on time: share of controller ticks that start within half a period of when due
  (the controller's own /diagnostics, `late_share`);
- period jitter p99: |period - nominal| (diagnostics);
- tick to published command p99: tick start to the command being handed to rmw
  (diagnostics, `compute_p99_us`; Float64MultiArray and ShapeState follow it);
- loop delay p99: a JointState leaving the source to the source receiving the first
  command computed from it;
- CPU share of the controller process (user + system time / wall time).

The controller's ``--trigger`` is ``timer`` (an rclpy timer in the executor), ``deadline`` (its
control thread on absolute deadlines) or ``feedback`` (a tick per arriving joint state: then
ticks on time and jitter are the source's and the transport's). The source is a stand-in with
no physics, so the figures are the controller's and the middleware's.

Usage: python bench/bench_control_loop.py [--seconds 20] [--rate 1000] [--trigger deadline]
"""

import argparse
import os
from pathlib import Path
import sys
import tempfile
import time

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from shape_compliance.experiments.launch import (executable, private_ros_env,  # noqa: E402
                                                 process_domain, ProcessGroup)
from shape_compliance.ros_common.spin import spin_in_background  # noqa: E402

NAMES = [f'joint_{i:02d}' for i in range(1, 19)]


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process [s]."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def main() -> int:
    """Run the benchmark and print its figures."""
    parser = argparse.ArgumentParser()
    parser.add_argument('--seconds', type=float, default=20.0)
    parser.add_argument('--rate', type=float, default=1000.0)
    parser.add_argument('--config',
                        default=str(REPO / 'config' / 'controllers' / 'fig10_nine_windows.yaml'))
    parser.add_argument('--priority', type=int, default=0,
                        help="the controller's thread_priority (SCHED_FIFO, 0: normal)")
    parser.add_argument('--trigger', default='timer', choices=('timer', 'deadline', 'feedback'))
    parser.add_argument('--spin-us', type=int, default=0,
                        help="the controller's deadline_spin_us (trigger deadline)")
    parser.add_argument('--set', action='append', default=[], metavar='NAME:=VALUE',
                        help='another controller parameter')
    args = parser.parse_args()

    env = private_ros_env(process_domain())
    os.environ.update({k: env[k] for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')})
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    from shape_compliance_msgs.msg import ShapeState

    with tempfile.TemporaryDirectory() as logs, ProcessGroup(env, Path(logs)) as group:
        proc = group.start('controller', [
            executable('controller'), '--ros-args', '--params-file', args.config,
            '-p', f'rate:={args.rate}', '-p', 'diagnostics_period:=1.0',
            '-p', 'feedback_timeout_periods:=50', '-p', f'thread_priority:={args.priority}',
            '-p', f'trigger:={args.trigger}', '-p', f'deadline_spin_us:={args.spin_us}',
            *[arg for value in args.set for arg in ('-p', value)]])
        rclpy.init()
        node = Node('bench_source')
        qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        pub = node.create_publisher(JointState, '/joint_states', qos)
        sent = {}
        command_at = {}      # tick stamp -> arrival of that tick's command
        integrated = {}      # tick stamp -> stamp of the joint state the tick integrated
        diagnostics = []

        def stamp_ns(stamp):
            return stamp.sec * 1_000_000_000 + stamp.nanosec

        def on_command(msg):
            command_at.setdefault(stamp_ns(msg.header.stamp), time.perf_counter())

        def on_state(msg):
            integrated.setdefault(stamp_ns(msg.header.stamp), stamp_ns(msg.feedback_stamp))

        node.create_subscription(JointState, '/shape_controller/joint_commands', on_command,
                                 qos)
        node.create_subscription(ShapeState, '/shape_controller/shape_state', on_state, qos)
        node.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 10)
        from rclpy.experimental import EventsExecutor
        executor = EventsExecutor()
        executor.add_node(node)
        stop_spinning = spin_in_background(executor)
        msg = JointState(name=NAMES, position=[0.0] * 18, velocity=[0.0] * 18,
                         effort=[0.1] * 18)
        period = 1.0 / args.rate
        while pub.get_subscription_count() == 0:
            time.sleep(0.05)
        warmup, start = 2.0, time.perf_counter()
        cpu0 = None
        k = 0
        while True:
            due = start + k * period
            now = time.perf_counter()
            if due > now:
                time.sleep(due - now)
            elapsed = time.perf_counter() - start
            if elapsed > warmup + args.seconds:
                break
            if cpu0 is None and elapsed >= warmup:
                cpu0, wall0, diag0 = cpu_seconds(proc.pid), time.perf_counter(), len(diagnostics)
            ns = time.time_ns()
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 1_000_000_000)
            if elapsed >= warmup:
                sent[ns] = time.perf_counter()
            pub.publish(msg)
            k += 1
        cpu = (cpu_seconds(proc.pid) - cpu0) / (time.perf_counter() - wall0)
        time.sleep(1.2)
        stop_spinning()
        window = diagnostics[diag0:] or diagnostics
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown()

    def values(array):
        return {kv.key: kv.value for kv in array.status[0].values}

    stats = [values(d) for d in window if d.status and 'late_share' in values(d)]
    # The first command computed from joint state k: the earliest tick that integrated k.
    first_reply = {}
    for tick, fed in sorted(integrated.items()):
        if fed in sent and fed not in first_reply and tick in command_at:
            first_reply[fed] = command_at[tick]
    delays = np.array([first_reply[k] - sent[k] for k in sent if k in first_reply]) * 1e6
    answered = len(delays) / max(len(sent), 1)
    late = max(float(s['late_share']) for s in stats) if stats else float('nan')
    jitter = max(float(s['jitter_p99_us']) for s in stats) if stats else float('nan')
    compute = max(float(s['compute_p99_us']) for s in stats) if stats else float('nan')
    rate = np.median([float(s['rate_hz']) for s in stats]) if stats else float('nan')
    # A timed loop waits up to one period for its tick; a tick per joint state does not.
    goal_delay = 1000.0 if args.trigger == 'feedback' else period * 1e6 + 500.0
    policy = f'SCHED_FIFO {args.priority}' if args.priority else 'normal scheduler'
    spin = f', spin {args.spin_us} us' if args.spin_us else ''
    extra = f', {" ".join(args.set)}' if args.set else ''
    print(f'controller at {args.rate:.0f} Hz, trigger {args.trigger}{spin}{extra}, '
          f'{os.path.basename(args.config)}, {args.seconds:.0f} s, {os.cpu_count()} cores, '
          f'{policy}')
    print(f'  loop rate (median of 1 s windows)    {rate:10.1f} Hz')
    print(f'  ticks on time (worst window)         {100 * (1 - late):10.2f} %   goal >= 99.9 %')
    print(f'  period jitter p99 (worst window)     {jitter:10.1f} us  goal <= 250 us')
    print(f'  tick to published command p99        {compute:10.1f} us  goal <= 200 us')
    if delays.size:
        print(f'  loop delay p50 / p99                 {np.median(delays):10.1f} / '
              f'{np.percentile(delays, 99):.1f} us  goal p99 <= {goal_delay:.0f} us')
    print(f'  joint states answered by a tick      {100 * answered:10.2f} %')
    print(f'  controller CPU share                 {100 * cpu:10.1f} % of one core')
    return 0


if __name__ == '__main__':
    sys.exit(main())
