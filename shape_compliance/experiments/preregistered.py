"""A pre-registered run of Fig. 10, resumable, and its verdicts: ``experiment preregistered``.

The run is defined by one file (``config/experiments/fig10_preregistered.yaml``): the
experiment config it runs (``experiment`` and its overrides ``set``), the layout ``seeds``
and the ``order`` in which the controllers run, stage by stage; within a stage the seeds run
one after the other and every controller of the stage runs on a seed before the next seed
starts. Each finished trial is appended at once as a row of ``fig10_trials.csv`` in the
output directory; a run started again skips the (controller, seed) rows already there, so a
run stopped at any point (a killed process, the end of a session) goes on where it stopped.
F_offset is calibrated once, written to ``fig10_offsets.yaml`` and read back by every later
run, so a resumed run uses the same offsets.

``experiment preregistered report`` computes the pre-registered verdicts from the CSV
(:func:`verdicts`): each family of hypotheses Holm-corrected over all of its hypotheses,
a hypothesis whose trials are not all done counting as undecided with p = 1 (so a partial
run decides what it finished, conservatively, and nothing else).
"""

import argparse
import csv
from dataclasses import dataclass
import math
import os
from pathlib import Path
import sys
import time
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import yaml

from shape_compliance.experiments.figures import fig10
from shape_compliance.experiments import statistics as st
from shape_compliance.experiments.configs import config_dir, experiment_config
from shape_compliance.experiments.executor import Executor

COLUMNS = ('controller', 'label', 'seed', 'duration_s', 'exited', 'cycles', 'distance_m',
           'head_arc_m', 'displacement_m', 'cycles_per_metre', 'sign_flips', 'wall_s',
           'load_1min')
TRIALS = 'fig10_trials.csv'
OFFSETS = 'fig10_offsets.yaml'


def registration(name: str = 'fig10_preregistered') -> Dict[str, Any]:
    """The pre-registration file ``config/experiments/<name>.yaml`` (or a path).

    :param name: stem or path.
    :return: its mapping.
    """
    path = Path(name)
    if path.suffix not in ('.yaml', '.yml'):
        path = config_dir() / 'experiments' / f'{name}.yaml'
    with open(path, encoding='utf-8') as handle:
        return yaml.safe_load(handle)


def experiment(reg: Mapping[str, Any]) -> Dict[str, Any]:
    """The experiment config the registration runs (its base with ``set`` applied).

    :param reg: :func:`registration`.
    :return: the config.
    """
    return experiment_config(reg.get('experiment', 'fig10'), reg.get('set'))


def plan(reg: Mapping[str, Any]) -> List[Tuple[str, int]]:
    """Every (controller name, seed) of the run in the order it runs.

    :param reg: :func:`registration`.
    :return: the trials.
    """
    out = []
    for stage in reg['order']:
        for seed in reg['seeds']:
            out.extend((name, int(seed)) for name in stage['controllers'])
    return out


def read_rows(path: Path) -> List[Dict[str, str]]:
    """The trial rows written so far.

    :param path: the CSV.
    :return: rows (empty when there is no file).
    """
    if not Path(path).exists():
        return []
    with open(path, newline='', encoding='utf-8') as handle:
        return list(csv.DictReader(handle))


def _append(path: Path, rows: Sequence[Mapping[str, Any]]) -> None:
    new = not Path(path).exists()
    with open(path, 'a', newline='', encoding='utf-8') as handle:
        writer = csv.DictWriter(handle, COLUMNS)
        if new:
            writer.writeheader()
        writer.writerows(rows)
        handle.flush()
        os.fsync(handle.fileno())


def _row(entry: Mapping[str, Any], seed: int, m: fig10.TrialMetric, wall: float
         ) -> Dict[str, Any]:
    return {'controller': fig10.entry_name(entry), 'label': entry['label'], 'seed': seed,
            'duration_s': f'{m.duration:.2f}', 'exited': int(m.exited),
            'cycles': f'{m.cycles:.4f}', 'distance_m': f'{m.distance:.5f}',
            'head_arc_m': f'{m.head_arc:.5f}', 'displacement_m': f'{m.displacement:.5f}',
            'cycles_per_metre': f'{m.cycles_per_metre:.5f}', 'sign_flips': m.flips,
            'wall_s': f'{wall:.1f}', 'load_1min': f'{os.getloadavg()[0]:.2f}'}


def offsets(cfg: Mapping[str, Any], out: Path, execute: Executor) -> Dict[str, List[float]]:
    """F_offset per controller: read from ``out``, else calibrated once and written there.

    :param cfg: the experiment config.
    :param out: output directory.
    :param execute: runs the calibration.
    :return: name -> offset.
    """
    path = Path(out) / OFFSETS
    if path.exists():
        return {k: [float(v) for v in vs] for k, vs in
                (yaml.safe_load(path.read_text()) or {}).items()}
    found = {}
    for spec, trace in execute(fig10.calibration_specs(cfg), 'F_offset calibration'):
        found[spec.controller_name] = fig10.offset_from_trace(trace, spec.controller, cfg)
    if len(found) != len(fig10.calibration_specs(cfg)):
        raise RuntimeError('F_offset calibration failed: nothing written, rerun')
    path.write_text(yaml.safe_dump(found, default_flow_style=None, width=100))
    return found


def run(reg: Mapping[str, Any], out: Path, jobs: int = 2,
        limit: Optional[int] = None, log=print) -> int:
    """Run (or resume) the registered trials, appending each finished trial to the CSV.

    :param reg: :func:`registration`.
    :param out: output directory (the CSV and the offsets; per-run data under runs/).
    :param jobs: worker processes.
    :param limit: stop after this many new trials (None: all).
    :param log: progress lines.
    :return: trials run now.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cfg = experiment(reg)
    entries = {fig10.entry_name(e): e for e in fig10.controller_entries(cfg)}
    todo_plan = plan(reg)
    unknown = sorted({name for name, _ in todo_plan} - set(entries))
    if unknown:
        raise ValueError(f'the order names controllers the experiment has not: {unknown}')
    execute = Executor('fast', jobs, Path(reg.get('run_root', 'runs/preregistered')),
                       'fig10 preregistered')
    found = offsets(cfg, out, execute)
    base = fig10.base_controllers(cfg, list(entries.values()))
    shapes = fig10.layout_shapes(base)
    done = {(r['controller'], int(r['seed'])) for r in read_rows(out / TRIALS)}
    todo = [t for t in todo_plan if t not in done]
    log(f'{len(done)} trials done, {len(todo)} to run')
    ran = 0
    # A batch is the trials of one stage on one seed: run together, written together.
    batches: List[List[Tuple[str, int]]] = []
    for name, seed in todo:
        if batches and batches[-1][0][1] == seed and len(batches[-1]) < max(jobs, 1):
            batches[-1].append((name, seed))
        else:
            batches.append([(name, seed)])
    for batch in batches:
        if limit is not None and ran >= limit:
            break
        specs = [fig10.trial_spec(entries[n], fig10.with_offset(entries[n], base[n], found),
                                  cfg, s, 0, shapes) for n, s in batch]
        for spec, (n, s) in zip(specs, batch):
            spec.label = f'{n}-seed{s}'
        started = time.monotonic()
        results = execute(specs, f'seed {batch[0][1]}')
        wall = time.monotonic() - started
        per = fig10.seeded_metrics(results)
        rows = []
        for n, s in batch:
            m = per.get(entries[n]['label'], {}).get(s)
            if m is not None:
                rows.append(_row(entries[n], s, m, wall))
        _append(out / TRIALS, rows)
        ran += len(rows)
        log(f'seed {batch[0][1]}: ' + ', '.join(
            f"{r['controller']} {float(r['cycles_per_metre']):.2f}" for r in rows) +
            f' ({wall:.0f} s, load {os.getloadavg()[0]:.1f})')
    return ran


# ------------------------------------------------------------------------------ verdicts
@dataclass(frozen=True)
class Hypothesis:
    """One registered hypothesis "a beats b" (lower cycles per metre) and its outcome."""

    family: str
    name: str
    a: str
    b: str
    layouts: int          # complete pairs
    wins: int
    ties: int
    losses: int
    ratio: float          # median of a / b over the layouts
    p: float              # two-sided Wilcoxon signed-rank (1 when incomplete)
    adjusted: float       # Holm within the family
    complete: bool
    verdict: str


def _metrics(rows: Sequence[Mapping[str, str]]) -> Dict[str, Dict[int, fig10.TrialMetric]]:
    per: Dict[str, Dict[int, fig10.TrialMetric]] = {}
    for r in rows:
        m = fig10.TrialMetric(float(r['duration_s']), float(r['cycles']),
                              float(r['distance_m']), float(r['head_arc_m']),
                              float(r['displacement_m']), bool(int(r['exited'])),
                              int(r['sign_flips']))
        per.setdefault(r['controller'], {})[int(r['seed'])] = m
    return per


def verdicts(reg: Mapping[str, Any], rows: Sequence[Mapping[str, str]]) -> List[Hypothesis]:
    """The registered hypotheses' verdicts on the trials in `rows`.

    Each link of a hypothesis is tested on the registered seeds only, and only when both of
    its controllers have every one of them; a hypothesis is the chain of its links (all
    supported: supported; any not supported: not supported). Holm runs over every link of
    the family, incomplete ones at p = 1.

    :param reg: :func:`registration` (``hypotheses``: families of {name, links}).
    :param rows: :func:`read_rows`.
    :return: one entry per link, in the registered order.
    """
    seeds = [int(s) for s in reg['seeds']]
    level = float(reg.get('level', 0.05))
    per = _metrics([r for r in rows if int(r['seed']) in seeds])
    out = []
    for family in reg['hypotheses']:
        links = [(h['name'], a, b) for h in family['claims'] for a, b in h['links']]
        tests = []
        for name, a, b in links:
            complete = all(s in per.get(a, {}) and s in per.get(b, {}) for s in seeds)
            shared = {k: dict(v) for k, v in per.items() if k in (a, b)}
            if a in shared and b in shared:
                c = fig10.compare(a, b, shared)
                tests.append((c, complete))
            else:
                tests.append((None, False))
        pvalues = [c.test.p_two_sided if done else 1.0 for c, done in tests]
        adjusted = st.holm(pvalues) if pvalues else []
        for (name, a, b), (c, done), p, adj in zip(links, tests, pvalues, adjusted):
            verdict = st.verdict(adj, c.test.p_less < c.test.p_greater, level) \
                if done else 'not run' if c is None else 'incomplete'
            out.append(Hypothesis(family['family'], name, a, b,
                                  c.layouts if c else 0, c.wins if c else 0,
                                  c.ties if c else 0, c.losses if c else 0,
                                  c.ratio if c else math.nan, p, adj, done, verdict))
    return out


def claim_verdicts(links: Sequence[Hypothesis]) -> List[Tuple[str, str, str]]:
    """Each claim's verdict from its links' (in order of first appearance).

    :param links: :func:`verdicts`.
    :return: (family, claim, verdict); a claim with a link not complete is 'incomplete'
        unless a complete link already refutes it ('not run' when no link has a trial).
    """
    order: Dict[Tuple[str, str], List[Hypothesis]] = {}
    for h in links:
        order.setdefault((h.family, h.name), []).append(h)
    out = []
    for (family, name), hs in order.items():
        done = [h.verdict for h in hs if h.complete]
        if st.NOT_SUPPORTED in done:
            verdict = st.NOT_SUPPORTED
        elif all(h.verdict == 'not run' for h in hs):
            verdict = 'not run'
        elif len(done) < len(hs):
            verdict = 'incomplete'
        else:
            verdict = st.combine(done)
        out.append((family, name, verdict))
    return out


def report(reg: Mapping[str, Any], out: Path) -> str:
    """The verdicts and the per-controller counts as Markdown (written to out with a chart).

    :param reg: :func:`registration`.
    :param out: the output directory of the run.
    :return: the Markdown text.
    """
    out = Path(out)
    rows = read_rows(out / TRIALS)
    seeds = {int(s) for s in reg['seeds']}
    links = verdicts(reg, rows)
    per = _metrics([r for r in rows if int(r['seed']) in seeds])
    cfg = experiment(reg)
    stats = fig10.statistics_config(cfg)
    lines = [f'| controller | trials done (of {len(seeds)}) | median cycles per metre [95 % CI] | '
             'geometric mean | left the hull | trials with a sign flip |',
             '|---|---:|---|---:|---:|---:|']
    charted: Dict[str, Dict[int, fig10.TrialMetric]] = {}
    summaries: Dict[str, Dict[str, Any]] = {}
    for e in fig10.controller_entries(cfg):
        name = fig10.entry_name(e)
        values = list(per.get(name, {}).values())
        if not values:
            lines.append(f"| {e['label']} (`{name}`) | 0 | | | | |")
            continue
        sm = fig10.controller_summary(values, stats)
        charted[e['label']], summaries[e['label']] = per[name], sm
        flips = sum(1 for m in values if m.flips)
        lines.append(f"| {e['label']} (`{name}`) | {len(values)} | {sm['median']:.2f} "
                     f"[{sm['median_ci'][0]:.2f}, {sm['median_ci'][1]:.2f}] | "
                     f"{sm['geometric_mean']:.2f} | {sm['exited']}/{len(values)} | "
                     f"{flips}/{len(values)} |")
    lines += ['', '| family | hypothesis | link (a < b) | complete pairs | a better / ties / b '
              'better | median ratio a/b | p (two-sided) | Holm | verdict |',
              '|---|---|---|---:|---|---:|---:|---:|---|']
    for h in links:
        lines.append(f'| {h.family} | {h.name} | `{h.a}` < `{h.b}` | {h.layouts} | '
                     f'{h.wins} / {h.ties} / {h.losses} | {h.ratio:.3g} | {h.p:.3g} | '
                     f'{h.adjusted:.3g} | {h.verdict} |')
    lines += ['', '| family | claim | verdict |', '|---|---|---|']
    lines += [f'| {f} | {n} | **{v}** |' for f, n, v in claim_verdicts(links)]
    text = '\n'.join(lines) + '\n'
    (out / 'fig10_verdicts.md').write_text(text)
    if charted:
        fig10.plot(charted, list(charted), out / 'fig10_chart.png', cfg, summaries)
    return text


def classes(reg: Mapping[str, Any], out: Path) -> Dict[str, Dict[str, int]]:
    """Each recorded trial's class (:mod:`outcomes`; exploratory), a CSV and one picture each.

    Reads the traces the run left under ``run_root``; a trial whose trace is gone keeps the
    class ``fig10_classes.csv`` already gives it (traces are not committed, the CSV is), and
    is left out if it has none. Writes ``fig10_classes.csv`` and ``fig10_classes.png`` (the
    first trial of each class with a trace, in the run's order, and the window amplitudes of
    the first jammed compliant trial).

    :param reg: :func:`registration`.
    :param out: the output directory of the run.
    :return: controller -> class -> trials.
    """
    from shape_compliance.experiments import outcomes
    from shape_compliance.experiments.trace import Trace
    out = Path(out)
    cfg = experiment(reg)
    entries = {fig10.entry_name(e): e for e in fig10.controller_entries(cfg)}
    base = fig10.base_controllers(cfg, list(entries.values()))
    shapes = fig10.layout_shapes(base)
    root = Path(reg.get('run_root', 'runs/preregistered'))
    known = {}
    if (out / 'fig10_classes.csv').exists():
        with open(out / 'fig10_classes.csv', newline='', encoding='utf-8') as handle:
            known = {(r['controller'], int(r['seed'])): r['class']
                     for r in csv.DictReader(handle)}
    found: Dict[Tuple[str, int], str] = {}
    examples: Dict[str, Any] = {}
    jam = None
    for r in read_rows(out / TRIALS):
        name, seed = r['controller'], int(r['seed'])
        path = root / f'{name}-seed{seed}' / 'trace.npz'
        if not path.exists():
            if (name, seed) in known:
                found[(name, seed)] = known[(name, seed)]
            continue
        trace = Trace.load(path)
        kind = outcomes.classify(trace)
        found[(name, seed)] = kind
        if kind not in examples:
            spec = fig10.trial_spec(entries[name], base[name], cfg, seed, 0, shapes)
            pegs = yaml.safe_load(spec.bridge['pegs'])
            examples[kind] = (trace, pegs, f"{entries[name]['label']}, seed {seed}")
        if jam is None and kind == 'jammed at a peg' and not name.endswith('_rigid') and \
                name != 'fig10_cpg':
            jam = trace
            jam.meta['label'] = f"{entries[name]['label']}, seed {seed}"
    lines = ['controller,seed,class'] + [f'{n},{s},{k}' for (n, s), k in found.items()]
    (out / 'fig10_classes.csv').write_text('\n'.join(lines) + '\n')
    if examples:
        ordered = {k: examples[k] for k in outcomes.CLASSES if k in examples}
        outcomes.class_figure(ordered, out / 'fig10_classes.png', jam)
    per: Dict[str, Dict[str, int]] = {}
    for name in entries:
        mine = {s: k for (n, s), k in found.items() if n == name}
        if mine:
            per[name] = outcomes.counts(mine)
    return per


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``experiment preregistered run|report``.

    :param argv: arguments after ``preregistered``.
    :return: exit status.
    """
    parser = argparse.ArgumentParser(prog='experiment preregistered',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('action', choices=('run', 'report', 'classes'))
    parser.add_argument('--registration', default='fig10_preregistered',
                        help='config/experiments/<stem>.yaml or a path')
    parser.add_argument('--output', type=Path, default=Path('docs/results/preregistered'))
    parser.add_argument('--jobs', type=int, default=2)
    parser.add_argument('--limit', type=int, default=None, help='new trials at most')
    args = parser.parse_args(argv)
    reg = registration(args.registration)
    if args.action == 'classes':
        for name, count in classes(reg, args.output).items():
            print(name, ', '.join(f'{k} {v}' for k, v in count.items() if v))
        return 0
    if args.action == 'run':
        run(reg, args.output, args.jobs, args.limit)
    print(report(reg, args.output))
    return 0


if __name__ == '__main__':
    sys.exit(main())
