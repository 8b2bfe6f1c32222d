"""Real-time factor of a lockstep run over ROS against the bare simulator loop.

The same peg scenario (default ``fig3b_random_pegs``) and controller (default
``config/fig10_three_windows.yaml``) three ways, each for ``--seconds`` of simulated time at
1 kHz physics and a ``--rate`` Hz control tick:

* bare: the simulator alone, its joints commanded with the controller's nominal wave
  (computed beforehand), reading the joint state every tick;
* in-process: the simulator and ``ShapeController.step`` in one Python loop, no ROS;
* ROS lockstep: ``sim_bridge`` (mode lockstep) and ``controller`` (trigger joint_states) as
  separate processes on a private domain; the factor is the bridge's own (sim seconds over
  wall seconds from its first tick to its last).

Prints the three factors and the ratio lockstep / bare (the goal is >= 0.75).
"""

import argparse
import os
from pathlib import Path
import re
import sys
import time

import yaml

from shape_compliance.experiments.launch import executable, private_ros_env, ProcessGroup
from shape_compliance.factory import build_controller, with_defaults
from sim_bridge.scenarios import load_scenario

CONFIG = Path(__file__).resolve().parents[1] / 'config'


def controller_params(path: Path) -> dict:
    """The factory keys of a controller YAML (the node-only keys left out)."""
    params = yaml.safe_load(path.read_text())['/shape_controller']['ros__parameters']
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


def over_ros(scenario: str, config: Path, seconds: float, rate: float, pose_rate: float,
             log_dir: Path) -> float:
    """Real-time factor the bridge reports for a lockstep run with the controller."""
    env = private_ros_env(40 + os.getpid() % 50)
    with ProcessGroup(env, log_dir) as group:
        group.start('controller', [executable('controller'), '--ros-args', '--params-file',
                                   str(config), '-p', 'use_sim_time:=true',
                                   '-p', 'trigger:=joint_states', '-p', f'rate:={rate}'])
        group.start('sim_bridge', [executable('sim_bridge'), '--ros-args',
                                   '-p', f'scenario:={scenario}', '-p', 'mode:=lockstep',
                                   '-p', f'duration:={seconds}', '-p', f'publish_rate:={rate}',
                                   '-p', f'pose_rate:={pose_rate}',
                                   '-p', 'lockstep_timeout:=5.0',
                                   '-p', 'wait_for_subscribers:=1'])
        code = group.wait('sim_bridge', timeout=60 + 20 * seconds)
        group.stop(['controller'])
        log = group.log('sim_bridge')
    match = re.search(r'real-time factor ([0-9.]+)', log)
    if code != 0 or match is None:
        print(log, file=sys.stderr)
        raise SystemExit('the lockstep run failed')
    misses = re.search(r'(\d+) lockstep misses', log)
    if misses and misses.group(1) != '0':
        print(f'warning: {misses.group(1)} lockstep misses', file=sys.stderr)
    return float(match.group(1))


def main() -> None:
    """Print the three real-time factors and the ratio."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seconds', type=float, default=10.0, help='simulated s per case')
    parser.add_argument('--rate', type=float, default=200.0, help='control tick [Hz]')
    parser.add_argument('--pose-rate', type=float, default=50.0, help='/sim/body_poses [Hz]')
    parser.add_argument('--scenario', default='fig3b_random_pegs')
    parser.add_argument('--controller', type=Path,
                        default=CONFIG / 'fig10_three_windows.yaml')
    parser.add_argument('--logs', type=Path, default=Path('/tmp/bench_lockstep'))
    args = parser.parse_args()
    params = controller_params(args.controller)
    rtf_bare = bare(args.scenario, params, args.seconds, args.rate)
    rtf_proc = in_process(args.scenario, params, args.seconds, args.rate)
    rtf_ros = over_ros(args.scenario, args.controller, args.seconds, args.rate,
                       args.pose_rate, args.logs)
    print(f'scenario {args.scenario}, {args.controller.name}, {args.seconds:g} s simulated, '
          f'1 kHz physics, {args.rate:g} Hz ticks, {os.cpu_count()} CPUs')
    print(f'bare simulator loop      real-time factor {rtf_bare:6.2f}')
    print(f'in-process sim + control real-time factor {rtf_proc:6.2f}')
    print(f'ROS lockstep (2 procs)   real-time factor {rtf_ros:6.2f}')
    print(f'ratio lockstep / bare    {rtf_ros / rtf_bare:6.1%}  (goal >= 75 %)')


if __name__ == '__main__':
    main()
