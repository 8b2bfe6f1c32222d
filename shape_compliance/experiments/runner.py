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
from datetime import datetime
import importlib
from pathlib import Path
import sys
import time
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence

from shape_compliance.experiments import results
from shape_compliance.experiments.configs import experiment_config
from shape_compliance.experiments.engines import add_engine_arguments, engine, MakeExecutor
from shape_compliance.experiments.executor import default_jobs, Executor
from shape_compliance.experiments.figure import FigureModule
from shape_compliance.experiments.trace import ShortRecording

EXPERIMENTS = ('fig2', 'fig5', 'fig6', 'fig7', 'fig9', 'fig10')


def _module(name: str) -> FigureModule:
    module = importlib.import_module(f'shape_compliance.experiments.figures.{name}')
    if not isinstance(module, FigureModule):
        raise TypeError(f'{module.__name__} is not a figure module (specs, report, run)')
    return module


def run_experiment(name: str, mode: str = 'fast', trials: Optional[int] = None, seed: int = 0,
                   output: Path = Path('runs/experiments'), jobs: Optional[int] = None,
                   overrides: Optional[Mapping[str, Any]] = None,
                   log: Callable[[str], None] = print,
                   make_executor: Optional[MakeExecutor] = None,
                   composed: bool = False) -> List[Dict[str, str]]:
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
    :param composed: nodes mode with controller and bridge as nodes of one process (on the
        default executor; :func:`engine` takes it for its own).
    :return: the rows written.
    """
    if name not in EXPERIMENTS:
        raise ValueError(f'unknown experiment {name!r}; known: {", ".join(EXPERIMENTS)}')
    if mode not in ('fast', 'nodes'):
        raise ValueError("mode must be 'fast' or 'nodes'")
    cfg = experiment_config(name, overrides)
    trials = int(trials if trials is not None else cfg.get('trials', 1))
    if jobs is None:
        jobs = default_jobs() if mode == 'fast' else 1
    output = Path(output).resolve()
    output.mkdir(parents=True, exist_ok=True)
    module = _module(name)
    run_root = output / 'runs' / f'{name}-{mode}'
    execute = (make_executor(mode, run_root, name) if make_executor is not None
               else Executor(mode, jobs, run_root, name, composed))
    started = time.monotonic()
    rows = module.run(cfg, seed, trials, execute, output, mode)
    wall = time.monotonic() - started
    if execute.failures and not rows:
        raise RuntimeError(f'{len(execute.failures)} runs failed, nothing to report; the '
                           f'first: {execute.failures[0].strip().splitlines()[-1]}')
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
    if argv[:1] == ['preregistered']:
        from shape_compliance.experiments import preregistered
        return preregistered.main(argv[1:])
    parser = argparse.ArgumentParser(prog='experiment', description=__doc__.split('\n\n')[0],
                                     epilog='experiment sweep --help: grids of config keys; '
                                            'experiment preregistered --help: the resumable '
                                            'pre-registered Fig. 10 run')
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
                        help='set a key of the experiment config (dotted for a nested one: '
                             'pegs.density=20); checked against its schema')
    parser.add_argument('--composed', action='store_true',
                        help='nodes mode: controller and bridge as nodes of one process '
                             '(node_container), the recorder in its own')
    add_engine_arguments(parser)
    args = parser.parse_args(argv)
    if args.composed and args.mode != 'nodes':
        parser.error('--composed needs --mode nodes')
    import yaml
    overrides = {}
    for item in args.set:
        key, _, value = item.partition('=')
        overrides[key] = yaml.safe_load(value)
    names = EXPERIMENTS if args.name == 'all' else (args.name,)
    ok = True
    with engine(args.engine, args.jobs, args.scheduler, args.composed) as make:
        for name in names:
            try:
                rows = run_experiment(name, args.mode, args.trials, args.seed, args.output,
                                      args.jobs, overrides, make_executor=make)
            except (RuntimeError, NotImplementedError, FileNotFoundError, ImportError,
                    ShortRecording, ValueError) as exc:
                print(f'error: {name}: {exc}', file=sys.stderr)
                ok = False
                continue
            ok &= all(r.get('check', 'PASS') != 'FAIL' and 'failed' not in r.get('details', '')
                      for r in rows)
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
