"""Fig. 10's sensitivity to the rotor inertia and gear efficiency (issue 21), resumable.

The registration is ``config/experiments/fig10_sensitivity.yaml``: one Fig. 10 registration
(:mod:`shape_compliance.experiments.preregistered`) whose ``points`` each add their ``sea``
parameters. ``run`` takes the seeds in order and runs every point on a seed before the next
seed, each point into ``<output>/<point>/`` (its trials CSV, its offsets); finished trials are
skipped, so the same command resumes. ``report`` writes each point's verdicts and prints the
registered S1 (cycles per metre, point over default) and S2 (the twin link's verdict).
"""

import argparse
from pathlib import Path
import statistics
from typing import Any, Dict, List, Mapping

from shape_compliance.experiments import preregistered as pr

NAME = 'fig10_sensitivity'
OUTPUT = Path('docs/results/issue21/fig10_sensitivity')


def point_registration(reg: Mapping[str, Any], point: str) -> Dict[str, Any]:
    """The registration of one point: the common ``set`` with the point's ``sea`` added.

    :param reg: the sensitivity registration.
    :param point: a name of its ``points``.
    :return: a registration :func:`preregistered.run` takes.
    """
    sea = reg['points'][point]
    return dict(reg, set=dict(reg['set'], **({'sea': dict(sea)} if sea else {})))


def run(reg: Mapping[str, Any], out: Path, jobs: int) -> None:
    """Every point on every seed, seed after seed."""
    for seed in reg['seeds']:
        for point in reg['points']:
            one = dict(point_registration(reg, point), seeds=[seed])
            pr.run(one, out / point, jobs, log=lambda line, p=point: _log(f'{p}: {line}'))


def report(reg: Mapping[str, Any], out: Path) -> None:
    """Print S1 and S2 over the layouts every point finished."""
    rows = {p: {(r['controller'], int(r['seed'])): r for r in pr.read_rows(out / p / pr.TRIALS)}
            for p in reg['points']}
    controllers = [c for stage in reg['order'] for c in stage['controllers']]
    seeds = [int(s) for s in reg['seeds']
             if all((c, int(s)) in rows[p] for p in rows for c in controllers)]
    missing = sorted(set(int(s) for s in reg['seeds']) - set(seeds))
    print(f'layouts finished at every point: {seeds}; left out: {missing or "none"}')
    low, high = reg['band']
    default = rows['default']
    for point in reg['points']:
        one = dict(point_registration(reg, point), seeds=seeds)
        pr.report(one, out / point)
        for h in pr.verdicts(one, list(rows[point].values())):
            print(f'\n{point}: S2 {h.a} < {h.b}: {h.wins} / {h.ties} / {h.losses}, median '
                  f'ratio {h.ratio:.3g}, p {h.p:.3g}: {h.verdict}')
        if point == 'default':
            continue
        passed = True
        for c in controllers:
            ratios = [_cpm(rows[point][c, s]) / _cpm(default[c, s]) for s in seeds]
            exits = [sum(int(r[c, s]['exited']) for s in seeds) for r in (rows[point], default)]
            median = statistics.median(ratios) if ratios else float('nan')
            ok = low <= median <= high and abs(exits[0] - exits[1]) <= reg['exit_difference']
            passed &= ok
            print(f'  S1 {c}: ratios {[round(v, 2) for v in ratios]}, median {median:.2f}; '
                  f'exits {exits[0]} against {exits[1]}: {"PASS" if ok else "FAIL"}')
        print(f'  S1 at {point}: {"holds" if passed else "fails"}')


def _log(line: str) -> None:
    print(line, flush=True)


def _cpm(row: Mapping[str, str]) -> float:
    return float(row['cycles_per_metre'])


def main(argv: List[str] = None) -> int:
    """Command line: run | report."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('action', choices=('run', 'report'))
    parser.add_argument('--registration', default=NAME)
    parser.add_argument('--output', type=Path, default=OUTPUT)
    parser.add_argument('--jobs', type=int, default=2)
    args = parser.parse_args(argv)
    reg = pr.registration(args.registration)
    if args.action == 'run':
        run(reg, args.output, args.jobs)
    report(reg, args.output)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
