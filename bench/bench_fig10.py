"""Wall time of the whole Fig. 10 protocol in fast mode (budget: 10 minutes on 2 cores).

Runs F_offset calibration for every controller and five trials each (``--trials``)
with ``--jobs`` worker processes, then prints the wall time, the simulated time and the
real-time factor per core. The results go to a temporary directory unless ``--output`` is
given.
"""

import argparse
import os
from pathlib import Path
import tempfile
import time

from shape_compliance.experiments.trace import Trace
from shape_compliance.experiments.runner import run_experiment

BUDGET_S = 600.0


def main() -> int:
    """Run the protocol once and print its wall time.

    :return: 0 within the budget, 1 over it.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--jobs', type=int, default=os.cpu_count() or 1)
    # The budget was set for five trials per controller; the documented protocol's 30 layouts
    # (config/experiments/fig10.yaml) take about six times as long.
    parser.add_argument('--trials', type=int, default=5)
    parser.add_argument('--output', type=Path, default=None)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = args.output or Path(tmp)
        start = time.monotonic()
        run_experiment('fig10', 'fast', args.trials, 0, out, args.jobs, log=lambda _: None)
        wall = time.monotonic() - start
        simulated = sum(float(Trace.load(p).meta.get('duration', 0.0))
                        for p in (out / 'runs' / 'fig10-fast').glob('*/trace.npz'))
    print(f'fig10 fast protocol: wall {wall:.1f} s with {args.jobs} jobs, {simulated:.0f} s '
          f'simulated (calibration included), {simulated / wall / args.jobs:.2f} x real time '
          f'per job; budget {BUDGET_S:.0f} s: {"OK" if wall <= BUDGET_S else "OVER"}')
    return 0 if wall <= BUDGET_S else 1


if __name__ == '__main__':
    raise SystemExit(main())
