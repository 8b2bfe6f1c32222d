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

The rooms: :mod:`.metric` (cycles per metre of one trial), :mod:`.protocol` (controllers,
start poses, peg arrays, calibration, run specs), :mod:`.verdicts` (summaries, paired tests,
claims), :mod:`.report` (rows, tables, the figure); here the figure module's protocol
(:mod:`shape_compliance.experiments.figure`: ``specs``, ``run``, ``report``; ``sweep_trials``
for sweeps) and the names other modules use.
"""

from pathlib import Path
from typing import Any, Dict, Mapping, Tuple

from .metric import trial_metric, TrialMetric
from .protocol import (base_controllers, body_discs, calibration_spec, calibration_specs,
                       controller_entries, entry_name, layout_shapes, metrics, needs_offset,
                       offset_from_trace, run_trials, seeded_metrics, specs, start_pose,
                       start_reach, trial_spec, with_offset)
from .report import plot, report
from .verdicts import (ClaimVerdict, claims, compare, controller_summary, PairComparison,
                       statistics_config, twin_claims)

__all__ = ['base_controllers', 'body_discs', 'calibration_spec', 'calibration_specs', 'claims',
           'ClaimVerdict', 'compare', 'controller_entries', 'controller_summary', 'entry_name',
           'layout_shapes', 'metrics', 'needs_offset', 'offset_from_trace', 'PairComparison',
           'plot', 'report', 'run', 'run_trials', 'seeded_metrics', 'specs', 'start_pose',
           'start_reach', 'statistics_config', 'SWEEP_METRIC', 'sweep_trials', 'trial_metric',
           'trial_spec', 'TrialMetric', 'twin_claims', 'with_offset']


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
    return report(cfg, runs, out, mode, offsets, controller_entries(cfg))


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
