"""What a figure module gives the experiment runner, and the common one-stage protocol.

A figure module (``fig2``, ..., ``fig10``) describes its runs as :class:`RunSpec` values,
has them run by the runner's executor (fast or nodes mode, in parallel) and turns the traces
into its figure and rows of the results table. Most figures need one stage
(:func:`run_then_report`); Figs. 9 and 10 calibrate a feed-forward term first and write their
own ``run``.
"""

from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Protocol, runtime_checkable, Sequence
from typing import Tuple

from shape_compliance.experiments.run_spec import RunSpec
from shape_compliance.experiments.trace import Trace

#: One row of the results table (experiment, mode, variant, trials, metric, value, check...).
Row = Dict[str, Any]
Runs = List[Tuple[RunSpec, Trace]]
#: The runner's executor: runs specs (in parallel) and returns the runs that succeeded.
Execute = Callable[[Sequence[RunSpec], str], Runs]


@runtime_checkable
class FigureModule(Protocol):
    """The functions every figure module defines."""

    def specs(self, cfg: Mapping[str, Any], seed: int, trials: int) -> List[RunSpec]:
        """The runs of the experiment (the main stage)."""

    def report(self, cfg: Mapping[str, Any], runs: Runs, out: Path, mode: str) -> List[Row]:
        """Analyse the runs, write the figure, return the results rows."""

    def run(self, cfg: Dict[str, Any], seed: int, trials: int, execute: Execute, out: Path,
            mode: str) -> List[Row]:
        """The whole protocol: every stage, then the report."""


def run_then_report(specs: Callable[..., List[RunSpec]], report: Callable[..., List[Row]]
                    ) -> Callable[..., List[Row]]:
    """The ``run`` of a one-stage figure: execute ``specs``, then ``report`` what succeeded.

    :param specs: the module's ``specs``.
    :param report: the module's ``report``.
    :return: the module's ``run``.
    """
    def run(cfg: Dict[str, Any], seed: int, trials: int, execute, out: Path,
            mode: str) -> List[Row]:
        runs = execute(specs(cfg, seed, trials))
        if not runs:
            raise RuntimeError('every run failed:\n' + '\n'.join(execute.failures))
        return report(cfg, runs, out, mode)

    run.__doc__ = f'Run ``specs`` and ``report`` them ({specs.__module__}).'
    return run
