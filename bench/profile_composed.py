"""Where the time of a composed lockstep run goes: one process, both nodes, timed by part.

The controller and the bridge of ``bench_lockstep`` (same scenario, controller, rates and
arguments, from :func:`bench_lockstep.lockstep_entries`) are built in this process on one
context and one EventsExecutor, as ``node_container`` builds them
(:func:`shape_compliance.ros_common.spin.run_nodes`). Before the run, the parts of a tick are
wrapped with a wall-clock accumulator: the simulator's step, joint-state read and command
write (what the bare loop does too), the controller's step, every ``publish`` of both nodes
by topic, the garbage collector's passes, and the subscription callbacks (their own Python,
the parts inside them out). What is left of the bridge's wall time (first tick to last) is
the executor's: taking and deserializing the messages and dispatching them. The wrappers
cost about a microsecond per call, which is in the figures.

``--skip TOPIC`` (repeatable) makes that topic's ``publish`` return at once: what a tick
would cost without it (e.g. the controller's telemetry at a decimation), measured, not
estimated.
"""

import argparse
from collections import defaultdict
import gc
import os
import re
import sys
import time
from typing import Callable, Dict, List

from bench_lockstep import add_run_arguments, lockstep_entries

from shape_compliance.ros_common.resources import config_dir
from shape_compliance.experiments.launch import private_ros_env, process_domain
from shape_compliance.ros_common.graph import COMPONENTS, ros_arguments
from shape_compliance.ros_common.container import load_class
from shape_compliance.ros_common.spin import run_nodes


class Timings:
    """Wall seconds and calls per part; a part's seconds are its own (nested parts out)."""

    def __init__(self) -> None:
        self.seconds: Dict[str, float] = defaultdict(float)
        self.calls: Dict[str, int] = defaultdict(int)
        self.running = False  # from the bridge's first tick on: what the wall time covers
        self._inner: List[float] = []  # per open part: the seconds of the parts inside it

    def wrap(self, part: str, fn: Callable, skip: bool = False) -> Callable:
        """`fn`, timed under `part` (a no-op when `skip`)."""
        clock = time.perf_counter
        seconds, calls, inner = self.seconds, self.calls, self._inner

        def timed(*args, **kwargs):
            inner.append(0.0)
            start = clock()
            try:
                return None if skip else fn(*args, **kwargs)
            finally:
                took = clock() - start
                nested = inner.pop()
                seconds[part] += took - nested
                calls[part] += 1
                if inner:
                    inner[-1] += took
        return timed


def time_gc(timings: Timings) -> None:
    """Account the cyclic garbage collector's passes under 'python gc' (by generation)."""
    clock = time.perf_counter
    started = [0.0]

    def callback(phase: str, info: dict) -> None:
        if phase == 'start':
            started[0] = clock()
            return
        if not timings.running:
            return
        part = f"python gc, generation {info['generation']}"
        timings.seconds[part] += clock() - started[0]
        timings.calls[part] += 1
    gc.callbacks.append(callback)


def instrument(node, timings: Timings, skip: List[str]) -> None:
    """Wrap the parts of `node` (the bridge or the controller) with `timings`."""
    for pub in node.publishers:
        topic = pub.topic_name
        pub.publish = timings.wrap(f'{node.get_name()} publish {topic}', pub.publish,
                                   topic in skip)
    for sub in node.subscriptions:
        # The executor looks the callback up for every message: its own Python is timed.
        sub.callback = timings.wrap(f'{node.get_name()} callback {sub.topic_name} (own)',
                                    sub.callback)
    sim = getattr(node, 'sim', None)
    if sim is not None:
        start = node.run.start

        def started() -> None:
            timings.running = True
            start()
        node.run.start = started
        timings.running = node.run.started
        run = node.run
        run.tick_state = timings.wrap('bridge: read and fault the tick state', run.tick_state)
        run._check_metrics = timings.wrap('bridge: peg metrics (every pose tick)',
                                          run._check_metrics)
        run.commands.match = timings.wrap('bridge: match the command', run.commands.match)
        node.joint_state = timings.wrap('bridge: fill the JointState', node.joint_state)
        node.tick = timings.wrap('bridge: clock and ground truth messages', node.tick)
        sim.step = timings.wrap('sim step (bare loop)', sim.step)
        sim.joint_state = timings.wrap('sim joint_state (bare loop)', sim.joint_state)
        sim.set_command = timings.wrap('sim set_command (bare loop)', sim.set_command)
    runtime = getattr(node, 'runtime', None)
    if runtime is not None:
        ctl = runtime.controller
        ctl.step = timings.wrap('controller step', ctl.step)


def echo_round_trip(ticks: int = 4000, joints: int = 18) -> float:
    """Wall seconds per lockstep round trip of two bare rclpy nodes in one process.

    The floor under the ROS part of a composed tick: one node publishes a JointState of
    `joints` and a /clock, the other takes the state and answers with a JointState, and the
    answer's callback sends the next; no physics, no control law.

    :param ticks: round trips.
    :param joints: joints in each message.
    :return: seconds per round trip.
    """
    import rclpy
    from rclpy.node import Node
    from rclpy.qos import QoSProfile
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    from shape_compliance.ros_common.spin import make_executor, StopFlag

    rclpy.init(args=['echo'])
    qos = QoSProfile(depth=10)
    sim, ctl = Node('echo_sim'), Node('echo_controller')
    names = [f'joint_{i:02d}' for i in range(joints)]
    values = [0.1 * i for i in range(joints)]
    state_pub = sim.create_publisher(JointState, 'joint_states', qos)
    clock_pub = sim.create_publisher(Clock, '/clock', qos)
    cmd_pub = ctl.create_publisher(JointState, 'joint_commands', qos)
    stop = StopFlag()
    count = [0]

    def tick() -> None:
        count[0] += 1
        if count[0] > ticks:
            stop.set()
            return
        state_pub.publish(JointState(name=names, position=values, velocity=values,
                                     effort=values))
        clock_pub.publish(Clock())

    ctl.create_subscription(JointState, 'joint_states', lambda m: cmd_pub.publish(
        JointState(name=names, position=list(m.position))), qos)
    ctl.create_subscription(Clock, '/clock', lambda m: None, qos)
    sim.create_subscription(JointState, 'joint_commands', lambda m: tick(), qos)
    executor = make_executor()
    executor.add_node(sim)
    executor.add_node(ctl)
    start = time.perf_counter()
    tick()
    while not stop:
        executor.spin_until_future_complete(stop.wake, timeout_sec=0.1)
    wall = time.perf_counter() - start
    executor.shutdown()
    ctl.destroy_node()
    sim.destroy_node()
    rclpy.try_shutdown()
    return wall / ticks


def main() -> None:
    """Run one composed lockstep run and print where its time went."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    add_run_arguments(parser)
    parser.add_argument('--skip', action='append', default=[], metavar='TOPIC',
                        help='do not publish this topic (resolved name)')
    parser.add_argument('--echo', action='store_true',
                        help='only the round trip of two bare nodes (the floor)')
    args = parser.parse_args()
    os.environ.update(private_ros_env(process_domain()))
    if args.echo:
        print(f'two bare nodes in one process, JointState + /clock out, JointState back: '
              f'{1e6 * echo_round_trip():.1f} us per round trip')
        return
    timings = Timings()
    nodes = []

    def builder(entry):
        cls = load_class(COMPONENTS[entry.executable])
        cli = ros_arguments(entry, entry.parameter_paths(config_dir()))

        def build(stop):
            node = cls(stop, cli_args=cli)
            instrument(node, timings, args.skip)
            nodes.append(node)
            return node
        return build

    entries = lockstep_entries(args.scenario, args.controller, args.seconds, args.rate,
                               args.pose_rate)
    summary = []

    def on_stop(built):
        summary.append(built[-1].summary())

    time_gc(timings)
    code = run_nodes([builder(e) for e in entries], ['profile_composed'], on_stop)
    if code != 0 or not summary:
        raise SystemExit(f'the run failed (exit code {code})')
    line = summary[0]
    wall = float(re.search(r'wall ([0-9.]+) s', line).group(1))
    rtf = float(re.search(r'real-time factor ([0-9.]+)', line).group(1))
    ticks = int(re.search(r'(\d+) ticks', line).group(1))
    print(line)
    print(f'composed, {ticks} ticks, wall {wall:.3f} s, real-time factor {rtf:.2f}, '
          f'{1e3 * wall / ticks:.3f} ms per tick' +
          (f", not publishing {', '.join(args.skip)}" if args.skip else ''))
    print(f"{'part':<52} {'calls/tick':>10} {'us/tick':>9} {'share':>7}")
    accounted = 0.0
    bare = 0.0
    for part, seconds in sorted(timings.seconds.items(), key=lambda kv: -kv[1]):
        accounted += seconds
        bare += seconds if '(bare loop)' in part else 0.0
        print(f'{part:<52} {timings.calls[part] / ticks:>10.2f} '
              f'{1e6 * seconds / ticks:>9.1f} {seconds / wall:>7.1%}')
    rest = wall - accounted
    print(f"{'executor: take, deserialize, dispatch (the rest)':<52} {'':>10} "
          f'{1e6 * rest / ticks:>9.1f} {rest / wall:>7.1%}')
    print(f'bare-loop parts {bare / wall:.1%} of the wall time: the most the composed run '
          f'can reach of the bare loop with these wrappers in')
    sys.stdout.flush()


if __name__ == '__main__':
    main()
