"""Real-time factor of a lockstep run over ROS against the bare simulator loop.

The same peg scenario (default ``fig3b_random_pegs``) and controller (default
``config/controllers/fig10_three_windows.yaml``) four ways, each for ``--seconds`` of simulated
time at 1 kHz physics and a ``--rate`` Hz control tick:

* bare: the simulator alone, its joints commanded with the controller's nominal wave
  (computed beforehand), reading the joint state every tick;
* in-process: the simulator and ``ShapeController.step`` in one Python loop, no ROS;
* ROS lockstep, two processes: ``sim_bridge`` (mode lockstep) and ``controller`` (trigger
  feedback) as separate processes on a private domain;
* ROS lockstep, composed: the same two nodes, with the same arguments, in one
  ``node_container`` process (one context, one executor).

The ROS factors are the bridge's own (sim seconds over wall seconds from its first tick to
its last). The four cases run in turn, ``--rounds`` times; printed are every round's
factors, the best of each case and its ratio to the best bare loop, and the ratio to the bare
loop within each round with their median (the goal for the composed one is >= 75 %): this
machine's speed drifts by 10-30 % over a minute, so a ratio of cases measured seconds apart
is the steadier figure. Where the composed time goes:
``profile_composed.py``.
"""

import argparse
import os
from pathlib import Path
import re
from statistics import median
import sys
import time
from typing import List


from shape_compliance.ros_common.resources import config_dir
from shape_compliance.experiments.launch import (entry_command, private_ros_env,
                                                 process_domain, ProcessGroup)
from shape_compliance.control.factory import build_controller, with_defaults
from shape_compliance.ros_common.graph import (BRIDGE_COMMANDS_REMAP, compose, NodeEntry,
                                               simulation_graph)
from shape_compliance.params.files import read_parameter_file
from sim_bridge.plant.scenarios import load_scenario

CONFIG = Path(__file__).resolve().parents[1] / 'config'


def controller_params(path: Path) -> dict:
    """The factory keys of a controller YAML (the node-only keys left out)."""
    params = read_parameter_file(path)
    keys = with_defaults({})
    return {k: v for k, v in params.items() if k in keys}


def bare(scenario: str, params: dict, seconds: float, rate: float) -> float:
    """Real-time factor of the simulator alone."""
    sc = load_scenario(scenario)
    ctl = build_controller(params)
    dt = 1.0 / rate
    ticks = int(round(seconds * rate))
    commands = []
    for _ in range(ticks):
        commands.append(ctl.step(dt, None).command.copy())
    with sc.make_simulator() as sim:
        substeps = int(round(sim.config.physics_rate / rate))
        start = time.perf_counter()
        for cmd in commands:
            sim.set_command(cmd)
            sim.step(substeps)
            sim.joint_state()
        wall = time.perf_counter() - start
    return seconds / wall


def in_process(scenario: str, params: dict, seconds: float, rate: float) -> float:
    """Real-time factor of simulator + controller in one loop (no ROS)."""
    sc = load_scenario(scenario)
    ctl = build_controller(params)
    dt = 1.0 / rate
    with sc.make_simulator() as sim:
        substeps = int(round(sim.config.physics_rate / rate))
        ctl.start_from(sim.joint_state()[0])
        start = time.perf_counter()
        for _ in range(int(round(seconds * rate))):
            _, _, effort = sim.joint_state()
            sim.set_command(ctl.step(dt, effort).command)
            sim.step(substeps)
        wall = time.perf_counter() - start
    return seconds / wall


def lockstep_entries(scenario: str, config: Path, seconds: float, rate: float,
                     pose_rate: float) -> List[NodeEntry]:
    """Controller and bridge in lockstep, as graph entries (the controller first).

    The controller is the simulation graph's; the bridge runs the scenario alone (the graph's
    bridge file would change its plant against the bare loop's).
    """
    controller = next(e for e in simulation_graph(controller_config=str(config),
                                                  lockstep=True, control_rate=rate)
                      if e.key == 'controller')
    bridge = NodeEntry('sim_bridge', 'sim_bridge', 'sim_bridge',
                       remappings=(BRIDGE_COMMANDS_REMAP,),
                       parameters={'scenario': scenario, 'mode': 'lockstep',
                                   'duration': float(seconds), 'publish_rate': float(rate),
                                   'pose_rate': float(pose_rate), 'lockstep_timeout': 5.0,
                                   'wait_for_subscribers': 1})
    return [controller, bridge]


def over_ros(entries: List[NodeEntry], seconds: float, log_dir: Path,
             composed: bool) -> float:
    """Real-time factor the bridge reports for a lockstep run with the controller.

    :param entries: controller and bridge (:func:`lockstep_entries`).
    :param seconds: simulated seconds.
    :param log_dir: where the logs go.
    :param composed: both as nodes of one process (``node_container``), else one each.
    :return: the factor.
    """
    env = private_ros_env(process_domain())
    if composed:
        entries = [compose(entries)]
    with ProcessGroup(env, log_dir) as group:
        for entry in entries:
            group.start(entry.key, entry_command(entry, config_dir()))
        bridge = entries[-1].key
        code = group.wait(bridge, timeout=60 + 20 * seconds)
        group.stop([e.key for e in entries[:-1]])
        log = group.log(bridge)
    match = re.search(r'real-time factor ([0-9.]+)', log)
    if code != 0 or match is None:
        print(log, file=sys.stderr)
        raise SystemExit('the lockstep run failed')
    misses = re.search(r'(\d+) lockstep misses', log)
    if misses and misses.group(1) != '0':
        print(f'warning: {misses.group(1)} lockstep misses', file=sys.stderr)
    return float(match.group(1))


def add_run_arguments(parser: argparse.ArgumentParser) -> None:
    """The arguments of one lockstep run (also profile_composed's)."""
    parser.add_argument('--seconds', type=float, default=10.0, help='simulated s per case')
    parser.add_argument('--rate', type=float, default=200.0, help='control tick [Hz]')
    parser.add_argument('--pose-rate', type=float, default=50.0, help='/sim/body_poses [Hz]')
    parser.add_argument('--scenario', default='fig3b_random_pegs')
    parser.add_argument('--controller', type=Path,
                        default=CONFIG / 'controllers/fig10_three_windows.yaml')


def main() -> None:
    """Print the four real-time factors of every round, the best of each, and the ratios."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    add_run_arguments(parser)
    parser.add_argument('--rounds', type=int, default=5,
                        help='rounds of the four cases, in turn (the best of each is taken)')
    parser.add_argument('--logs', type=Path, default=Path('/tmp/bench_lockstep'))
    args = parser.parse_args()
    params = controller_params(args.controller)
    entries = lockstep_entries(args.scenario, args.controller, args.seconds, args.rate,
                               args.pose_rate)
    cases = (('bare simulator loop', lambda: bare(args.scenario, params, args.seconds,
                                                  args.rate)),
             ('in-process sim + control', lambda: in_process(args.scenario, params,
                                                             args.seconds, args.rate)),
             ('ROS lockstep, 2 processes', lambda: over_ros(
                 entries, args.seconds, args.logs / 'two_processes', composed=False)),
             ('ROS lockstep, composed', lambda: over_ros(
                 entries, args.seconds, args.logs / 'composed', composed=True)))
    # In turn, not one case after the other: this machine's speed drifts over a minute, and
    # the ratios are only fair between cases measured in the same minutes.
    rounds: List[List[float]] = []
    for i in range(max(1, args.rounds)):
        rounds.append([run() for _, run in cases])
        print(f'round {i + 1}: ' + ', '.join(f'{name} {rtf:.2f}' for (name, _), rtf in
                                             zip(cases, rounds[-1])), flush=True)
    best = [max(r[k] for r in rounds) for k in range(len(cases))]
    print(f'scenario {args.scenario}, {args.controller.name}, {args.seconds:g} s simulated, '
          f'1 kHz physics, {args.rate:g} Hz ticks, {os.cpu_count()} CPUs, {len(rounds)} rounds')
    print(f"{'':<26} {'best':>6}  {'best / best bare':>16}  {'median of the rounds':>20}  "
          'per round')
    for k, (name, _) in enumerate(cases):
        ratios = [r[k] / r[0] for r in rounds]
        cells = '' if k == 0 else (f'  {best[k] / best[0]:>16.1%}  {median(ratios):>20.1%}  '
                                   + ' '.join(f'{x:.1%}' for x in ratios))
        goal = '  (goal >= 75 %)' if k == len(cases) - 1 else ''
        print(f'{name:<26} {best[k]:6.2f}{cells}{goal}')


if __name__ == '__main__':
    main()
