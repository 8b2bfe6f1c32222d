"""Runs lists of run specs on this machine: in this process or on a fork pool, with one
progress line in simulated seconds. The figure modules call an executor; :mod:`engines` picks
one (this pool, or a Dask cluster from :mod:`cluster`).
"""

from dataclasses import replace
import multiprocessing
import os
from pathlib import Path
import queue
import sys
import traceback
from typing import Any, List, Optional, Sequence, Tuple

from shape_compliance.experiments.lockstep import check_rates, run_fast
from shape_compliance.experiments.progress import Progress
from shape_compliance.experiments.run_spec import RunSpec
from shape_compliance.experiments.trace import ShortRecording, Trace

#: Controller and pose samples a run must hold to be analysed (a start and an end).
MIN_SAMPLES = 2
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

    :param job: (mode, spec) or (mode, spec, composed): nodes mode with controller and bridge
        as nodes of one process when composed.
    :param progress: where simulated seconds go (default: the pool's queue, if any).
    :return: (trace, '') or (None, the traceback's text; one line for a short recording).
    """
    mode, spec = job[:2]
    composed = bool(job[2]) if len(job) > 2 else False
    progress = progress or _QueueProgress()
    try:
        if mode == 'fast':
            return run_fast(spec, progress), ''
        from shape_compliance.experiments.node_runs import run_spec
        trace = run_spec(spec, Path(spec.run_dir), composed=composed)
        progress.advance(float(trace.meta.get('duration', spec.duration)))
        return trace, ''
    except ShortRecording as exc:
        return None, str(exc)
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

    def __init__(self, mode: str, jobs: int, run_root: Path, label: str,
                 composed: bool = False) -> None:
        """Prepare.

        :param mode: 'fast' or 'nodes'.
        :param jobs: worker processes (1: in this process).
        :param run_root: where per-run data goes.
        :param label: progress-line label.
        :param composed: nodes mode: controller and bridge as nodes of one process.
        """
        self.mode, self.jobs, self.run_root, self.label = mode, max(1, int(jobs)), \
            Path(run_root), label
        self.composed = bool(composed)
        self.failures: List[str] = []

    def sibling(self, mode: str) -> 'Executor':
        """An executor like this one for another mode (Fig. 10 calibrates in fast mode).

        :param mode: 'fast' or 'nodes'.
        :return: the executor.
        """
        return Executor(mode, self.jobs, self.run_root, self.label, self.composed)

    def __call__(self, specs: Sequence[RunSpec], what: str = 'runs'
                 ) -> List[Tuple[RunSpec, Trace]]:
        """Run every spec; [(spec, trace)] in the order given (failed runs left out).

        :param specs: run specs.
        :param what: progress-line text.
        :return: the runs that succeeded.
        """
        specs = self._prepare(specs)
        check_rates(specs)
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
                trace, error = run_job((self.mode, spec, self.composed), bar)
                self._done(i, spec, trace, error, out, bar)
            return
        ctx = multiprocessing.get_context('fork')
        progress_queue = ctx.Queue()
        finished: 'queue.Queue[Tuple[int, Any]]' = queue.Queue()
        with ctx.Pool(jobs, initializer=_init_worker, initargs=(progress_queue,)) as pool:
            # Longest first, so the last worker does not start a long run alone.
            for i in longest_first(specs):
                pool.apply_async(run_job, ((self.mode, specs[i], self.composed),),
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
        if trace is not None:
            # Every analysis needs a start and an end: fewer samples fail the run here, in
            # one line, instead of in the middle of a report.
            try:
                trace.require(f'{spec.name} analysis', control=MIN_SAMPLES,
                              poses=MIN_SAMPLES if spec.pose_rate > 0 else 0)
            except ShortRecording as exc:
                trace, error = None, str(exc)
        if trace is None:
            self.failures.append(f"{spec.label}: {error}")
            sep = '\n' if '\n' in error.strip() else ' '
            print(f'\nrun {spec.label} failed:{sep}{error}', file=sys.stderr)
            return
        out[i] = trace
        # An early stop leaves simulated seconds unreported: count them as done.
        bar.done = min(bar.total, bar.done + max(0.0, float(spec.duration)
                                                 - float(trace.meta.get('duration', 0.0))))
