"""The README's main job: the paper's Fig. 2 run through the real nodes.

Starts the PyBullet bridge (series-elastic snake), the shape controller and the recorder as
separate processes on a private ROS domain; the bridge holds a static serpenoid (omega = 0)
and from t = 1 s to 3.5 s pushes the crests of the wave toward the body's axis, flattening
it, as the paper's experimenter does. Whole-body amplitude compliance lowers A_d while the
push is on and restores it afterwards. At the end the bag and a PNG plot like Fig. 2 are
written and their paths printed.
"""

import argparse
from datetime import datetime
import os
from pathlib import Path
import sys
import time

import numpy as np
import yaml

from shape_compliance.experiments import fig2
from shape_compliance.experiments.launch import (executable, private_ros_env, ProcessGroup,
                                                 wait_for)
from shape_compliance.factory import build_controller, with_defaults

REPO_CONFIG = Path(__file__).resolve().parents[2] / 'config'


def config_dir() -> Path:
    """The package's config directory: the source tree's, else the installed share."""
    if REPO_CONFIG.is_dir():
        return REPO_CONFIG
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory('shape_compliance')) / 'config'


def controller_parameters(path: Path) -> dict:
    """The /shape_controller parameters of a config file."""
    with open(path, encoding='utf-8') as handle:
        return yaml.safe_load(handle)['/shape_controller']['ros__parameters']


def nominal_joint_positions(params: dict) -> list:
    """theta_0 = h(sigma_0) at phase 0 for a controller configuration."""
    keys = with_defaults({})
    ctl = build_controller({k: v for k, v in params.items() if k in keys})
    return [float(v) for v in ctl.nominal_command()]


def write_bridge_params(path: Path, args, initial: list) -> Path:
    """Bridge parameters for the Fig. 2 scenario."""
    # Crests of sin(1.5 s) on the in-plane joints lie near modules 4, 10 and 16. Balanced
    # pushes (no net force or yaw moment, like two hands) flatten the wave without
    # sliding the whole snake across the floor.
    pushes = [{'links': [3, 4, 5], 'start': args.push_start, 'end': args.push_end,
               'force': args.force, 'mode': 'flatten', 'ramp': 0.2, 'balance': True,
               'line': 'principal'},
              {'links': [9, 10, 11], 'start': args.push_start, 'end': args.push_end,
               'force': args.force, 'mode': 'flatten', 'ramp': 0.2, 'balance': True,
               'line': 'principal'},
              {'links': [15, 16, 17], 'start': args.push_start, 'end': args.push_end,
               'force': args.force, 'mode': 'flatten', 'ramp': 0.2, 'balance': True,
               'line': 'principal'}]
    # A generous lockstep timeout: on a loaded 2-core machine a late answer is not a fault.
    params = {'mode': 'realtime' if args.realtime else 'lockstep', 'lockstep_timeout': 5.0,
              'physics_rate': 1000.0, 'publish_rate': args.rate, 'duration': args.duration,
              'initial_joint_positions': initial, 'pushes': yaml.safe_dump(pushes),
              'gui': bool(args.gui), 'seed': args.seed,
              'snake': {'friction_mode': 'isotropic', 'friction': args.friction}}
    path.write_text(yaml.safe_dump({'/sim_bridge': {'ros__parameters': params}}))
    return path


def _wait_subscribed(group: ProcessGroup, topics: list, timeout: float = 20.0) -> None:
    lines = [f'subscribed to {t}' for t in topics]
    if not wait_for(lambda: all(line in group.log('recorder') for line in lines), timeout):
        print(f'warning: the recorder has not subscribed to all of {topics}', file=sys.stderr)


def main(argv=None) -> int:
    """Run the demo; exit code 0 when the run shows Fig. 2's behaviour."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--output', type=Path, help='run directory (default runs/fig2-<time>)')
    parser.add_argument('--config', type=Path, help='controller YAML (default fig2_whole_body)')
    parser.add_argument('--realtime', action='store_true',
                        help='pace the bridge by the wall clock instead of lockstep')
    parser.add_argument('--duration', type=float, default=7.0, help='simulated seconds')
    parser.add_argument('--push-start', type=float, default=1.0)
    parser.add_argument('--push-end', type=float, default=3.5)
    parser.add_argument('--force', type=float, default=8.0, help='push per module [N]')
    parser.add_argument('--friction', type=float, default=0.05,
                        help='isotropic ground friction (a smooth floor)')
    parser.add_argument('--rate', type=float, default=200.0, help='control rate [Hz]')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--gui', action='store_true', help='open the PyBullet GUI')
    parser.add_argument('--domain-id', type=int, default=None)
    args = parser.parse_args(argv)

    out = args.output or Path('runs') / f'fig2-{datetime.now():%Y%m%d-%H%M%S}'
    out = out.resolve()
    if out.exists() and any(out.iterdir()):
        print(f'error: {out} exists and is not empty', file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    config = args.config or config_dir() / 'fig2_whole_body.yaml'
    params = controller_parameters(config)
    bridge_yaml = write_bridge_params(out / 'sim_bridge.yaml', args,
                                      nominal_joint_positions(params))
    domain = args.domain_id if args.domain_id is not None else 30 + os.getpid() % 60
    bag = out / 'bag'
    topics = ['/joint_states', '/clock', '/shape_controller/shape_state',
              '/shape_controller/joint_commands', '/sim/body_poses', '/sim/external_force']
    sim_time = ['-p', 'use_sim_time:=true']
    trigger = 'timer' if args.realtime else 'joint_states'
    started = time.monotonic()
    with ProcessGroup(private_ros_env(domain), out / 'logs') as group:
        group.start('recorder', [executable('recorder'), '--ros-args', *sim_time,
                                 '-p', f'output:={bag}', '-p', f'topics:={topics}'])
        if not wait_for(lambda: bag.exists() or group.procs['recorder'].poll() is not None, 20):
            print('error: the recorder did not start', file=sys.stderr)
        if group.procs['recorder'].poll() is not None:
            print(group.log('recorder'), file=sys.stderr)
            return 1
        # The recorder takes the controller's topics before the bridge starts; the bridge
        # then waits for both to subscribe to /joint_states, so the bag starts at tick 0.
        group.start('controller', [executable('controller'), '--ros-args',
                                   '--params-file', str(config), *sim_time,
                                   '-p', f'trigger:={trigger}', '-p', f'rate:={args.rate}'])
        _wait_subscribed(group, [t for t in topics if t.startswith('/shape_controller')])
        group.start('sim_bridge', [executable('sim_bridge'), '--ros-args',
                                   '--params-file', str(bridge_yaml),
                                   '-p', 'wait_for_subscribers:=2'])
        print(f'running Fig. 2 on ROS domain {domain} '
              f"({'real time' if args.realtime else 'lockstep'}), {args.duration:.1f} s ...",
              flush=True)
        code = group.wait('sim_bridge', timeout=max(120.0, 20 * args.duration))
        codes = group.stop(['controller', 'recorder'])
        if code is None:
            group.stop(['sim_bridge'])
            print('error: the bridge did not finish in time; logs in ' + str(out / 'logs'),
                  file=sys.stderr)
            return 1
    wall = time.monotonic() - started
    failed = {n: c for n, c in {**codes, 'sim_bridge': code}.items() if c != 0}
    if failed:
        print(f'warning: exit codes {failed}; logs in {out / "logs"}', file=sys.stderr)
    result = fig2.analyse(bag, args.push_start, args.push_end)
    png = fig2.plot(result, out / 'fig2_amplitude.png')
    recovery = 'never' if result.recovered_at is None else \
        f'{result.recovered_at - result.push_end:.2f} s after release'
    print(f'A_0 = {np.median(result.nominal):.3f} rad, lowest A_d during the push = '
          f'{result.min_during_push:.3f} rad ({100 * result.drop:.1f} % below nominal), '
          f'back within 5 %: {recovery}')
    print(f'messages: {sum(result.messages.values())} on {len(result.messages)} topics, '
          f'non-finite: {sum(result.non_finite.values())}; wall time {wall:.1f} s')
    print(f'bag:  {bag}')
    print(f'plot: {png}')
    ok = result.passed()
    print('Fig. 2 behaviour reproduced' if ok else 'Fig. 2 behaviour NOT reproduced')
    return 0 if ok and not failed else 1


if __name__ == '__main__':
    sys.exit(main())
