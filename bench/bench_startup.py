"""Start to first command: the controller started N times beside a running bridge.

A realtime bridge (``--bridge-config``, default config/bridge/sim_snake.yaml: 1 kHz physics, joint
states and /clock at 200 Hz) runs throughout. Each run starts the controller
(``--controller-config``, default the nine-window Fig. 10 controller, on sim time), waits for
its first command on /shape_controller/joint_commands as this process (an independent
subscriber) sees it, and SIGKILLs it, as an operator restarting it would; then it starts a
bare rclpy node (this file with ``--bare-node``: imports rclpy and JointState, subscribes to
/joint_states, publishes one JointState on the first it gets) the same way: the floor of what
any Python node pays here, measured in the same run, interleaved with the controller's runs
so both meet the same load.

Printed per process kind, p50 and p95 over the runs [s]: the phases each process reports of
itself (``StartupTimeline``: interpreter and imports, rclpy and node, parameters and
controller, entities, first joint state (discovery and matching included), first tick) and
the total seen here, from the spawn to the first command's arrival; then the controller's
p50 and p95 over the bare node's.

Usage: python bench/bench_startup.py [--runs 10] [--gap 1.0]
"""

import argparse
import os
from pathlib import Path
import re
import signal
import sys
import tempfile
import threading
import time
from typing import Dict, List

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

BARE_TOPIC = '/bench_startup/bare_command'
COMMANDS = '/shape_controller/joint_commands'
LINE = re.compile(r'first command ([\d.]+) s after the process started: (.*)$', re.M)


def bare_node() -> int:
    """The floor: a plain rclpy node that answers the first joint state, timed as ours are."""
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    imported = time.monotonic()
    from shape_compliance.ros_common.startup import process_started, StartupTimeline
    startup = StartupTimeline(process_started())
    startup.mark('interpreter and imports', imported)
    rclpy.init()
    node = rclpy.create_node('bench_bare_node')
    startup.mark('rclpy and node')
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    pub = node.create_publisher(JointState, BARE_TOPIC, qos)
    done = threading.Event()

    def on_joint_state(msg: JointState) -> None:
        # Like a controller, an answer to every joint state: one alone may find the bench's
        # subscription not yet matched.
        first = not done.is_set()
        if first:
            startup.mark('first joint state')
        pub.publish(JointState(header=msg.header, name=list(msg.name),
                               position=list(msg.position)))
        if first:
            startup.mark('first tick')
            print(startup.line('first command'), flush=True)
            done.set()

    node.create_subscription(JointState, '/joint_states', on_joint_state, qos)
    startup.mark('entities')
    while rclpy.ok():
        rclpy.spin_once(node, timeout_sec=0.1)
    return 0


def percentile(values: List[float], q: float) -> float:
    """Nearest-rank percentile (no interpolation: with 10 runs, p95 is the largest)."""
    ordered = sorted(values)
    if not ordered:
        return float('nan')
    rank = max(1, -(-len(ordered) * q // 100))
    return ordered[int(rank) - 1]


def main() -> int:
    """Run the benchmark and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--runs', type=int, default=10)
    parser.add_argument('--gap', type=float, default=1.0,
                        help='seconds between a kill and the next start')
    parser.add_argument('--timeout', type=float, default=30.0,
                        help='longest wait for one first command [s]')
    parser.add_argument('--bridge-config', default=str(REPO / 'config' / 'bridge/sim_snake.yaml'))
    parser.add_argument('--controller-config',
                        default=str(REPO / 'config' / 'controllers/fig10_nine_windows.yaml'))
    parser.add_argument('--baseline', metavar='DIR',
                        help='also start the controller from another tree (e.g. git archive '
                             'of an earlier commit), interleaved: its total only')
    parser.add_argument('--profile', metavar='XML',
                        help='also start the controller with this Fast DDS profile '
                             '(FASTRTPS_DEFAULT_PROFILES_FILE), interleaved')
    parser.add_argument('--bare-node', action='store_true', help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.bare_node:
        return bare_node()

    from shape_compliance.experiments.launch import (executable, private_ros_env,
                                                     process_domain, ProcessGroup, wait_for)
    from shape_compliance.ros_common.spin import spin_in_background
    env = private_ros_env(process_domain())
    os.environ.update({k: env[k] for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')})
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState

    controller = [executable('controller'), '--ros-args', '--params-file',
                  args.controller_config, '-p', 'use_sim_time:=true']
    kinds = {'controller': (controller, COMMANDS)}
    if args.baseline:
        # The console script's directory, not the working one, leads sys.path: PYTHONPATH wins
        # over the editable install.
        kinds['baseline'] = (['env', f'PYTHONPATH={Path(args.baseline).resolve()}',
                              *controller], COMMANDS)
    if args.profile:
        profile = Path(args.profile).resolve()
        kinds['profile'] = (['env', f'FASTRTPS_DEFAULT_PROFILES_FILE={profile}', *controller],
                            COMMANDS)
    kinds['bare rclpy node'] = ([sys.executable, str(Path(__file__).resolve()), '--bare-node'],
                                BARE_TOPIC)
    arrivals: Dict[str, List[float]] = {topic: [] for _, topic in kinds.values()}
    # Each first command is matched to the process that sent it by its start: one at a time.
    rows: Dict[str, List[Dict[str, float]]] = {kind: [] for kind in kinds}
    with tempfile.TemporaryDirectory() as logs, ProcessGroup(env, Path(logs)) as group:
        group.start('bridge', [executable('sim_bridge'), '--ros-args',
                               '-r', 'joint_commands:=shape_controller/joint_commands',
                               '--params-file',
                               args.bridge_config])
        rclpy.init()
        node = rclpy.create_node('bench_startup')
        qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        states = []
        node.create_subscription(JointState, '/joint_states', lambda m: states.append(1), qos)
        for topic in arrivals:
            node.create_subscription(JointState, topic,
                                     lambda m, t=topic: arrivals[t].append(time.monotonic()),
                                     qos)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        stop_spinning = spin_in_background(executor)
        try:
            if not wait_for(lambda: states, 60.0):
                print('the bridge published no joint state:\n' + group.log('bridge'))
                return 1
            for run in range(args.runs):
                for kind, (command, topic) in kinds.items():
                    name = f'{kind.split()[0]}{run}'
                    seen = len(arrivals[topic])
                    spawned = time.monotonic()
                    proc = group.start(name, command)
                    got = wait_for(lambda: len(arrivals[topic]) > seen, args.timeout, 0.002)
                    arrived = arrivals[topic][seen] if got else float('nan')
                    if kind != 'baseline':   # an earlier tree may not report its phases
                        wait_for(lambda: LINE.search(group.log(name)), 5.0)
                    os.killpg(proc.pid, signal.SIGKILL)
                    proc.wait()
                    row = phases(group.log(name))
                    row['seen here'] = arrived - spawned
                    rows[kind].append(row)
                    print(f'{name}: ' + ', '.join(f'{k} {v:.3f}' for k, v in row.items()),
                          flush=True)
                    time.sleep(args.gap)
        finally:
            stop_spinning()
            executor.shutdown()
            node.destroy_node()
            rclpy.shutdown()
    report(rows, args)
    return 0


def phases(log: str) -> Dict[str, float]:
    """The phases a process reported in its 'first command ...' line, and their total [s]."""
    found = LINE.search(log)
    if found is None:
        return {'reported total': float('nan')}
    row = {}
    for part in found.group(2).split(', '):
        name, _, seconds = part.rpartition(' ')[0].rpartition(' ')
        row[name] = float(seconds)
    row['reported total'] = float(found.group(1))
    return row


def report(rows: Dict[str, List[Dict[str, float]]], args) -> None:
    """Print p50 and p95 of every phase per kind, and the controller against the floor."""
    print(f'\nstart to first command, {args.runs} runs each, interleaved, beside a realtime '
          f'bridge ({os.path.basename(args.bridge_config)}), '
          f'{os.path.basename(args.controller_config)} on sim time, {os.cpu_count()} cores '
          f'(load average {os.getloadavg()[0]:.1f} at the end)')
    names: List[str] = []
    for kind_rows in rows.values():
        for row in kind_rows:
            names += [k for k in row if k not in names]
    kinds = list(rows)
    print(f'  {"phase [s]":<28}' + ''.join(f'{k + " p50":>22}{"p95":>8}' for k in kinds))
    for name in names:
        cells = ''
        for kind in kinds:
            values = [r[name] for r in rows[kind] if name in r and r[name] == r[name]]
            cells += (f'{percentile(values, 50):>22.3f}{percentile(values, 95):>8.3f}'
                      if values else f'{"-":>22}{"-":>8}')
        print(f'  {name:<28}{cells}')
    seen = {k: [r['seen here'] for r in rows[k] if r['seen here'] == r['seen here']]
            for k in kinds}
    floor = seen[kinds[-1]]
    for kind in kinds[:-1]:
        if seen[kind] and floor:
            print(f'  {kind} / bare node, seen here: p50 '
                  f'{percentile(seen[kind], 50) / percentile(floor, 50):.2f}, p95 '
                  f'{percentile(seen[kind], 95) / percentile(floor, 95):.2f}')
    print('  goal: controller p95 <= 1.0 s and <= 1.5 x the floor')


if __name__ == '__main__':
    sys.exit(main())
