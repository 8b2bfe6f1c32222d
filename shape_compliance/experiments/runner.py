"""The paper's experiments end to end: ``experiment fig2|fig5|fig6|fig7|fig9|fig10``.

Each experiment is defined by ``config/experiments/<name>.yaml`` (scenario, controller config,
durations, checks) and a module ``shape_compliance.experiments.<name>`` that turns it into run
specs, analyses the traces and draws the figure. Modes:

* ``fast``: in this process (or ``--jobs`` worker processes), simulator and controller in
  lockstep with the same core and simulator code the nodes use, no ROS;
* ``nodes``: through the real nodes (recorder, controller, bridge) in lockstep, as ``demo``
  does; every run leaves a bag.

Output (``--output``, default ``runs/experiments``): the figure PNGs and the results table
``results.csv``/``results.md`` (a rerun replaces its own rows); per-run data (traces as .npz,
bags, logs, parameter files) under ``runs/<experiment>-<mode>/``.
"""

import argparse
import contextlib
from dataclasses import replace
from datetime import datetime
import importlib
import multiprocessing
import os
from pathlib import Path
import queue
import sys
import time
import traceback
from typing import Any, Callable, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple

from shape_compliance.experiments import results
from shape_compliance.experiments.configs import experiment_config
from shape_compliance.experiments.figure import FigureModule
from shape_compliance.experiments.lockstep import run_fast
from shape_compliance.experiments.progress import Progress
from shape_compliance.experiments.run_spec import RunSpec
from shape_compliance.experiments.trace import Trace

EXPERIMENTS = ('fig2', 'fig5', 'fig6', 'fig7', 'fig9', 'fig10')

_QUEUE = None   # worker side: where progress in simulated seconds goes


def default_jobs() -> int:
    """Worker processes by default: every core.

    :return: os.cpu_count() (1 if unknown).
    """
    return os.cpu_count() or 1


class _QueueProgress:
    """Worker-side progress: simulated seconds go to the parent's queue."""

    def advance(self, amount: float) -> None:
        """Report `amount` simulated seconds.

        :param amount: seconds.
        """
        if _QUEUE is not None and amount > 0:
            _QUEUE.put(float(amount))


def _init_worker(progress_queue) -> None:
    global _QUEUE
    _QUEUE = progress_queue


def run_job(job: Tuple[str, RunSpec], progress=None) -> Tuple[Optional[Trace], str]:
    """Run one spec: a pure function of it in fast mode (the same spec, the same trace).

    :param job: (mode, spec).
    :param progress: where simulated seconds go (default: the pool's queue, if any).
    :return: (trace, '') or (None, the traceback's text).
    """
    mode, spec = job
    progress = progress or _QueueProgress()
    try:
        if mode == 'fast':
            return run_fast(spec, progress), ''
        from shape_compliance.experiments.node_runs import default_domain, run_spec
        trace = run_spec(spec, Path(spec.run_dir), default_domain(spec.index))
        progress.advance(float(trace.meta.get('duration', spec.duration)))
        return trace, ''
    except Exception:   # noqa: B902 - reported with the spec's label by the parent
        return None, traceback.format_exc()


def longest_first(specs: Sequence[RunSpec]) -> List[int]:
    """Indices of the specs, longest simulated duration first (stable).

    :param specs: run specs.
    :return: the order in which to hand them out.
    """
    return sorted(range(len(specs)), key=lambda i: -float(specs[i].duration))


class Executor:
    """Runs lists of specs (in parallel), showing one progress line in simulated seconds."""

    def __init__(self, mode: str, jobs: int, run_root: Path, label: str) -> None:
        """Prepare.

        :param mode: 'fast' or 'nodes'.
        :param jobs: worker processes (1: in this process).
        :param run_root: where per-run data goes.
        :param label: progress-line label.
        """
        self.mode, self.jobs, self.run_root, self.label = mode, max(1, int(jobs)), \
            Path(run_root), label
        self.failures: List[str] = []

    def sibling(self, mode: str) -> 'Executor':
        """An executor like this one for another mode (Fig. 10 calibrates in fast mode).

        :param mode: 'fast' or 'nodes'.
        :return: the executor.
        """
        return Executor(mode, self.jobs, self.run_root, self.label)

    def __call__(self, specs: Sequence[RunSpec], what: str = 'runs'
                 ) -> List[Tuple[RunSpec, Trace]]:
        """Run every spec; [(spec, trace)] in the order given (failed runs left out).

        :param specs: run specs.
        :param what: progress-line text.
        :return: the runs that succeeded.
        """
        specs = self._prepare(specs)
        total = sum(float(s.duration) for s in specs)
        bar = Progress(f'{self.label} {what} ({len(specs)})', round(total), ' sim s')
        out: List[Optional[Trace]] = [None] * len(specs)
        self._execute(specs, bar, out)
        bar.close()
        return [(s, t) for s, t in zip(specs, out) if t is not None]

    def _prepare(self, specs: Sequence[RunSpec]) -> List[RunSpec]:
        specs = [replace(s, label=s.label or f'{s.name}-{i:02d}', index=i) for i, s in
                 enumerate(specs)]
        for spec in specs:
            run_dir = self.run_root / spec.label
            spec.run_dir = str(run_dir)
            spec.trace_path = spec.trace_path or str(run_dir / 'trace.npz')
        return specs

    def _execute(self, specs: List[RunSpec], bar: Progress, out: List[Optional[Trace]]
                 ) -> None:
        jobs = min(self.jobs, len(specs))
        if jobs <= 1:
            for i, spec in enumerate(specs):
                trace, error = run_job((self.mode, spec), bar)
                self._done(i, spec, trace, error, out, bar)
            return
        ctx = multiprocessing.get_context('fork')
        progress_queue = ctx.Queue()
        finished: 'queue.Queue[Tuple[int, Any]]' = queue.Queue()
        with ctx.Pool(jobs, initializer=_init_worker, initargs=(progress_queue,)) as pool:
            # Longest first, so the last worker does not start a long run alone.
            for i in longest_first(specs):
                pool.apply_async(run_job, ((self.mode, specs[i]),),
                                 callback=lambda r, i=i: finished.put((i, r)))
            remaining = len(specs)
            while remaining:
                try:
                    i, (trace, error) = finished.get(timeout=0.5)
                except queue.Empty:
                    self._drain(progress_queue, bar)
                    continue
                self._drain(progress_queue, bar)
                self._done(i, specs[i], trace, error, out, bar)
                remaining -= 1

    @staticmethod
    def _drain(progress_queue, bar: Progress) -> None:
        amount = 0.0
        while True:
            try:
                amount += progress_queue.get_nowait()
            except queue.Empty:
                break
        if amount:
            bar.advance(amount)

    def _done(self, i: int, spec: RunSpec, trace: Optional[Trace], error: str,
              out: List[Optional[Trace]], bar: Progress) -> None:
        if trace is None:
            self.failures.append(f"{spec.label}: {error}")
            print(f"\nrun {spec.label} failed:\n{error}", file=sys.stderr)
            return
        out[i] = trace
        # An early stop leaves simulated seconds unreported: count them as done.
        bar.done = min(bar.total, bar.done + max(0.0, float(spec.duration)
                                                 - float(trace.meta.get('duration', 0.0))))


#: Where the trials of fast mode run: 'pool' (fork pool of this machine, the default; see
#: README "Performance", bench_engine) or 'dask' (a Dask cluster, local or ``--scheduler``).
ENGINES = ('pool', 'dask')
#: Builds an executor: (mode, run_root, label) -> Executor.
MakeExecutor = Callable[[str, Path, str], Executor]


@contextlib.contextmanager
def engine(name: str = 'pool', jobs: Optional[int] = None, scheduler: Optional[str] = None
           ) -> Iterator[MakeExecutor]:
    """Where runs go: a factory of executors on the chosen engine, open for the block.

    :param name: 'pool' or 'dask' (implied by `scheduler`).
    :param jobs: worker processes (pool, local Dask cluster; default every core).
    :param scheduler: an existing Dask scheduler's address (``tcp://HOST:PORT``).
    :return: a context manager yielding ``make(mode, run_root, label) -> Executor``; nodes
        mode always runs on the local executor (one run at a time unless `jobs` says more).
    """
    if name not in ENGINES:
        raise ValueError(f'unknown engine {name!r}; known: {", ".join(ENGINES)}')
    if scheduler:
        name = 'dask'
    workers = default_jobs() if jobs is None else int(jobs)

    def local(mode: str, run_root: Path, label: str) -> Executor:
        return Executor(mode, workers if (mode == 'fast' or jobs is not None) else 1,
                        run_root, label)

    if name == 'pool':
        yield local
        return
    from shape_compliance.experiments import cluster
    with cluster.client(scheduler, workers) as dask_client:
        def make(mode: str, run_root: Path, label: str) -> Executor:
            if mode != 'fast':
                return local(mode, run_root, label)
            return cluster.DaskExecutor(dask_client, mode, run_root, label)
        yield make


def _module(name: str) -> FigureModule:
    module = importlib.import_module(f'shape_compliance.experiments.{name}')
    if not isinstance(module, FigureModule):
        raise TypeError(f'{module.__name__} is not a figure module (specs, report, run)')
    return module


def run_experiment(name: str, mode: str = 'fast', trials: Optional[int] = None, seed: int = 0,
                   output: Path = Path('runs/experiments'), jobs: Optional[int] = None,
                   overrides: Optional[Mapping[str, Any]] = None,
                   log: Callable[[str], None] = print,
                   make_executor: Optional[MakeExecutor] = None) -> List[Dict[str, str]]:
    """Run one experiment, write its figures and update the results table.

    :param name: experiment name (see :data:`EXPERIMENTS`).
    :param mode: 'fast' or 'nodes'.
    :param trials: trials per variant (default: the experiment config's).
    :param seed: base seed.
    :param output: results directory.
    :param jobs: worker processes (default: every core in fast mode, 1 in nodes mode).
    :param overrides: values to replace in the experiment config (tests shorten runs).
    :param log: where the summary lines go.
    :param make_executor: where the runs go (:func:`engine`; default the local pool with
        `jobs` workers).
    :return: the rows written.
    """
    if name not in EXPERIMENTS:
        raise ValueError(f'unknown experiment {name!r}; known: {", ".join(EXPERIMENTS)}')
    if mode not in ('fast', 'nodes'):
        raise ValueError("mode must be 'fast' or 'nodes'")
    cfg = experiment_config(name)
    cfg.update(overrides or {})
    trials = int(trials if trials is not None else cfg.get('trials', 1))
    if jobs is None:
        jobs = default_jobs() if mode == 'fast' else 1
    output = Path(output).resolve()
    output.mkdir(parents=True, exist_ok=True)
    module = _module(name)
    run_root = output / 'runs' / f'{name}-{mode}'
    execute = (make_executor(mode, run_root, name) if make_executor is not None
               else Executor(mode, jobs, run_root, name))
    started = time.monotonic()
    rows = module.run(cfg, seed, trials, execute, output, mode)
    wall = time.monotonic() - started
    stamp = datetime.now().strftime('%Y-%m-%d %H:%M')
    for row in rows:
        row.setdefault('wall_s', f'{wall:.0f}')
        row.setdefault('date', stamp)
        if execute.failures:
            row['details'] = f"{row.get('details', '')} ({len(execute.failures)} runs failed)"
    results.update(output, rows)
    for row in rows:
        log(f"{row['experiment']} [{row['mode']}] {row['variant']}: {row['metric']} = "
            f"{row['value']} {row.get('check', '')}  {row.get('details', '')}")
    log(f'{name} ({mode}): wall time {wall:.1f} s; results in {output / "results.md"}')
    return rows


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of the ``experiment`` console script.

    :param argv: command line (default sys.argv[1:]).
    :return: 0 when every run succeeded and every check passed, 1 otherwise, 2 on bad use.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ['sweep']:
        from shape_compliance.experiments import sweep
        return sweep.main(argv[1:])
    parser = argparse.ArgumentParser(prog='experiment', description=__doc__.split('\n\n')[0],
                                     epilog='experiment sweep --help: grids of config keys')
    parser.add_argument('name', choices=EXPERIMENTS + ('all',))
    parser.add_argument('--mode', choices=('fast', 'nodes'), default='fast')
    parser.add_argument('--trials', type=int, default=None,
                        help='trials per variant (default: the experiment config)')
    parser.add_argument('--seed', type=int, default=0, help='base seed')
    parser.add_argument('--output', type=Path, default=Path('runs/experiments'),
                        help='results directory (PNGs, results.csv/.md, runs/)')
    parser.add_argument('--jobs', type=int, default=None,
                        help='worker processes (default: all cores in fast mode, 1 in nodes)')
    parser.add_argument('--set', action='append', default=[], metavar='KEY=YAML',
                        help='override a top-level key of the experiment config')
    add_engine_arguments(parser)
    args = parser.parse_args(argv)
    import yaml
    overrides = {}
    for item in args.set:
        key, _, value = item.partition('=')
        overrides[key] = yaml.safe_load(value)
    names = EXPERIMENTS if args.name == 'all' else (args.name,)
    ok = True
    with engine(args.engine, args.jobs, args.scheduler) as make:
        for name in names:
            try:
                rows = run_experiment(name, args.mode, args.trials, args.seed, args.output,
                                      args.jobs, overrides, make_executor=make)
            except (RuntimeError, NotImplementedError, FileNotFoundError, ImportError) as exc:
                print(f'error: {name}: {exc}', file=sys.stderr)
                ok = False
                continue
            ok &= all(r.get('check', 'PASS') != 'FAIL' and 'failed' not in r.get('details', '')
                      for r in rows)
    return 0 if ok else 1


def add_engine_arguments(parser: argparse.ArgumentParser) -> None:
    """The options that say where the runs go (``--engine``, ``--scheduler``).

    :param parser: the command's parser.
    """
    parser.add_argument('--engine', choices=ENGINES, default='pool',
                        help='fast-mode trials on a fork pool of this machine (default) or on '
                             'a Dask cluster (a local one with --jobs workers)')
    parser.add_argument('--scheduler', default=None, metavar='tcp://HOST:PORT',
                        help='run fast-mode trials on this existing Dask cluster')


if __name__ == '__main__':
    sys.exit(main())
