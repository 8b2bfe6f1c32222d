"""Trials per minute on 1 and 2 workers, fork pool against a local Dask cluster, and overhead.

A batch of Fig. 10 trials (nine windows, the protocol's layouts, ``--duration`` simulated
seconds each, no calibration) runs first in this process (the floor: a trial's wall time T,
simulator construction and trace file included), then on each engine with 1 and with 2
workers. Printed per run: trials per minute, the speed-up from 1 to 2 workers (goal >= 1.8),
and the engine's overhead per trial, (wall x workers - n T) / n against T (goal <= 2 %; with 2
workers it includes any worker idle at the end of the batch). The fork pool with one job runs
in this process, so its 1-worker figure is the floor itself. The local Dask cluster's
start-up is timed apart (it is paid once per command). The load average is printed before
and after: on a shared machine the figures are only as good as the cores that were free.
"""

import argparse
import os
import tempfile
import time
from pathlib import Path

from shape_compliance.experiments.figures import fig10
from shape_compliance.experiments.configs import experiment_config
from shape_compliance.experiments.executor import Executor


def _specs(trials: int, duration: float):
    cfg = dict(experiment_config('fig10'), duration=duration, calibrate_offset=False,
               only='fig10_nine_windows')
    return fig10.specs(cfg, 0, trials)


def _batch(execute, specs):
    started = time.monotonic()
    runs = execute(specs, 'bench')
    wall = time.monotonic() - started
    assert len(runs) == len(specs), execute.failures
    return wall, runs


def main() -> int:
    """Run the batches and print the figures.

    :return: 0.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--trials', type=int, default=4, help='trials per batch')
    parser.add_argument('--duration', type=float, default=20.0, help='simulated s per trial')
    parser.add_argument('--engines', default='pool,dask')
    args = parser.parse_args()
    print(f'load average before: {" ".join(f"{v:.2f}" for v in os.getloadavg())}, '
          f'{os.cpu_count()} cores; {args.trials} trials of {args.duration:g} s simulated')
    specs = _specs(args.trials, args.duration)
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        floor, _ = _batch(Executor('fast', 1, Path(tmp) / 'inline', 'in process'), specs)
        trial = floor / len(specs)
        print(f'in process: {len(specs) / floor * 60:5.2f} trials/min, a trial T = '
              f'{trial:.2f} s wall')
        for engine in args.engines.split(','):
            for workers in (1, 2):
                root = Path(tmp) / f'{engine}{workers}'
                start = 0.0
                if engine == 'pool':
                    wall, _ = _batch(Executor('fast', workers, root, 'pool'), specs)
                else:
                    from shape_compliance.experiments.cluster import client, DaskExecutor
                    t0 = time.monotonic()
                    with client(workers=workers) as c:
                        c.wait_for_workers(workers)
                        start = time.monotonic() - t0
                        wall, _ = _batch(DaskExecutor(c, 'fast', root, 'dask'), specs)
                overhead = (wall * workers - floor) / len(specs)
                results[(engine, workers)] = len(specs) / wall * 60.0
                print(f'{engine:4s} {workers} worker(s): {results[(engine, workers)]:5.2f} '
                      f'trials/min, wall {wall:6.1f} s, overhead {overhead:+.3f} s per trial '
                      f'({100 * overhead / trial:+.1f} % of T)'
                      + (f', cluster start-up {start:.1f} s' if start else ''))
    for engine in args.engines.split(','):
        ratio = results[(engine, 2)] / results[(engine, 1)]
        print(f'{engine}: 2 workers / 1 worker = {ratio:.2f} x (goal >= 1.8)')
    print(f'load average after: {" ".join(f"{v:.2f}" for v in os.getloadavg())}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
