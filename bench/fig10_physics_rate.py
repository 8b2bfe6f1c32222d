"""Fig. 10 at 500 Hz against 1 kHz physics (docs/preregistration-issue21.md), resumable.

``run``: for each seed, each configuration into ``runs/issue21/<config>/seed<S>/`` (skipped
when its trials file exists), with its wall time. ``report``: the pre-registered H1-H3 from
whatever finished.
"""

import argparse
import csv
from pathlib import Path
import statistics
import subprocess
import sys
import time
from typing import Dict, List

CONFIGS = {'p500c250': (500.0, 250.0), 'p1000c250': (1000.0, 250.0),
           'p1000c200': (1000.0, 200.0)}
SEEDS = list(range(2101, 2106))
ROOT = Path('runs/issue21')
TRIALS = 'fig10_trials_fast.csv'


def run(seeds: List[int]) -> None:
    """Run every configuration for every seed, skipping those that finished."""
    for seed in seeds:
        for name, (physics, control) in CONFIGS.items():
            out = ROOT / name / f'seed{seed}'
            if (out / TRIALS).exists():
                continue
            out.mkdir(parents=True, exist_ok=True)
            start = time.monotonic()
            subprocess.run([sys.executable, '-m', 'shape_compliance.experiments.runner',
                            'fig10', '--trials', '1', '--seed', str(seed), '--jobs', '1',
                            '--set', f'physics_rate={physics}',
                            '--set', f'control_rate={control}', '--output', str(out)],
                           check=True)
            (out / 'wall_s.txt').write_text(f'{time.monotonic() - start:.1f}\n')
            print(f'{name} seed {seed}: {time.monotonic() - start:.0f} s', flush=True)


def trials(name: str) -> Dict[int, Dict[str, Dict[str, str]]]:
    """seed -> controller -> the trial's row, for the finished seeds of one configuration."""
    out: Dict[int, Dict[str, Dict[str, str]]] = {}
    for path in sorted((ROOT / name).glob(f'seed*/{TRIALS}')):
        with open(path, newline='') as handle:
            for row in csv.DictReader(handle):
                out.setdefault(int(row['seed']), {})[row['controller']] = row
    return out


def wall(name: str, seed: int) -> float:
    """Wall time of one configuration's layout [s]."""
    return float((ROOT / name / f'seed{seed}' / 'wall_s.txt').read_text())


def report() -> None:
    """Print H1 (paired cycles-per-metre ratios, exits) and H3 (speed) from what finished."""
    fine, coarse = trials('p1000c250'), trials('p500c250')
    seeds = sorted(set(fine) & set(coarse))
    print(f'H1: layouts in both p500c250 and p1000c250: {seeds}')
    controllers = list(fine[seeds[0]]) if seeds else []
    for c in controllers:
        ratios = [float(coarse[s][c]['cycles_per_metre']) / float(fine[s][c]['cycles_per_metre'])
                  for s in seeds]
        exits = (sum(int(coarse[s][c]['exited']) for s in seeds),
                 sum(int(fine[s][c]['exited']) for s in seeds))
        median = statistics.median(ratios)
        ok = 0.8 <= median <= 1.25 and abs(exits[0] - exits[1]) <= 1
        print(f'  {c}: ratios {[round(r, 2) for r in ratios]}, median {median:.2f}; '
              f'exits {exits[0]} vs {exits[1]}: {"PASS" if ok else "FAIL"}')
    today = trials('p1000c200')
    both = sorted(set(today) & set(coarse))
    speed = [wall('p1000c200', s) / wall('p500c250', s) for s in both]
    if speed:
        median = statistics.median(speed)
        print(f'H3: layouts {both}: speed-ups {[round(v, 2) for v in speed]}, median '
              f'{median:.2f} ({"PASS" if median >= 1.6 else "FAIL"})')


def main() -> None:
    """Command line: run [seeds...] | report."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('action', choices=('run', 'report'))
    parser.add_argument('seeds', nargs='*', type=int, default=SEEDS)
    args = parser.parse_args()
    run(args.seeds) if args.action == 'run' else report()


if __name__ == '__main__':
    main()
