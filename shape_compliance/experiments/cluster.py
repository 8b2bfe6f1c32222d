"""Trials on a Dask distributed cluster: a local one on this machine's cores, or one elsewhere.

A fast-mode trial is a pure function of its :class:`RunSpec` (:func:`executor.run_job`), so any
worker that has this package installed can run it and the same spec gives the same trace
there as in this process. :class:`DaskExecutor` is the runner's executor on a cluster:

* ``LocalCluster`` (default): one worker process per core, one thread each, under nannies;
* ``--scheduler tcp://HOST:PORT``: an existing cluster (``dask scheduler`` on one machine,
  ``dask worker tcp://HOST:8786 --nthreads 1`` on each, the package installed on every one).

Results come back as each trial finishes (into the progress line); a worker that dies has
its trials run again elsewhere by the scheduler (up to ``distributed.scheduler.allowed-failures``
times per trial). Traces are written by this process, not by the workers, so a remote cluster
needs no shared disk. Nodes mode starts ROS processes on the machine that runs it and stays
with the local executor.
"""

import contextlib
import logging
from typing import Iterator, List, Optional, Tuple
import uuid

from shape_compliance.experiments.lockstep import save_run
from shape_compliance.experiments.progress import Progress
from shape_compliance.experiments.run_spec import RunSpec
from shape_compliance.experiments.executor import Executor, longest_first, run_job
from shape_compliance.experiments.trace import Trace


def remote_job(mode: str, spec: RunSpec) -> Tuple[Optional[Trace], str]:
    """What a worker runs: one trial, its files left to the caller.

    :param mode: 'fast'.
    :param spec: the run spec.
    :return: (trace, '') or (None, the traceback's text).
    """
    return run_job((mode, spec), _NoProgress())


class _NoProgress:
    """A worker reports a trial when it ends, not second by second."""

    def advance(self, amount: float) -> None:
        """Ignore intermediate progress.

        :param amount: simulated seconds.
        """


@contextlib.contextmanager
def client(scheduler: Optional[str] = None, workers: int = 1) -> Iterator['object']:
    """A Dask client: on the cluster at `scheduler`, else on a new local cluster.

    :param scheduler: address of an existing scheduler (``tcp://HOST:PORT``), or None.
    :param workers: worker processes of the local cluster (one thread each).
    :return: a context manager yielding a ``distributed.Client``; a local cluster is shut
        down on exit.
    """
    from distributed import Client, LocalCluster
    if scheduler:
        with Client(scheduler) as c:
            yield c
        return
    # No dashboard (it needs bokeh and a port) and quiet logs: the progress line is the view.
    with LocalCluster(n_workers=max(1, int(workers)), threads_per_worker=1, processes=True,
                      dashboard_address=None, silence_logs=logging.ERROR) as cluster, \
            Client(cluster) as c:
        yield c


class DaskExecutor(Executor):
    """The runner's executor on a Dask cluster (fast mode)."""

    def __init__(self, dask_client, mode: str, run_root, label: str,
                 timeout: Optional[float] = None) -> None:
        """Prepare.

        :param dask_client: a connected ``distributed.Client``.
        :param mode: 'fast' (nodes mode runs ROS processes and is not sent to a cluster).
        :param run_root: where per-run data goes (written by this process).
        :param label: progress-line label.
        :param timeout: longest wall time for one batch of runs [s] (None: no limit).
        """
        if mode != 'fast':
            raise ValueError('the Dask executor runs fast mode only; nodes mode runs locally')
        workers = len(dask_client.scheduler_info().get('workers', {})) or 1
        super().__init__(mode, workers, run_root, label)
        self.client = dask_client
        self.timeout = timeout

    def sibling(self, mode: str) -> 'Executor':
        """An executor on the same cluster (or a local one for nodes mode).

        :param mode: 'fast' or 'nodes'.
        :return: the executor.
        """
        if mode != 'fast':
            return Executor(mode, 1, self.run_root, self.label)
        return type(self)(self.client, mode, self.run_root, self.label, self.timeout)

    def _execute(self, specs: List[RunSpec], bar: Progress, out: List[Optional[Trace]]
                 ) -> None:
        from distributed import as_completed
        batch = uuid.uuid4().hex[:8]
        futures = {}
        for rank, i in enumerate(longest_first(specs)):
            spec = specs[i]
            # Workers write nothing: the trace comes back and is saved here.
            remote = RunSpec(**{**spec.__dict__, 'trace_path': '', 'run_dir': ''})
            future = self.client.submit(remote_job, self.mode, remote, pure=False,
                                        key=f'trial-{spec.label}-{batch}',
                                        priority=len(specs) - rank)
            futures[future] = i
        for future in as_completed(list(futures), timeout=self.timeout):
            i = futures.pop(future)
            spec = specs[i]
            try:
                trace, error = future.result()
            except Exception as exc:   # noqa: B902 - KilledWorker, lost connection, ...
                trace, error = None, f'{type(exc).__name__}: {exc}'
            future.release()
            if trace is not None and spec.trace_path:
                save_run(spec, trace)
            if trace is not None:
                bar.advance(float(trace.meta.get('duration', spec.duration)))
            self._done(i, spec, trace, error, out, bar)
