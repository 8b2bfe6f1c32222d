"""Fig. 10's protocol: the controllers, the start poses and peg arrays, calibration, the
trials' run specs and their metrics (the package's docstring describes it).
"""

import math
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
import yaml

from shape_compliance.control.factory import build_controller
from shape_compliance.experiments.configs import controller_dict, with_plant
from shape_compliance.experiments.controlled import (flattening_compliance, matched, rigid_twin,
                                                     scaled_compliance, sign_flips)
from .metric import trial_metric, TrialMetric
from shape_compliance.experiments.run_spec import HullExit, RunSpec
from shape_compliance.experiments.trace import Trace
from sim_bridge.metrics import convex_hull, FRONT_BODIES
from sim_bridge.plant.scenarios import random_peg_array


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


def entry_name(entry: Mapping[str, Any]) -> str:
    """A controller entry's name: its ``name``, else its config's.

    :param entry: the entry.
    :return: the name.
    """
    return str(entry.get('name') or entry['config'])


def _plain_cpg(entry: Mapping[str, Any]) -> bool:
    return controller_dict(entry['config']).get('shape_family') == 'cpg'


def controller_entries(cfg: Mapping[str, Any]) -> List[Dict[str, Any]]:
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
        if cfg['rigid_twins'] and not _plain_cpg(entry):
            items.append({'label': f"{entry['label']} (rigid)", 'config': entry['config'],
                          'name': f"{entry['name']}_rigid", 'twin_of': entry['name'],
                          'set': rigid_twin(entry['set'])})
    only = cfg['only']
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
    start = cfg['start']
    heading = rng.uniform(-1, 1) * float(start['yaw_jitter'])
    centre = rng.uniform(-1, 1, 2) * float(start['shift'])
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
    start = cfg['start']
    far = float(np.max(np.hypot(*np.asarray(body, dtype=float)[:, :2].T)))
    return math.sqrt(2.0) * float(start['shift']) + \
        float(start['yaw_jitter']) * far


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
    board = cfg['board']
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
                            max_tries=int(pc['max_tries']))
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
    cal = cfg['calibration']
    omega = float(params.get('temporal_frequency', 1.0))
    periods = int(cal['periods']) + int(cal['skip_periods'])
    duration = periods * 2.0 * math.pi / omega
    rng = np.random.default_rng(int(cal['seed']))
    # The nominal start: no jitter (the generator is drawn from all the same).
    q0, base, _, _, _ = start_pose(params, rng, {'start': {'yaw_jitter': 0.0, 'shift': 0.0}})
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
    start = int(cfg['calibration']['skip_periods']) * period
    whole = math.floor((trace.t[-1] + 1e-9 - start) / period)
    keep = (trace.t >= start) & (trace.t < start + whole * period)
    estimator = OffsetEstimator(trace.external.shape[1])
    for row in trace.external[keep]:
        estimator.add(row)
    return [float(v) for v in estimator.offset]


def base_controllers(cfg: Mapping[str, Any], entries: Sequence[Mapping[str, Any]]
                     ) -> Dict[str, Dict[str, Any]]:
    """Each entry's controller keys: its config and ``set``, compliance by the config's rule.

    ``compliance_rule``: ``literal`` (the files' M, B, K) or ``matched`` (M, B, K scaled so that
    the compliance to a uniform flattening torque is that of ``compliance_reference`` with its
    file's constants; :func:`shape_compliance.experiments.controlled.matched`). A twin is
    matched as its controller is, then made rigid. ``compliance_scale`` then divides every
    controller's M, B, K. ``amplitude_floor`` (a number) bounds the amplitudes of window and
    CPG-with-force controllers from below (0: no bend flips).
    """
    scale = float(cfg['compliance_scale'])
    rule = cfg['compliance_rule']
    if rule not in ('literal', 'matched'):
        raise ValueError(f"compliance_rule must be 'literal' or 'matched', got {rule!r}")
    target = None
    if rule == 'matched':
        target = flattening_compliance(controller_dict(cfg['compliance_reference']))
    floor = cfg['amplitude_floor']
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
    entries = controller_entries(cfg)
    base = base_controllers(cfg, entries)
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
    entries = controller_entries(cfg)
    base = base_controllers(cfg, entries)
    shapes = layout_shapes(base)
    out = []
    for e in entries:
        params = with_offset(e, base[e['name']], offsets)
        out.extend(trial_spec(e, params, cfg, seed + i, i, shapes) for i in range(trials))
    return out


def layout_shapes(base: Mapping[str, Mapping[str, Any]]) -> List[List[float]]:
    """The start shapes the pegs keep clear of: every controller's (one array per seed).

    :param base: name -> controller keys (:func:`base_controllers`).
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


def needs_offset(params: Mapping[str, Any], cfg: Mapping[str, Any]) -> bool:
    """Whether a controller's F_offset is to be calibrated (it takes a force and has none).

    :param params: the controller's factory keys.
    :param cfg: the experiment config (calibrate_offset).
    :return: True to calibrate.
    """
    if not cfg['calibrate_offset'] or params.get('shape_family') == 'cpg' or \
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
