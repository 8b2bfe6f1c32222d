"""The README's main job: what compliance buys a snake crossing a peg array, through the nodes.

One layout of the Fig. 10 protocol (config/experiments/fig10.yaml): the SEA snake on an
isotropic low-friction floor, so that the pegs are its only propulsion. The same seeded
layout and start pose are crossed twice: under windowed shape compliance (default: nine
travelling activation windows, ``config/controllers/fig10_nine_windows.yaml``) and under the
same gait held rigid (compliance off: F_sigma = 0, the nominal shape commanded). First the
compliant controller's friction offset F_offset is measured in a short free run without pegs
(in this process, as the protocol does once per controller); then each crossing runs recorder,
controller and PyBullet bridge as separate processes on a private ROS domain in lockstep
(``--composed``: controller and bridge as nodes of one process, ``node_container``), and the
bags are read back for the plot: the peg array from above with both head paths and
both bodies at the end, the distance of each, and the compliant window amplitudes sigma_d
against their nominal values.

The default layout is seed 0: trial 0 of the documented Fig. 10 protocol, the first of its
layouts, fixed before any crossing was run (``--seed`` picks another).

``--foxglove [HOST:]PORT`` also runs the ``foxglove_view`` node on the crossings' domain for
the whole demo, so that Foxglove shows both crossings live (on 127.0.0.1 unless a host is
named; see the node for what serving other hosts exposes).
"""

import argparse
import contextlib
from datetime import datetime
from dataclasses import replace
from pathlib import Path
import sys
from typing import Any, Mapping, Optional, Sequence, Tuple

import numpy as np
import yaml

from shape_compliance.experiments.figures import fig10
from shape_compliance.experiments.configs import controller_dict, experiment_config
from shape_compliance.experiments.launch import executable, lease_domain, private_ros_env, \
    ProcessGroup, wait_for
from shape_compliance.experiments.plotting import pyplot, save_figure
from shape_compliance.experiments.lockstep import run_fast
from shape_compliance.experiments.node_runs import run_spec
from shape_compliance.experiments.run_spec import RunSpec
from shape_compliance.experiments.trace import ShortRecording, Trace
from shape_compliance.control.factory import DEFAULTS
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
         rigid: Optional[Tuple[Trace, 'fig10.TrialMetric']] = None,
         metric: Optional['fig10.TrialMetric'] = None) -> Path:
    """Top view of both crossings and the compliant window amplitudes.

    :param trace: the compliant run (read from its bag).
    :param spec: the trial spec (pegs, hull).
    :param path: PNG to write.
    :param rigid: the rigid run and its metric, drawn beside the compliant one.
    :param metric: the compliant run's metric (for the legend).
    :return: `path`.
    """
    plt = pyplot()
    fig, (ax, ax_a) = plt.subplots(2, 1, figsize=(8, 8), gridspec_kw={'height_ratios': [3, 2]})
    pegs = np.asarray(yaml.safe_load(spec.bridge['pegs']), dtype=float)
    for x, y, r in pegs:
        ax.add_patch(plt.Circle((x, y), r, color='0.6', lw=0))
    hull = np.asarray(spec.stop.hull)
    ax.plot(*np.vstack([hull, hull[:1]]).T, color='0.7', ls='--', lw=1, label='peg hull')
    start = trace.positions[0]
    ax.plot(start[:, 0], start[:, 1], '-', color='0.3', lw=3, alpha=0.6, label='start')
    runs = [('compliant', trace, metric, 'C3', '-')]
    if rigid is not None:
        runs.append(('rigid (compliance off)', rigid[0], rigid[1], 'C0', '--'))
    for name, run, m, colour, style in runs:
        text = name if m is None else (f'{name}: {m.distance:.2f} m in {m.duration:.0f} s, '
                                       f'{m.cycles_per_metre:.2f} cycles/m')
        ax.plot(run.positions[:, 0, 0], run.positions[:, 0, 1], color=colour, lw=1,
                ls=style, label=f'head path, {text}')
        end = run.positions[-1]
        ax.plot(end[:, 0], end[:, 1], marker='o', color=colour, ms=3, lw=2, ls=style)
        ax.plot(end[0, 0], end[0, 1], 'o', color=colour, ms=7)
    ax.set_aspect('equal')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.legend(loc='upper left', fontsize=7)
    ax.set_title(f'{spec.variant}, compliant and rigid, same peg array (seed {spec.seed}), '
                 'through the nodes; bodies at the end', fontsize=9)
    for i, name in enumerate(trace.names):
        ax_a.plot(trace.t, trace.desired[:, i], lw=1, label=name)
    ax_a.plot(trace.t, trace.nominal[:, 0], 'k--', lw=1, label='nominal (= rigid)')
    ax_a.set_xlabel('time [s]')
    ax_a.set_ylabel(r'compliant window amplitudes $\sigma_d$ [rad]')
    ax_a.grid(True, alpha=0.3)
    ax_a.legend(loc='lower left', fontsize=7, ncol=5)
    fig.tight_layout()
    return save_figure(fig, path)


def _metric(trace: Trace, params: Mapping[str, Any]) -> 'fig10.TrialMetric':
    trace.require('demo metric', control=2, poses=2)
    return fig10.trial_metric(trace.pose_t, trace.positions[:, 0, :2],
                              float(params.get('temporal_frequency', 1.0)),
                              float(trace.meta['duration']),
                              bool(trace.meta.get('stopped_early', False)))


def _cross(spec: RunSpec, rigid_spec: RunSpec, out: Path, domain: int,
           params: Mapping[str, Any], limit: float, pegs: int, duration: float,
           watchers: int = 0, composed: bool = False) -> dict:
    """Run the compliant and the rigid crossing through the nodes; their traces and metrics."""
    results = {}
    how = 'composed in one process' if composed else 'each a process'
    for name, run, run_dir in (('compliant', spec, out), ('rigid', rigid_spec, out / 'rigid')):
        print(f'{name}: running {duration:g} s through recorder, controller and sim_bridge '
              f'({how}) on ROS domain {domain} (lockstep), {pegs} pegs ...', flush=True)
        trace = run_spec(run, run_dir, domain, watchers, composed)
        metric = _metric(trace, params)
        bag = Path(trace.meta['bag'])
        bad = bad_commands(bag, limit)
        ended = 'left the pegs\' hull' if metric.exited else 'time limit'
        print(f'{name}: {metric.duration:.1f} s simulated ({ended}) in '
              f'{trace.meta["wall"]:.1f} s wall; head travelled {metric.distance:.2f} m (net '
              f'{metric.displacement:.2f} m): {metric.cycles_per_metre:.2f} cycles per metre')
        print(f'{name}: commands non-finite or beyond the limit: {bad}; exit codes '
              f'{trace.meta["codes"]}; bag: {bag}')
        results[name] = (trace, metric, bad)
    return results


def start_live_view(address: Tuple[str, int], domain: int, log_dir: Path) -> ProcessGroup:
    """Start ``foxglove_view`` on `domain` and wait until it serves.

    :param address: (host, port) to listen on.
    :param domain: the crossings' ROS domain.
    :param log_dir: where its log goes.
    :return: the running group (stop it when done).
    :raises RuntimeError: when it does not start; with its log.
    """
    host, port = address
    group = ProcessGroup(private_ros_env(domain), log_dir)
    group.start('foxglove', [executable('foxglove_view'), '--ros-args',
                             '-p', f'address:={host}', '-p', f'port:={port}'])
    proc = group.procs['foxglove']
    wait_for(lambda: 'foxglove: serving' in group.log('foxglove') or proc.poll() is not None,
             30)
    if 'foxglove: serving' not in group.log('foxglove'):
        log = group.log('foxglove')
        group.stop()
        raise RuntimeError(f'foxglove_view did not start:\n{log}')
    return group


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
    parser.add_argument('--seed', type=int, default=0,
                        help='peg layout and start pose (default 0: trial 0 of the protocol)')
    parser.add_argument('--duration', type=float, default=40.0,
                        help='simulated seconds (the trial may end earlier, at the hull)')
    parser.add_argument('--domain-id', type=int, default=None)
    parser.add_argument('--composed', action='store_true',
                        help='controller and sim_bridge as nodes of one process '
                             '(node_container: one context, one executor)')
    parser.add_argument('--foxglove', metavar='[HOST:]PORT',
                        help='serve the crossings live to Foxglove (default host 127.0.0.1)')
    args = parser.parse_args(argv)
    if not 1.0 <= args.duration <= 600.0:
        parser.error('--duration must be within [1, 600] s')
    live_address = None
    if args.foxglove is not None:
        from shape_compliance.live.foxglove_server import parse_address
        try:
            live_address = parse_address(args.foxglove)
        except ValueError as exc:
            parser.error(f'--foxglove: {exc}')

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
    # The same layout, start pose and gait with compliance off (F_sigma = 0).
    rigid_spec = replace(spec, open_loop=True, label=f'{spec.label}-rigid')
    with contextlib.ExitStack() as held:
        # The live view and both crossings share one domain, leased for the whole run.
        domain = (args.domain_id if args.domain_id is not None
                  else held.enter_context(lease_domain()))
        pegs = len(yaml.safe_load(spec.bridge['pegs']))
        limit = float(params.get('joint_position_limit', DEFAULTS['joint_position_limit']))
        live = None
        if live_address is not None:
            try:
                live = start_live_view(live_address, domain, out / 'logs')
            except RuntimeError as exc:
                print(f'error: {exc}', file=sys.stderr)
                return 2
            served = live.log('foxglove').split('foxglove: serving ', 1)[1].split()[0]
            print(f'live view: open {served} in Foxglove (layout: foxglove/shape_compliance.json)',
                  flush=True)
        try:
            results = _cross(spec, rigid_spec, out, domain, params, limit, pegs, args.duration,
                             watchers=0 if live is None else 1, composed=args.composed)
        except ShortRecording as exc:
            print(f'error: {exc}', file=sys.stderr)
            return 1
        finally:
            if live is not None:
                live.stop()
        trace, metric, bad = results['compliant']
        rigid_trace, rigid_metric, rigid_bad = results['rigid']
        png = plot(trace, spec, out / 'demo_crossing.png', (rigid_trace, rigid_metric), metric)
        print(f'compliance: {metric.distance:.2f} m against {rigid_metric.distance:.2f} m rigid '
              f'({metric.cycles_per_metre:.2f} against {rigid_metric.cycles_per_metre:.2f} cycles '
              'per metre)')
        print(f'commands non-finite or beyond the limit: {bad + rigid_bad}')
        print(f'bag:  {out / "bag"} (rigid: {out / "rigid" / "bag"})')
        print(f'plot: {png}')
        codes = list(trace.meta['codes'].values()) + list(rigid_trace.meta['codes'].values())
        ok = all(c == 0 for c in codes) and bad + rigid_bad == 0 and metric.displacement > 0.1
        print('crossing done' if ok else 'crossing FAILED')
        return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
