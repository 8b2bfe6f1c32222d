"""A bridge restarted N times under a running controller: how soon the commands follow.

The controller (``--controller-config``, default the nine-window Fig. 10 controller, on sim
time) runs throughout. Each run SIGKILLs the realtime bridge (``--bridge-config``, default
config/bridge/sim_snake.yaml), waits ``--gap`` and starts a new one, whose sim time starts at 0
again. Reported per run and as p50/p95 [s]: the new bridge's start (spawn to its first joint
state, as this process sees it), and the figure of the goal (p95 <= 0.5 s): the wall time
from the bridge's first joint state to the first command it receives, as the bridge logs it.
Beside it, the same delay as an independent subscriber here sees it (first joint state of
the new run to the first command stamped in it); each subscriber discovers the new bridge
in its own time, so that figure mixes two discoveries (and is missing where this process
found the commands first).

Usage: python bench/bench_restart.py [--runs 10] [--gap 1.0]
"""

import argparse
import os
from pathlib import Path
import re
import signal
import sys
import tempfile
import time
from typing import List, Tuple

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from bench_startup import COMMANDS, percentile  # noqa: E402

FIRST = re.compile(r'first command ([\d.]+) s after the first joint state')


def main() -> int:
    """Run the benchmark and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--runs', type=int, default=10)
    parser.add_argument('--gap', type=float, default=1.0,
                        help='seconds between a kill and the next start')
    parser.add_argument('--timeout', type=float, default=60.0)
    parser.add_argument('--bridge-config', default=str(REPO / 'config' / 'bridge/sim_snake.yaml'))
    parser.add_argument('--controller-config',
                        default=str(REPO / 'config' / 'controllers/fig10_nine_windows.yaml'))
    args = parser.parse_args()

    from shape_compliance.experiments.launch import (executable, private_ros_env,
                                                     process_domain, ProcessGroup, wait_for)
    from shape_compliance.ros_common.spin import spin_in_background
    env = private_ros_env(process_domain())
    os.environ.update({k: env[k] for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')})
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState

    def stamp(msg) -> float:
        return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec

    states: List[Tuple[float, float]] = []
    commands: List[Tuple[float, float]] = []
    # The bridge's command topic is neutral (issue 23): remapped here as the graph does.
    bridge = [executable('sim_bridge'), '--ros-args', '--params-file', args.bridge_config,
              '-r', 'joint_commands:=shape_controller/joint_commands']
    starts, delays, bridge_side = [], [], []
    with tempfile.TemporaryDirectory() as logs, ProcessGroup(env, Path(logs)) as group:
        rclpy.init()
        node = rclpy.create_node('bench_restart')
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        node.create_subscription(JointState, '/joint_states',
                                 lambda m: states.append((time.monotonic(), stamp(m))), qos)
        node.create_subscription(JointState, COMMANDS,
                                 lambda m: commands.append((time.monotonic(), stamp(m))), qos)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        stop_spinning = spin_in_background(executor)
        try:
            proc = group.start('bridge0', bridge)
            group.start('controller', [executable('controller'), '--ros-args',
                                       '--params-file', args.controller_config,
                                       '-p', 'use_sim_time:=true'])
            if not wait_for(lambda: len(commands) > 10, args.timeout):
                print('no command:\n' + group.log('controller') + group.log('bridge0'))
                return 1
            for run in range(1, args.runs + 1):
                time.sleep(2.0)   # some run time in sim time before the restart
                last = commands[-1][1]
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
                time.sleep(args.gap)
                seen_states, seen_commands = len(states), len(commands)
                spawned = time.monotonic()
                proc = group.start(f'bridge{run}', bridge)

                def new(items, seen):
                    return next((t for t, s in items[seen:] if s < last), None)

                name = f'bridge{run}'
                if not wait_for(lambda: FIRST.search(group.log(name)), args.timeout, 0.01):
                    print(f'run {run}: no command reached the bridge:\n' + group.log(name))
                    continue
                wait_for(lambda: new(commands, seen_commands) is not None, 5.0, 0.002)
                bridge_side.append(float(FIRST.search(group.log(name)).group(1)))
                first_state = new(states, seen_states)
                first_command = new(commands, seen_commands)
                text = f'run {run}: first command {bridge_side[-1]:.3f} s after the first ' \
                    'joint state (bridge)'
                if first_state is not None:
                    starts.append(first_state - spawned)
                    text += f', bridge start {starts[-1]:.3f} s'
                    if first_command is not None:
                        delays.append(first_command - first_state)
                        text += f', {delays[-1]:.3f} s as seen here'
                print(text, flush=True)
        finally:
            stop_spinning()
            executor.shutdown()
            node.destroy_node()
            rclpy.shutdown()
    print(f'\nbridge restarted {args.runs} times under the controller '
          f'({os.path.basename(args.controller_config)}, sim time), {os.cpu_count()} cores, '
          f'load average {os.getloadavg()[0]:.1f} at the end')
    for name, values in (('first joint state to first command (bridge)', bridge_side),
                         ('the same as seen here', delays),
                         ('bridge start to its first joint state', starts)):
        print(f'  {name:<46} p50 {percentile(values, 50):7.3f}  p95 '
              f'{percentile(values, 95):7.3f} s  ({len(values)} runs)')
    print('  goal: first command p95 <= 0.5 s after the first joint state')
    return 0


if __name__ == '__main__':
    sys.exit(main())
