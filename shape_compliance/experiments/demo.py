"""The README's main job: the snake crossing a randomised peg array, through the real nodes.

One trial of the Fig. 10 protocol (config/experiments/fig10.yaml): the SEA snake on an
isotropic low-friction floor, so that the pegs are its only propulsion, under windowed shape
compliance (default: nine travelling activation windows, ``config/fig10_nine_windows.yaml``).
First the controller's friction offset F_offset is measured in a short free run without pegs
(in this process, as the protocol does once per controller); then recorder, controller and
PyBullet bridge run as separate processes on a private ROS domain in lockstep, and the bag is
read back for the plot: the peg array seen from above with the body every few seconds and
the head's path, and the window amplitudes sigma_d against their nominal values.
"""

import argparse
from datetime import datetime
from pathlib import Path
import sys
from typing import Any, Mapping, Optional, Sequence

import numpy as np
import yaml

from shape_compliance.experiments import fig10
from shape_compliance.experiments.configs import controller_dict, experiment_config
from shape_compliance.experiments.plotting import pyplot, save_figure
from shape_compliance.experiments.lockstep import run_fast
from shape_compliance.experiments.node_runs import default_domain, run_spec
from shape_compliance.experiments.run_spec import RunSpec
from shape_compliance.experiments.trace import Trace
from shape_compliance.factory import DEFAULTS
from shape_compliance.recording.bag_reader import read_bag

CONTROLLER = 'fig10_nine_windows'
COMMANDS = '/shape_controller/joint_commands'


def calibrated_controller(name: str, cfg: Mapping[str, Any]) -> dict:
    """The controller's factory keys with F_offset measured in free locomotion.

    :param name: controller config stem (one of the Fig. 10 controllers or any config).
    :param cfg: the Fig. 10 experiment config (floor, rates, calibration periods).
    :return: the keys, ``friction_offset`` set where the controller takes a force.
    """
    params = controller_dict(name)
    if not fig10.needs_offset(params, cfg):
        return params
    trace = run_fast(fig10.calibration_spec({'label': name, 'config': name}, params, cfg))
    return dict(params, friction_offset=fig10.offset_from_trace(trace, params, cfg))


def bad_commands(bag: Path, limit: float) -> int:
    """Commands in the bag with a non-finite value or beyond the joint position limit.

    :param bag: the bag directory.
    :param limit: joint position limit [rad].
    :return: how many.
    """
    bad = 0
    for _, msg, _ in read_bag(bag, [COMMANDS]):
        q = np.asarray(msg.position, dtype=float)
        bad += int(not np.all(np.isfinite(q)) or np.any(np.abs(q) > limit + 1e-9))
    return bad


def plot(trace: Trace, spec: RunSpec, path: Path,
         snapshots: Sequence[float] = ()) -> Path:
    """Top view of the crossing and the window amplitudes.

    :param trace: the run (read from its bag).
    :param spec: the trial spec (pegs, hull).
    :param path: PNG to write.
    :param snapshots: times [s] at which to draw the body (default every 10 s).
    :return: `path`.
    """
    plt = pyplot()
    fig, (ax, ax_a) = plt.subplots(2, 1, figsize=(8, 8), gridspec_kw={'height_ratios': [3, 2]})
    pegs = np.asarray(yaml.safe_load(spec.bridge['pegs']), dtype=float)
    for x, y, r in pegs:
        ax.add_patch(plt.Circle((x, y), r, color='0.55', lw=0))
    hull = np.asarray(spec.stop.hull)
    ax.plot(*np.vstack([hull, hull[:1]]).T, color='0.7', ls='--', lw=1, label='peg hull')
    end = float(trace.pose_t[-1])
    times = snapshots or np.arange(0.0, end + 1e-9, 10.0)
    colours = plt.cm.viridis(np.linspace(0, 1, len(times)))
    for t, colour in zip(times, colours):
        k = int(np.searchsorted(trace.pose_t, t).clip(0, len(trace.pose_t) - 1))
        body = trace.positions[k]
        ax.plot(body[:, 0], body[:, 1], '-o', color=colour, ms=3, lw=2,
                label=f't = {trace.pose_t[k]:.0f} s')
        ax.plot(body[0, 0], body[0, 1], 'o', color=colour, ms=6)
    ax.plot(trace.positions[:, 0, 0], trace.positions[:, 0, 1], color='C3', lw=0.8,
            label='head path')
    ax.set_aspect('equal')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.legend(loc='upper left', fontsize=7, ncol=2)
    ax.set_title(f"{spec.variant} crossing a randomised peg array (seed {spec.seed}), "
                 'recorded through the nodes', fontsize=10)
    for i, name in enumerate(trace.names):
        ax_a.plot(trace.t, trace.desired[:, i], lw=1, label=name)
    ax_a.plot(trace.t, trace.nominal[:, 0], 'k--', lw=1, label='nominal')
    ax_a.set_xlabel('time [s]')
    ax_a.set_ylabel(r'window amplitudes $\sigma_d$ [rad]')
    ax_a.grid(True, alpha=0.3)
    ax_a.legend(loc='lower left', fontsize=7, ncol=5)
    fig.tight_layout()
    return save_figure(fig, path)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the showcase.

    :param argv: command line (default sys.argv[1:]).
    :return: 0 when every process exited cleanly, the snake made progress through the pegs
        and no recorded command was non-finite or beyond its limit; 1 otherwise, 2 on bad use.
    """
    parser = argparse.ArgumentParser(prog='demo', description=__doc__.split('\n\n')[0])
    parser.add_argument('--output', type=Path, help='run directory (default runs/demo-<time>)')
    parser.add_argument('--controller', default=CONTROLLER,
                        help=f'controller config in config/ (default {CONTROLLER})')
    parser.add_argument('--seed', type=int, default=0, help='peg layout and start pose')
    parser.add_argument('--duration', type=float, default=40.0,
                        help='simulated seconds (the trial may end earlier, at the hull)')
    parser.add_argument('--domain-id', type=int, default=None)
    args = parser.parse_args(argv)
    if not 1.0 <= args.duration <= 600.0:
        parser.error('--duration must be within [1, 600] s')

    out = (args.output or Path('runs') / f'demo-{datetime.now():%Y%m%d-%H%M%S}').resolve()
    if out.exists() and any(out.iterdir()):
        print(f'error: {out} exists and is not empty', file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    cfg = experiment_config('fig10')
    cfg['duration'] = float(args.duration)
    print(f'measuring F_offset of {args.controller} in free locomotion (no pegs) ...',
          flush=True)
    params = calibrated_controller(args.controller, cfg)
    entry = {'label': args.controller.replace('fig10_', '').replace('_', ' '),
             'config': args.controller}
    spec = fig10.trial_spec(entry, params, cfg, args.seed, 0)
    domain = args.domain_id if args.domain_id is not None else default_domain()
    pegs = len(yaml.safe_load(spec.bridge['pegs']))
    print(f'running {args.duration:g} s through recorder, controller and sim_bridge on ROS '
          f'domain {domain} (lockstep), {pegs} pegs ...', flush=True)
    trace = run_spec(spec, out, domain)
    codes = trace.meta['codes']
    metric = fig10.trial_metric(trace.pose_t, trace.positions[:, 0, :2],
                                float(params.get('temporal_frequency', 1.0)),
                                float(trace.meta['duration']),
                                bool(trace.meta.get('stopped_early', False)))
    bag = Path(trace.meta['bag'])
    bad = bad_commands(bag, float(params.get('joint_position_limit',
                                             DEFAULTS['joint_position_limit'])))
    png = plot(trace, spec, out / 'demo_crossing.png')
    ended = 'left the pegs\' hull' if metric.exited else 'time limit'
    print(f'{metric.duration:.1f} s simulated ({ended}) in {trace.meta["wall"]:.1f} s wall; '
          f'head travelled {metric.distance:.2f} m (net {metric.displacement:.2f} m): '
          f'{metric.cycles_per_metre:.2f} cycles per metre')
    print(f'commands non-finite or beyond the limit: {bad}; exit codes {codes}')
    print(f'bag:  {bag}')
    print(f'plot: {png}')
    ok = all(c == 0 for c in codes.values()) and bad == 0 and metric.displacement > 0.1
    print('crossing done' if ok else 'crossing FAILED')
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
