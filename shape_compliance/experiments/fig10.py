"""Fig. 10 (Section VI): six controllers traversing a randomised peg array, cycles per metre.

Protocol (every number in config/experiments/fig10.yaml; see docs/results/README.md, Fig. 10):

* **Robot and floor.** The 18-module SEA snake on an isotropic low-friction floor (the
  paper's braided sleeve), so that the pegs are its only propulsion; the pegs have the same
  low friction against the body.
* **Start pose.** The controller's nominal shape at phase 0, placed with
  :func:`sim_bridge.plant.snake.centred_base_pose`: the body's principal axis along a heading drawn
  uniformly within +-``yaw_jitter`` of +x, head in front, the centroid uniformly within
  +-``shift`` of the origin in x and y; from the trial seed.
* **Peg array.** Vertical cylinders of radius ``radius`` with centres drawn uniformly in
  the rectangle ``x in [-back, front]``, ``y in [-half_width, half_width]`` (centroid at the
  origin, principal axis along +x before the per-trial rotation) by random sequential
  addition (:func:`sim_bridge.plant.scenarios.random_peg_array`): a candidate is kept when its
  surface is at least ``min_gap`` from every kept peg's and at least ``keep_out_gap`` from
  the body's surface in the start pose; candidates are drawn until ``density`` x area pegs
  are kept or ``max_tries`` candidates in a row were rejected. The layout comes from the
  trial seed.
* **Trial.** Lockstep control at ``control_rate`` with physics at ``physics_rate``; a trial
  ends after ``duration`` or at the first pose sample (50 Hz) at which the front half of the
  robot (the centroid of modules 1-9, see
  :func:`sim_bridge.metrics.front_half_outside`) lies outside the convex
  hull of the peg centres.
* **Trials.** ``trials`` per controller; trial i of every controller uses seed
  ``seed + i`` for layout and start pose, so the controllers meet the same five arrays.
* **Controllers.** config/controllers/fig10_*.yaml, constants fixed across trials. F_offset is
  calibrated once per controller, not per trial: a free-locomotion run (same floor, no pegs,
  the nominal gait played open loop) records J^T tau_ext, whose mean over whole wave periods
  after the first (:class:`shape_compliance.control.forcing.OffsetEstimator`) becomes
  ``friction_offset``. The plain CPG has no force input and needs none.
* **Metric.** cycles per metre = N / D. N = omega T / (2 pi), the number of periods of the
  nominal wave in the trial's duration T: each period one nominal wavelength passes every
  point of the body from head to tail (a single crest needs eta = 1.5 periods to travel the
  whole body; that definition would divide every value by 1.5). D = the length of the path
  of the head module's centre after a moving average over one wave period (2 pi / omega),
  which removes the head's side-to-side swing and keeps its progress, so that thrashing in
  place scores high and smooth travel low, as the paper intends. The raw arc length of the
  head and the net displacement are reported alongside.
* **Statistics** (``statistics`` in the config; :mod:`shape_compliance.experiments.statistics`).
  Per controller the median and the geometric mean with seeded bootstrap intervals and the
  share of trials that left the hull with a Wilson interval; per pair of controllers, on the
  layouts both ran, the wins, ties and losses and the Wilcoxon signed-rank test of the paired
  log ratios (``fig10_pairs_<mode>.csv``). The paper's claims (``claims``) are chains of
  links "a beats b"; every link's two-sided p-value is Holm-corrected over all links of all
  claims, and a link is *supported* (the correction rejects and the data lean its way), *not
  supported* (it rejects the other way) or *undecided*; a claim is supported when every link
  is, not supported when any link is, else undecided.
"""

from dataclasses import dataclass
import math
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
import yaml

from shape_compliance.experiments import statistics as st
from shape_compliance.experiments.configs import controller_dict, with_plant
from shape_compliance.experiments.controlled import flattening_compliance, matched, \
    rigid_twin, scaled_compliance, sign_flips
from shape_compliance.experiments.plotting import pyplot, save_figure
from shape_compliance.experiments.run_spec import HullExit, RunSpec
from shape_compliance.experiments.trace import ShortRecording, Trace
from shape_compliance.control.factory import build_controller
from sim_bridge.metrics import (arc_length_travelled, convex_hull, cycles_per_metre,
                                FRONT_BODIES, wave_cycles)
from sim_bridge.plant.scenarios import random_peg_array


# ------------------------------------------------------------------------------ geometry
def body_discs(positions: np.ndarray, radius: float, per_segment: int = 4) -> np.ndarray:
    """Discs covering the body's capsules (the keep-out of the peg array at the start).

    :param positions: (bodies, >= 2) body centres, head first.
    :param radius: capsule radius [m].
    :param per_segment: discs per gap between consecutive centres.
    :return: (k, 3) discs (x, y, r).
    """
    xy = np.asarray(positions, dtype=float)[:, :2]
    frac = np.linspace(0.0, 1.0, per_segment, endpoint=False)
    pts = [xy[i] + f * (xy[i + 1] - xy[i]) for i in range(len(xy) - 1) for f in frac]
    pts.append(xy[-1])
    pts = np.asarray(pts)
    return np.hstack([pts, np.full((len(pts), 1), radius)])


# ------------------------------------------------------------------------------ metric
def moving_average(values: np.ndarray, window: int) -> np.ndarray:
    """Centred moving average over `window` samples, only where the window fits.

    :param values: (n, d).
    :param window: samples (>= 1).
    :return: (n - window + 1, d); empty when n < window.
    """
    values = np.asarray(values, dtype=float)
    if window <= 1:
        return values
    if len(values) < window:
        return values[:0]
    csum = np.cumsum(np.vstack([np.zeros((1, values.shape[1])), values]), axis=0)
    return (csum[window:] - csum[:-window]) / window


@dataclass
class TrialMetric:
    """The Fig. 10 metric of one trial and what it is made of."""

    duration: float        # T [s]
    cycles: float          # N = omega T / (2 pi)
    distance: float        # D: path length of the period-averaged head [m]
    head_arc: float        # raw arc length of the head [m]
    displacement: float    # |head(T) - head(0)|, period-averaged ends [m]
    exited: bool           # ended by leaving the hull (else by the time limit)
    flips: int = 0         # amplitudes turned against their nominal (controlled.sign_flips)

    @property
    def cycles_per_metre(self) -> float:
        """N / D (inf when the head made no progress)."""
        return cycles_per_metre(self.cycles, self.distance)


def trial_metric(pose_t: np.ndarray, head_xy: np.ndarray, omega: float, duration: float,
                 exited: bool = False) -> TrialMetric:
    """Cycles per metre of one trial from the head's sampled positions.

    D is the length of the head's path after a centred moving average over one wave period
    P = 2 pi / omega. That smoothed path spans T - P of the trial, so its length is scaled by
    T / (T - P): steady travel at speed v scores D = v T whatever the trial's length. A trial
    shorter than 1.5 periods has no usable average; its D is the net displacement of the
    head (start to end), 0 for a single sample.

    :param pose_t: sample times [s], evenly spaced (repeated stamps are tolerated).
    :param head_xy: (n, 2) head positions [m].
    :param omega: nominal temporal frequency [rad/s].
    :param duration: trial duration T [s].
    :param exited: whether the trial ended by leaving the hull.
    :return: the metric.
    :raises ShortRecording: without any sample.
    """
    pose_t = np.asarray(pose_t, dtype=float)
    head_xy = np.asarray(head_xy, dtype=float)
    if head_xy.ndim != 2 or not len(head_xy):
        raise ShortRecording('fig10 metric: no pose samples')
    head_xy = head_xy[:, :2]
    cycles = wave_cycles(omega, duration)
    # Only steps forward in time: a repeated stamp (two samples of one tick) is no step.
    steps = np.diff(pose_t)
    steps = steps[steps > 0.0]
    dt = float(np.median(steps)) if steps.size else 1.0
    period = 2.0 * math.pi / abs(omega) if omega else 0.0
    window = max(1, int(round(period / dt))) if omega else 1
    span = (len(head_xy) - window) * dt
    if len(head_xy) > 1 and span >= 0.5 * period:
        smooth = moving_average(head_xy, window)
        distance = arc_length_travelled(smooth) * (len(head_xy) - 1) / \
            max(len(head_xy) - window, 1)
        disp = float(np.hypot(*(smooth[-1] - smooth[0])))
    else:
        disp = float(np.hypot(*(head_xy[-1] - head_xy[0]))) if len(head_xy) > 1 else 0.0
        distance = disp
    return TrialMetric(duration, cycles, distance, arc_length_travelled(head_xy), disp, exited)


# ------------------------------------------------------------------------------ specs
def entry_name(entry: Mapping[str, Any]) -> str:
    """A controller entry's name: its ``name``, else its config's.

    :param entry: the entry.
    :return: the name.
    """
    return str(entry.get('name') or entry['config'])


def _plain_cpg(entry: Mapping[str, Any]) -> bool:
    return controller_dict(entry['config']).get('shape_family') == 'cpg'


def _controllers(cfg: Mapping[str, Any]) -> List[Dict[str, Any]]:
    """The controllers of the experiment, each {label, config, name, set[, twin_of]}.

    ``name`` (default the config's) keys offsets, claims and results; ``set`` holds
    parameter overrides. With ``rigid_twins`` every force-driven controller is followed by
    its twin: label ``<label> (rigid)``, name ``<name>_rigid``, compliance off
    (:func:`shape_compliance.experiments.controlled.rigid_twin`). ``only`` keeps the entries
    whose name, config or label it lists (a twin goes with its controller).
    """
    items = []
    for c in cfg['controllers']:
        entry = dict(c)
        entry.setdefault('name', entry['config'])
        entry['set'] = dict(entry.get('set') or {})
        items.append(entry)
        if cfg.get('rigid_twins') and not _plain_cpg(entry):
            items.append({'label': f"{entry['label']} (rigid)", 'config': entry['config'],
                          'name': f"{entry['name']}_rigid", 'twin_of': entry['name'],
                          'set': rigid_twin(entry['set'])})
    only = cfg.get('only')
    if only:
        wanted = set([only] if isinstance(only, str) else list(only))
        items = [c for c in items if wanted & {c['name'], c['config'], c['label'],
                                               c.get('twin_of')}]
    return items


def start_pose(params: Mapping[str, Any], rng: np.random.Generator,
               cfg: Mapping[str, Any]) -> Tuple[List[float], List[float], np.ndarray,
                                                np.ndarray, float]:
    """Initial joints, base pose and body positions of a trial's start.

    :param params: controller factory keys.
    :param rng: the trial's generator.
    :param cfg: the experiment config (start: yaw_jitter, shift).
    :return: (initial joint positions, base_pose [x, y, yaw] of the head module, planar body
        positions (bodies, 2), centroid (2,), heading of the principal axis).
    """
    from sim_bridge.plant.snake import centred_base_pose, planar_body_positions, SnakeParams
    q0 = [float(v) for v in build_controller(dict(params)).nominal_command()]
    start = cfg.get('start', {})
    heading = rng.uniform(-1, 1) * float(start.get('yaw_jitter', 0.0))
    centre = rng.uniform(-1, 1, 2) * float(start.get('shift', 0.0))
    snake = SnakeParams()
    head, yaw = centred_base_pose(snake, q0, centre, heading)
    body = planar_body_positions(snake, q0, head, yaw)
    return q0, [float(head[0]), float(head[1]), float(yaw)], body, centre, heading


def start_reach(body: np.ndarray, cfg: Mapping[str, Any]) -> float:
    """How far the start jitter can move a point of the body from its nominal start [m].

    :param body: (bodies, >= 2) the nominal start, centred on the origin.
    :param cfg: the experiment config (start: yaw_jitter, shift).
    :return: sqrt(2) shift + yaw_jitter x the farthest body point from the centre.
    """
    start = cfg.get('start', {})
    far = float(np.max(np.hypot(*np.asarray(body, dtype=float)[:, :2].T)))
    return math.sqrt(2.0) * float(start.get('shift', 0.0)) + \
        float(start.get('yaw_jitter', 0.0)) * far


def trial_spec(entry: Mapping[str, Any], params: Mapping[str, Any], cfg: Mapping[str, Any],
               seed: int, index: int, clear_of: Optional[Sequence[Sequence[float]]] = None
               ) -> RunSpec:
    """One trial: start pose and peg array from `seed`, the controller with its F_offset.

    :param entry: the controller's entry in the config (label, config).
    :param params: controller factory keys (friction_offset set).
    :param cfg: the experiment config.
    :param seed: trial seed (layout and start pose; with ``board: {seed: B}`` in `cfg` the
        start pose only: every trial meets the board of seed B, the paper's protocol).
    :param index: trial number (for the label).
    :param clear_of: start shapes (joint vectors) the pegs must keep clear of, each placed
        with the trial's centre and heading; default the controller's own. Giving every
        controller's shape makes one seed give every controller the same array.
    :return: the run spec.
    """
    from sim_bridge.plant.snake import centred_base_pose, planar_body_positions, SnakeParams
    rng = np.random.default_rng(seed)
    q0, base, body, centre, heading = start_pose(params, rng, cfg)
    snake = SnakeParams()
    pc = cfg['pegs']
    radius = snake.module_radius + float(pc['keep_out_gap'])
    board = cfg.get('board')
    peg_rng = rng
    if board is not None:
        # The paper's protocol: one board for every trial, clear of every start the jitter
        # can give (the nominal start's discs grown by the jitter's reach).
        peg_rng = np.random.default_rng(int(board['seed']))
        centre, heading = np.zeros(2), 0.0
        head, yaw = centred_base_pose(snake, q0, centre, heading)
        body = planar_body_positions(snake, q0, head, yaw)
        radius += start_reach(body, cfg)
    discs = [body_discs(body, radius)]
    for q in clear_of or []:
        head, yaw = centred_base_pose(snake, q, centre, heading)
        discs.append(body_discs(planar_body_positions(snake, q, head, yaw), radius))
    keep_out = np.vstack(discs)
    region = pc['region']
    box = (-float(region['back']), -float(region['half_width']), float(region['front']),
           float(region['half_width']))
    pegs = random_peg_array(peg_rng, box, float(pc['density']), float(pc['radius']),
                            float(pc['min_gap']), keep_out.tolist(),
                            max_tries=int(pc.get('max_tries', 2000)))
    hull = convex_hull([(p.x, p.y) for p in pegs])
    peg_list = [[round(p.x, 5), round(p.y, 5), p.radius] for p in pegs]
    bridge = {'physics_rate': float(cfg['physics_rate']),
              'solver_iterations': int(cfg['solver_iterations']),
              'duration': float(cfg['duration']), 'seed': int(seed),
              'initial_joint_positions': q0, 'base_pose': base,
              'pegs': yaml.safe_dump(peg_list, default_flow_style=True, width=100000).strip(),
              'peg_friction': float(cfg['peg_friction']),
              'snake': {'friction_mode': 'isotropic', 'friction': float(cfg['friction'])}}
    return RunSpec(name='fig10', variant=entry['label'], controller=dict(params),
                   controller_name=entry_name(entry), bridge=with_plant(bridge, cfg),
                   duration=float(cfg['duration']), control_rate=float(cfg['control_rate']),
                   seed=int(seed), label=f"{entry_name(entry)}-trial{index}",
                   stop=HullExit(hull.tolist(), FRONT_BODIES))


def calibration_spec(entry: Mapping[str, Any], params: Mapping[str, Any],
                     cfg: Mapping[str, Any]) -> RunSpec:
    """The free-locomotion run that measures a controller's F_offset (no pegs, open loop).

    :param entry: the controller's entry (label, config).
    :param params: controller factory keys (without friction_offset).
    :param cfg: the experiment config (calibration: periods, skip_periods).
    :return: the run spec.
    """
    cal = cfg.get('calibration', {})
    omega = float(params.get('temporal_frequency', 1.0))
    periods = int(cal.get('periods', 3)) + int(cal.get('skip_periods', 1))
    duration = periods * 2.0 * math.pi / omega
    rng = np.random.default_rng(int(cal.get('seed', 0)))
    q0, base, _, _, _ = start_pose(params, rng, {'start': {}})
    bridge = {'physics_rate': float(cfg['physics_rate']),
              'solver_iterations': int(cfg['solver_iterations']), 'duration': duration,
              'initial_joint_positions': q0, 'base_pose': base, 'seed': 0,
              'snake': {'friction_mode': 'isotropic', 'friction': float(cfg['friction'])}}
    return RunSpec(name='fig10', variant=entry['label'], controller=dict(params),
                   controller_name=entry_name(entry), bridge=with_plant(bridge, cfg),
                   duration=duration, control_rate=float(cfg['control_rate']), pose_rate=10.0,
                   seed=0, open_loop=True, label=f"{entry_name(entry)}-calibration")


def offset_from_trace(trace: Trace, params: Mapping[str, Any],
                      cfg: Mapping[str, Any]) -> List[float]:
    """F_offset: mean measured shape force over whole wave periods of a calibration run.

    The first ``calibration.skip_periods`` periods (the transient from rest) are left out.

    :param trace: the calibration run (:func:`calibration_spec`).
    :param params: the controller's factory keys (temporal_frequency).
    :param cfg: the experiment config (calibration: skip_periods).
    :return: one value per shape parameter.
    """
    from shape_compliance.control.forcing import OffsetEstimator
    period = 2.0 * math.pi / float(params.get('temporal_frequency', 1.0))
    start = int(cfg.get('calibration', {}).get('skip_periods', 1)) * period
    whole = math.floor((trace.t[-1] + 1e-9 - start) / period)
    keep = (trace.t >= start) & (trace.t < start + whole * period)
    estimator = OffsetEstimator(trace.external.shape[1])
    for row in trace.external[keep]:
        estimator.add(row)
    return [float(v) for v in estimator.offset]


# ------------------------------------------------------------------------------ the run
def _base_controllers(cfg: Mapping[str, Any], entries: Sequence[Mapping[str, Any]]
                      ) -> Dict[str, Dict[str, Any]]:
    """Each entry's controller keys: its config and ``set``, compliance by the config's rule.

    ``compliance_rule``: ``literal`` (the files' M, B, K) or ``matched`` (M, B, K scaled so that
    the compliance to a uniform flattening torque is that of ``compliance_reference`` with its
    file's constants; :func:`shape_compliance.experiments.controlled.matched`). A twin is
    matched as its controller is, then made rigid. ``compliance_scale`` then divides every
    controller's M, B, K. ``amplitude_floor`` (a number) bounds the amplitudes of window and
    CPG-with-force controllers from below (0: no bend flips).
    """
    scale = float(cfg.get('compliance_scale', 1.0))
    rule = cfg.get('compliance_rule', 'literal')
    if rule not in ('literal', 'matched'):
        raise ValueError(f"compliance_rule must be 'literal' or 'matched', got {rule!r}")
    target = None
    if rule == 'matched':
        target = flattening_compliance(controller_dict(cfg['compliance_reference']))
    floor = cfg.get('amplitude_floor')
    out = {}
    for e in entries:
        overrides = dict(e.get('set') or {})
        enabled = overrides.pop('compliance_enabled', True)
        params = controller_dict(e['config'], overrides)
        if target is not None:
            params = matched(params, target)
        params = scaled_compliance(params, scale)
        if floor is not None and params.get('shape_family') in ('windows', 'cpg_force'):
            params['sigma_lower'] = [float(floor)]
        if not enabled:
            params = rigid_twin(params)
        out[e['name']] = params
    return out


def calibration_specs(cfg: Mapping[str, Any]) -> List[RunSpec]:
    """The F_offset calibration runs: one per controller that takes a force and has none.

    :param cfg: config/experiments/fig10.yaml (with overrides).
    :return: the run specs (empty when nothing is to be calibrated).
    """
    entries = _controllers(cfg)
    base = _base_controllers(cfg, entries)
    return [calibration_spec(e, base[e['name']], cfg) for e in entries
            if needs_offset(base[e['name']], cfg)]


def specs(cfg: Mapping[str, Any], seed: int, trials: int,
          offsets: Optional[Mapping[str, Sequence[float]]] = None) -> List[RunSpec]:
    """The trials: every controller on the layouts of seeds ``seed .. seed + trials - 1``.

    :param cfg: config/experiments/fig10.yaml (with overrides).
    :param seed: base seed; trial i uses seed + i.
    :param trials: trials per controller.
    :param offsets: controller name -> calibrated F_offset (others keep their own).
    :return: the run specs, controller by controller.
    """
    entries = _controllers(cfg)
    base = _base_controllers(cfg, entries)
    shapes = layout_shapes(base)
    out = []
    for e in entries:
        params = with_offset(e, base[e['name']], offsets)
        out.extend(trial_spec(e, params, cfg, seed + i, i, shapes) for i in range(trials))
    return out


def layout_shapes(base: Mapping[str, Mapping[str, Any]]) -> List[List[float]]:
    """The start shapes the pegs keep clear of: every controller's (one array per seed).

    :param base: name -> controller keys (:func:`_base_controllers`).
    :return: joint vectors.
    """
    return [build_controller(dict(p)).nominal_command().tolist() for p in base.values()]


def with_offset(entry: Mapping[str, Any], params: Mapping[str, Any],
                offsets: Optional[Mapping[str, Sequence[float]]]) -> Dict[str, Any]:
    """A controller's keys with its calibrated F_offset (a twin takes its controller's).

    :param entry: the controller's entry.
    :param params: its keys.
    :param offsets: name -> F_offset.
    :return: the keys.
    """
    out = dict(params)
    key = entry.get('twin_of', entry['name'])
    if offsets and key in offsets:
        out['friction_offset'] = list(offsets[key])
    return out


def run_trials(cfg: Mapping[str, Any], seed: int, trials: int, execute
               ) -> Tuple[list, Dict[str, List[float]]]:
    """Calibrate F_offset per controller (fast mode), then run the trials in `execute`'s mode.

    :param cfg: config/experiments/fig10.yaml (with overrides).
    :param seed: base seed; trial i uses seed + i.
    :param trials: trials per controller.
    :param execute: the runner's executor.
    :return: ([(spec, trace)] of the trials that succeeded, controller config -> F_offset).
    """
    offsets: Dict[str, List[float]] = {}
    to_calibrate = calibration_specs(cfg)
    if to_calibrate:
        cal_exec = execute.sibling('fast')
        for spec, trace in cal_exec(to_calibrate, 'F_offset calibration'):
            offsets[spec.controller_name] = offset_from_trace(trace, spec.controller, cfg)
        execute.failures.extend(cal_exec.failures)
    return execute(specs(cfg, seed, trials, offsets), 'trials'), offsets


def run(cfg: Dict[str, Any], seed: int, trials: int, execute, out: Path, mode: str) -> list:
    """The whole protocol: calibrate F_offset per controller, run the trials, report.

    Calibration always runs in fast mode (it is a property of the controller and the floor,
    measured once); the trials run in `mode`.

    :param cfg: config/experiments/fig10.yaml (with overrides).
    :param seed: base seed; trial i uses seed + i.
    :param trials: trials per controller.
    :param execute: the runner's executor (runs specs in parallel).
    :param out: results directory.
    :param mode: 'fast' or 'nodes'.
    :return: results rows, one per controller and one per paper's claim.
    """
    runs, offsets = run_trials(cfg, seed, trials, execute)
    return report(cfg, runs, out, mode, offsets, _controllers(cfg))


#: What a sweep point reports per controller: this metric per trial (lower is better) and
#: whether the trial left the hull.
SWEEP_METRIC = ('cycles per metre', 'exited hull')


def sweep_trials(cfg: Mapping[str, Any], seed: int, trials: int, execute
                 ) -> Dict[str, Dict[int, Tuple[float, bool]]]:
    """One sweep point: the protocol's trials, as (cycles per metre, exited) per layout.

    :param cfg: the experiment config of the point.
    :param seed: base seed.
    :param trials: trials per controller.
    :param execute: the runner's executor.
    :return: variant label -> {seed: (value, event)}.
    """
    runs, _ = run_trials(cfg, seed, trials, execute)
    return {label: {s: (m.cycles_per_metre, m.exited) for s, m in by_seed.items()}
            for label, by_seed in seeded_metrics(runs).items()}


def needs_offset(params: Mapping[str, Any], cfg: Mapping[str, Any]) -> bool:
    """Whether a controller's F_offset is to be calibrated (it takes a force and has none).

    :param params: the controller's factory keys.
    :param cfg: the experiment config (calibrate_offset).
    :return: True to calibrate.
    """
    if not cfg.get('calibrate_offset', True) or params.get('shape_family') == 'cpg' or \
            params.get('compliance_enabled') is False:
        return False
    return not len(params.get('friction_offset', []))


def seeded_metrics(runs: Sequence[Tuple[Mapping[str, Any], Trace]]
                   ) -> Dict[str, Dict[int, TrialMetric]]:
    """Per-controller trial metrics by layout seed (the pairing of the paired tests).

    :param runs: [(spec, trace)].
    :return: variant label -> {seed: metric}, seeds ascending.
    """
    out: Dict[str, Dict[int, TrialMetric]] = {}
    for spec, trace in runs:
        trace.require('fig10 metric', poses=1)
        omega = float(spec.controller.get('temporal_frequency', 1.0))
        duration = float(trace.meta.get('duration', trace.t[-1] if trace.t.size else 0.0))
        m = trial_metric(trace.pose_t, trace.positions[:, 0, :2], omega, duration,
                         bool(trace.meta.get('stopped_early', False)))
        m.flips = sign_flips(trace)
        out.setdefault(spec.variant, {})[int(spec.seed)] = m
    return {k: dict(sorted(v.items())) for k, v in out.items()}


def metrics(runs: Sequence[Tuple[Mapping[str, Any], Trace]]) -> Dict[str, List[TrialMetric]]:
    """Per-controller trial metrics.

    :param runs: [(spec, trace)].
    :return: variant label -> metrics in trial (seed) order.
    """
    return {k: list(v.values()) for k, v in seeded_metrics(runs).items()}


def statistics_config(cfg: Mapping[str, Any]) -> Dict[str, float]:
    """The experiment's statistics settings, with the defaults of config/experiments/fig10.yaml.

    :param cfg: the experiment config.
    :return: level, interval, resamples, seed.
    """
    given = dict(cfg.get('statistics') or {})
    return {'level': float(given.get('level', 0.05)),
            'interval': float(given.get('interval', 0.95)),
            'resamples': int(given.get('resamples', 10000)), 'seed': int(given.get('seed', 0))}


def controller_summary(values: Sequence[TrialMetric], stats: Mapping[str, float]
                       ) -> Dict[str, Any]:
    """One controller's statistics over its trials.

    :param values: its trial metrics.
    :param stats: :func:`statistics_config`.
    :return: n, median, median_ci, geometric_mean, geometric_ci, mean, sd (of the finite
        trials), exited, exit_ci.
    """
    cpm = np.array([m.cycles_per_metre for m in values])
    out = st.summary(cpm, stats['interval'], stats['resamples'], stats['seed'])
    finite = cpm[np.isfinite(cpm)]
    out['mean'] = float(np.mean(finite)) if finite.size else math.inf
    out['sd'] = float(np.std(finite, ddof=1)) if finite.size > 1 else 0.0
    out['exited'] = int(sum(m.exited for m in values))
    out['exit_ci'] = st.wilson_interval(out['exited'], len(values), stats['interval'])
    return out


@dataclass(frozen=True)
class PairComparison:
    """Controller a against controller b on the layouts both ran (lower is better)."""

    a: str
    b: str
    layouts: int
    wins: int            # layouts where a has fewer cycles per metre
    ties: int
    losses: int
    ratio: float         # median over the layouts of a / b
    test: st.SignedRankResult   # of log(a) - log(b)


def compare(a: str, b: str, per: Mapping[str, Mapping[int, TrialMetric]]) -> PairComparison:
    """The paired comparison of two controllers over their shared layouts.

    :param a: variant label.
    :param b: variant label.
    :param per: :func:`seeded_metrics`.
    :return: the comparison.
    """
    seeds = sorted(set(per[a]) & set(per[b]))
    x = [per[a][s].cycles_per_metre for s in seeds]
    y = [per[b][s].cycles_per_metre for s in seeds]
    d = st.paired_differences(x, y, log=True)
    wins, ties, losses = st.win_share(x, y)
    ratio = float(np.exp(np.median(d))) if d.size else math.nan
    return PairComparison(a, b, len(seeds), wins, ties, losses, ratio,
                          st.wilcoxon_signed_rank(d))


@dataclass(frozen=True)
class ClaimVerdict:
    """A paper's claim, its links' comparisons and verdicts, and its own verdict."""

    name: str
    links: Tuple[PairComparison, ...]
    adjusted: Tuple[float, ...]      # Holm-adjusted two-sided p-values of the links
    link_verdicts: Tuple[str, ...]
    verdict: str


def twin_claims(entries: Sequence[Mapping[str, Any]]) -> List[Dict[str, Any]]:
    """One claim per controller with a rigid twin: "compliance helps" (compliant < twin).

    :param entries: the controllers (:func:`_controllers`).
    :return: claims in the form of the config's ``claims``.
    """
    labels = {entry_name(e): e['label'] for e in entries}
    return [{'name': f"compliance helps {labels.get(e['twin_of'], e['twin_of'])} "
                     '(compliant < rigid twin)',
             'links': [[e['twin_of'], entry_name(e)]]}
            for e in entries if e.get('twin_of')]


def claims(cfg: Mapping[str, Any], per: Mapping[str, Mapping[int, TrialMetric]],
           entries: Sequence[Mapping[str, str]]) -> List[ClaimVerdict]:
    """The verdicts of the paper's claims (``cfg['claims']``) on these trials.

    Claims whose controllers did not all run (``only``) are left out; the Holm correction
    runs over the links of the claims that remain.

    :param cfg: the experiment config (claims, statistics).
    :param per: :func:`seeded_metrics`.
    :param entries: the controllers (config -> label).
    :return: one verdict per claim.
    """
    label = {entry_name(e): e['label'] for e in entries}
    stats = statistics_config(cfg)
    wanted = []
    for claim in cfg.get('claims') or []:
        links = [(label.get(a), label.get(b)) for a, b in claim['links']]
        if all(a in per and b in per for a, b in links):
            wanted.append((claim['name'], [compare(a, b, per) for a, b in links]))
    pvalues = [c.test.p_two_sided for _, links in wanted for c in links]
    adjusted = iter(st.holm(pvalues)) if pvalues else iter(())
    out = []
    for name, links in wanted:
        adj = tuple(next(adjusted) for _ in links)
        verdicts = tuple(st.verdict(p, c.test.p_less < c.test.p_greater, stats['level'])
                         for p, c in zip(adj, links))
        out.append(ClaimVerdict(name, tuple(links), adj, verdicts, st.combine(verdicts)))
    return out


def _interval(ci: Sequence[float]) -> str:
    return f'[{ci[0]:.2f}, {ci[1]:.2f}]'


def _link_text(c: PairComparison, adjusted: float, verdict: str) -> str:
    return (f'{c.a} < {c.b}: {verdict} (better on {c.wins} of {c.layouts} layouts, '
            f'{c.ties} ties; median ratio {c.ratio:.2f}; p = {c.test.p_two_sided:.3g}, '
            f'Holm {adjusted:.3g})')


def report(cfg: Mapping[str, Any], runs: list, out: Path, mode: str,
           offsets: Optional[Mapping[str, Sequence[float]]] = None,
           entries: Optional[List[Dict[str, str]]] = None) -> list:
    """Chart like Fig. 10 with intervals, per-trial and per-pair CSVs, and the results rows.

    Rows: one per controller (mean +- sd as before; median, geometric mean and exits with
    their intervals in the details), then one per paper's claim with its computed verdict.

    :param cfg: the experiment config.
    :param runs: [(spec, trace)] of the trials.
    :param out: results directory.
    :param mode: 'fast' or 'nodes'.
    :param offsets: controller config -> F_offset used.
    :param entries: controllers in display order.
    :return: results rows.
    """
    entries = entries or _controllers(cfg)
    per = seeded_metrics(runs)
    stats = statistics_config(cfg)
    out = Path(out)
    lines = ['controller,seed,duration_s,exited,cycles,distance_m,head_arc_m,displacement_m,'
             'cycles_per_metre,sign_flips']
    for label, by_seed in per.items():
        for s, m in by_seed.items():
            lines.append(f'{label},{s},{m.duration:.2f},{int(m.exited)},{m.cycles:.3f},'
                         f'{m.distance:.4f},{m.head_arc:.4f},{m.displacement:.4f},'
                         f'{m.cycles_per_metre:.4f},{m.flips}')
    (out / f'fig10_trials_{mode}.csv').write_text('\n'.join(lines) + '\n')
    order = [e['label'] for e in entries if e['label'] in per]
    pairs = ['a,b,layouts,a_better,ties,b_better,median_ratio,T_plus,p_two_sided']
    for i, a in enumerate(order):
        for b in order[i + 1:]:
            c = compare(a, b, per)
            pairs.append(f'{a},{b},{c.layouts},{c.wins},{c.ties},{c.losses},{c.ratio:.4g},'
                         f'{c.test.statistic:g},{c.test.p_two_sided:.4g}')
    (out / f'fig10_pairs_{mode}.csv').write_text('\n'.join(pairs) + '\n')
    summaries = {label: controller_summary(list(per[label].values()), stats)
                 for label in order}
    # Two families, each Holm-corrected on its own: compliant against twin, the paper's.
    verdicts = claims({**cfg, 'claims': twin_claims(entries)}, per, entries) + \
        claims(cfg, per, entries)
    plot(per, order, out / f'fig10_{mode}.png', cfg, summaries, verdicts)
    rows = []
    level = f"{100 * stats['interval']:g} %"
    for e in entries:
        if e['label'] not in per:
            continue
        values = list(per[e['label']].values())
        sm = summaries[e['label']]
        cpm = [m.cycles_per_metre for m in values]
        offset = (offsets or {}).get(e.get('twin_of', entry_name(e)))
        # Median and geometric mean too: one stalled trial (D -> 0, cycles per metre -> inf)
        # dominates a mean, and trials span two decades.
        details = (f"median {sm['median']:.2f} {_interval(sm['median_ci'])}, geometric mean "
                   f"{sm['geometric_mean']:.2f} {_interval(sm['geometric_ci'])} ({level} "
                   f"bootstrap); exited hull {sm['exited']}/{len(values)} "
                   f"{_interval(sm['exit_ci'])} (Wilson); "
                   f'per trial {", ".join(f"{v:.2f}" for v in cpm)}; '
                   f'mean T {np.mean([m.duration for m in values]):.0f} s, '
                   f'D {np.mean([m.distance for m in values]):.2f} m, '
                   f'raw head arc {np.mean([m.head_arc for m in values]):.2f} m')
        if offset is not None:
            details += f'; F_offset [{", ".join(f"{v:.2f}" for v in offset)}]'
        rows.append({'experiment': 'fig10', 'mode': mode, 'variant': e['label'],
                     'trials': len(values), 'metric': 'cycles per metre (mean +- sd)',
                     'value': f"{sm['mean']:.2f} +- {sm['sd']:.2f}", 'check': '',
                     'details': details})
    for v in verdicts:
        rows.append({'experiment': 'fig10', 'mode': mode, 'variant': f'claim: {v.name}',
                     'trials': min(c.layouts for c in v.links),
                     'metric': (f"paired Wilcoxon signed-rank of log cycles per metre, Holm "
                                f"{stats['level']:g}"),
                     'value': v.verdict, 'check': '',
                     'details': '; '.join(_link_text(c, p, lv) for c, p, lv in
                                          zip(v.links, v.adjusted, v.link_verdicts))})
    return rows


def plot(per: Mapping[str, Mapping[int, TrialMetric]], order: Sequence[str], path: Path,
         cfg: Optional[Mapping[str, Any]] = None,
         summaries: Optional[Mapping[str, Mapping[str, Any]]] = None,
         verdicts: Sequence[ClaimVerdict] = ()) -> Path:
    """Fig. 10's chart: trials, mean, and the median and geometric mean with their intervals.

    :param per: variant -> {seed: trial metric}.
    :param order: variants left to right.
    :param path: PNG to write.
    :param cfg: the experiment config (caption, statistics).
    :param summaries: variant -> :func:`controller_summary` (computed when not given).
    :param verdicts: the claims' verdicts, listed under the chart.
    :return: `path`.
    """
    plt = pyplot()
    stats = statistics_config(cfg or {})
    fig, ax = plt.subplots(figsize=(9, 5.2 + 0.22 * len(verdicts)))
    for i, label in enumerate(order):
        values = list(per[label].values())
        sm = (summaries or {}).get(label) or controller_summary(values, stats)
        cpm = np.array([m.cycles_per_metre for m in values])
        finite = cpm[np.isfinite(cpm)]
        for v in finite:
            ax.hlines(v, i - 0.3, i + 0.3, colors='k', lw=1, alpha=0.6, zorder=3)
        if finite.size:
            ax.hlines(sm['mean'], i - 0.38, i + 0.38, colors='r', lw=2.5)
        # The intervals' ends may be inf (stalled trials): draw them to the axis's top.
        for offset, key, ci, colour in ((-0.12, 'median', 'median_ci', 'C0'),
                                        (0.12, 'geometric_mean', 'geometric_ci', 'C2')):
            centre = sm[key]
            if not math.isfinite(centre):
                continue
            low, high = sm[ci]
            high = high if math.isfinite(high) else 10 * max(finite.max(), centre)
            ax.errorbar(i + offset, centre, yerr=[[centre - low], [high - centre]], fmt='o',
                        color=colour, capsize=5, lw=1.8, ms=5)
        ax.annotate(f"exit {sm['exited']}/{len(values)}", (i, 1.0), ha='center',
                    xycoords=('data', 'axes fraction'), fontsize=7, xytext=(0, -10),
                    textcoords='offset points')
        if finite.size < cpm.size:
            ax.annotate(f'{cpm.size - finite.size} x no progress', (i, 0), ha='center',
                        xycoords=('data', 'axes fraction'), fontsize=7, xytext=(0, 4),
                        textcoords='offset points')
    ax.set_xticks(range(len(order)))
    ax.set_xticklabels([label.replace(' ', '\n', 1) for label in order], fontsize=9)
    ax.set_ylabel('cycles per metre (lower is better)')
    # Trials span two decades (a stalled trial has D -> 0): a log axis shows them all.
    ax.set_yscale('log')
    ax.grid(True, axis='y', alpha=0.3)
    n = max((len(per[label]) for label in order), default=0)
    text = (f'Randomised peg array (paper Fig. 10), {n} layouts: black = trials, red = mean,\n'
            f"blue = median, green = geometric mean, with {100 * stats['interval']:g} % "
            'bootstrap intervals')
    if cfg is not None and 'pegs' in cfg:
        pc = cfg['pegs']
        text += (f"\n{pc['density']} pegs/m², r = {pc['radius']} m, friction "
                 f"{cfg['friction']}, eta = 1.5, A0 = 1, omega = 1")
    ax.set_title(text, fontsize=9)
    if verdicts:
        caption = '\n'.join(f'{v.name}: {v.verdict.upper()} (links: '
                            + ', '.join(lv for lv in v.link_verdicts) + ')'
                            for v in verdicts)
        fig.text(0.01, 0.01, f"Paired Wilcoxon, Holm {stats['level']:g}:\n{caption}",
                 fontsize=6.5, va='bottom', ha='left')
        fig.tight_layout(rect=(0, 0.03 + 0.035 * len(verdicts), 1, 1))
    else:
        fig.tight_layout()
    return save_figure(fig, path)
