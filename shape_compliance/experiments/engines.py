"""Where the runs of an experiment go: this machine's fork pool or a Dask cluster."""

import argparse
import contextlib
from pathlib import Path
from typing import Callable, Iterator, Optional

from shape_compliance.experiments.executor import default_jobs, Executor

#: Where the trials of fast mode run: 'pool' (fork pool of this machine, the default; see
#: docs/performance.md, bench_engine) or 'dask' (a Dask cluster, local or ``--scheduler``).
ENGINES = ('pool', 'dask')
#: Builds an executor: (mode, run_root, label) -> Executor.
MakeExecutor = Callable[[str, Path, str], Executor]


@contextlib.contextmanager
def engine(name: str = 'pool', jobs: Optional[int] = None, scheduler: Optional[str] = None,
           composed: bool = False) -> Iterator[MakeExecutor]:
    """Where runs go: a factory of executors on the chosen engine, open for the block.

    :param name: 'pool' or 'dask' (implied by `scheduler`).
    :param jobs: worker processes (pool, local Dask cluster; default every core).
    :param scheduler: an existing Dask scheduler's address (``tcp://HOST:PORT``).
    :param composed: nodes mode runs controller and bridge as nodes of one process.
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
                        run_root, label, composed)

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


def add_engine_arguments(parser: argparse.ArgumentParser) -> None:
    """The options that say where the runs go (``--engine``, ``--scheduler``).

    :param parser: the command's parser.
    """
    parser.add_argument('--engine', choices=ENGINES, default='pool',
                        help='fast-mode trials on a fork pool of this machine (default) or on '
                             'a Dask cluster (a local one with --jobs workers)')
    parser.add_argument('--scheduler', default=None, metavar='tcp://HOST:PORT',
                        help='run fast-mode trials on this existing Dask cluster')
