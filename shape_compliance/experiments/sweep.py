"""Sweeps: an experiment's whole protocol at every point of a grid of its config keys.

``experiment sweep [EXPERIMENT] --grid KEY=VALUES ...`` (or ``--grid-file sweep.yaml``) runs
the experiment (default ``fig10``) once per point of the grid's Cartesian product and writes
one row per point and controller, with the statistics of
:mod:`shape_compliance.experiments.statistics`: median and geometric mean of the trials'
metric with bootstrap intervals, and the share of trials with the experiment's event (Fig. 10:
leaving the peg hull) with a Wilson interval.

A grid key is a top-level key of the experiment config or a dotted path into it
(``sea.stiffness``, ``pegs.density``); ``KEY={sub: [values]}`` is the same as ``KEY.sub=[values]``.
``only`` picks controllers, so ``--grid 'only=[fig10_three_windows, fig10_nine_windows]'`` is a
grid over the number of windows. Rows go to ``OUTPUT/sweep_<experiment>.csv`` (and ``.md``)
as each point finishes; a point already there for the same seed, trials and ``--set``
overrides is skipped, so an interrupted sweep resumes, and a rerun with the same seeds gives
the same rows (fast mode is deterministic and the bootstrap is seeded). One grid key gives a
line plot, two a heat map (``sweep_<experiment>.png``).
"""

import argparse
import csv
import hashlib
import importlib
import itertools
import json
import math
from pathlib import Path
import sys
import time
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
import yaml

from shape_compliance.experiments import statistics as st
from shape_compliance.experiments.configs import experiment_config
from shape_compliance.experiments.plotting import pyplot, save_figure

STAT_COLUMNS = ('layouts', 'median', 'median_low', 'median_high', 'geometric_mean',
                'geometric_low', 'geometric_high', 'mean', 'events', 'event_low',
                'event_high')
ID_COLUMNS = ('experiment', 'point', 'base', 'seed', 'trials', 'variant')

Grid = Dict[str, List[Any]]


def _flatten(key: str, value: Any) -> Grid:
    if isinstance(value, Mapping):
        out: Grid = {}
        for sub, inner in value.items():
            out.update(_flatten(f'{key}.{sub}', inner))
        return out
    if not isinstance(value, list) or not value:
        raise ValueError(f'grid key {key!r}: give a non-empty list of values, got {value!r}')
    return {key: list(value)}


def parse_grid(items: Sequence[str]) -> Grid:
    """Grid keys and their values from ``KEY=YAML`` items.

    :param items: e.g. ``'compliance_scale=[0.5, 1, 2]'``, ``'sea={stiffness: [7, 23]}'``.
    :return: dotted key -> values, in the order given.
    """
    grid: Grid = {}
    for item in items:
        key, sep, text = item.partition('=')
        if not sep or not key.strip():
            raise ValueError(f'grid item {item!r}: expected KEY=VALUES')
        grid.update(_flatten(key.strip(), yaml.safe_load(text)))
    return grid


def points(grid: Mapping[str, Sequence[Any]]) -> List[Dict[str, Any]]:
    """Every point of the grid (the last key varies fastest).

    :param grid: key -> values.
    :return: one {key: value} per point.
    """
    keys = list(grid)
    return [dict(zip(keys, combo)) for combo in itertools.product(*(grid[k] for k in keys))]


def canonical(value: Mapping[str, Any]) -> str:
    """A point or override set as text that identifies it (sorted keys, compact JSON).

    :param value: the mapping.
    :return: the text.
    """
    return json.dumps(value, sort_keys=True, separators=(',', ':'), default=str)


def _number(value: float) -> str:
    return 'inf' if value == math.inf else f'{value:.6g}'


def point_rows(experiment: str, point: Mapping[str, Any], base: Mapping[str, Any],
               seed: int, trials: int, values: Mapping[str, Mapping[int, Tuple[float, bool]]],
               stats: Mapping[str, Any]) -> List[Dict[str, str]]:
    """The rows of one point: per controller, the statistics of its trials.

    :param experiment: experiment name.
    :param point: the grid point.
    :param base: the ``--set`` overrides under the grid.
    :param seed: base seed.
    :param trials: trials per controller.
    :param values: variant -> {seed: (metric, event)}.
    :param stats: level, interval, resamples, seed (the experiment's ``statistics``).
    :return: one row per variant (grid keys as columns too).
    """
    rows = []
    for variant, by_seed in values.items():
        metric = [v for v, _ in by_seed.values()]
        events = sum(bool(e) for _, e in by_seed.values())
        sm = st.summary(metric, stats['interval'], stats['resamples'], stats['seed'])
        finite = [v for v in metric if math.isfinite(v)]
        low, high = st.wilson_interval(events, len(metric), stats['interval'])
        row = {'experiment': experiment, 'point': canonical(point), 'base': canonical(base),
               'seed': str(seed), 'trials': str(trials), 'variant': variant,
               'layouts': str(len(metric)), 'median': _number(sm['median']),
               'median_low': _number(sm['median_ci'][0]),
               'median_high': _number(sm['median_ci'][1]),
               'geometric_mean': _number(sm['geometric_mean']),
               'geometric_low': _number(sm['geometric_ci'][0]),
               'geometric_high': _number(sm['geometric_ci'][1]),
               'mean': _number(float(np.mean(finite)) if finite else math.inf),
               'events': str(events), 'event_low': _number(low), 'event_high': _number(high)}
        row.update({k: json.dumps(v) if not isinstance(v, str) else v
                    for k, v in point.items()})
        rows.append(row)
    return rows


def read_rows(path: Path) -> List[Dict[str, str]]:
    """The rows of a sweep's results file (none if it does not exist).

    :param path: the CSV file.
    :return: its rows.
    """
    if not path.exists():
        return []
    with open(path, newline='', encoding='utf-8') as handle:
        return [dict(r) for r in csv.DictReader(handle)]


def write_rows(path: Path, rows: Sequence[Mapping[str, str]], keys: Sequence[str]) -> None:
    """Write a sweep's rows as CSV and Markdown (``path`` with ``.md``).

    :param path: the CSV file.
    :param rows: every row of the sweep file.
    :param keys: the grid keys (columns after the identifying ones).
    """
    extra = [k for k in dict.fromkeys(k for r in rows for k in r)
             if k not in ID_COLUMNS + STAT_COLUMNS]
    columns = list(ID_COLUMNS) + [k for k in keys if k in extra] + \
        [k for k in extra if k not in keys] + list(STAT_COLUMNS)
    with open(path, 'w', newline='', encoding='utf-8') as handle:
        writer = csv.DictWriter(handle, fieldnames=columns)
        writer.writeheader()
        for row in rows:
            writer.writerow({c: row.get(c, '') for c in columns})
    lines = [f'# Sweep of {rows[0]["experiment"]}' if rows else '# Sweep', '',
             'Written by `experiment sweep` (shape_compliance.experiments.sweep): one row per '
             'point and controller; intervals are bootstrap (median, geometric mean) and '
             'Wilson (events) intervals.', '',
             '| ' + ' | '.join(columns) + ' |', '|' + '---|' * len(columns)]
    for row in rows:
        lines.append('| ' + ' | '.join(str(row.get(c, '')).replace('|', '/')
                                       for c in columns) + ' |')
    path.with_suffix('.md').write_text('\n'.join(lines) + '\n', encoding='utf-8')


def run_sweep(experiment: str, grid: Mapping[str, Sequence[Any]], trials: Optional[int] = None,
              seed: int = 0, output: Path = Path('runs/sweeps'),
              overrides: Optional[Mapping[str, Any]] = None, make_executor=None,
              log: Callable[[str], None] = print) -> List[Dict[str, str]]:
    """Run (or resume) a sweep and plot it.

    :param experiment: an experiment whose module has ``sweep_trials`` and ``SWEEP_METRIC``.
    :param grid: dotted key -> values.
    :param trials: trials per controller (default: the experiment config's).
    :param seed: base seed (trial i: seed + i).
    :param output: results directory.
    :param overrides: ``--set`` values applied under the grid.
    :param make_executor: :func:`engines.engine`'s factory (default: the local pool).
    :param log: where progress lines go.
    :return: the rows of this sweep's points (run now or found in the file).
    """
    module = importlib.import_module(f'shape_compliance.experiments.figures.{experiment}')
    if not hasattr(module, 'sweep_trials'):
        raise ValueError(f'experiment {experiment!r} has no sweep_trials; sweepable: fig10')
    base_cfg = experiment_config(experiment, overrides)
    trials = int(trials if trials is not None else base_cfg.get('trials', 1))
    output = Path(output).resolve()
    output.mkdir(parents=True, exist_ok=True)
    path = output / f'sweep_{experiment}.csv'
    table = read_rows(path)
    base = canonical(overrides or {})
    done = {(r['point'], r['base'], r['seed'], r['trials']) for r in table}
    if make_executor is None:
        from shape_compliance.experiments.executor import default_jobs, Executor

        def make_executor(mode, run_root, label):
            return Executor(mode, default_jobs(), run_root, label)
    grid_points = points(grid)
    mine: List[Dict[str, str]] = []
    for n, point in enumerate(grid_points, 1):
        ident = (canonical(point), base, str(seed), str(trials))
        if ident in done:
            log(f'sweep point {n}/{len(grid_points)} {ident[0]}: in {path.name}, skipped')
            mine.extend(r for r in table if (r['point'], r['base'], r['seed'],
                                             r['trials']) == ident)
            continue
        cfg = experiment_config(experiment, {**(overrides or {}), **point})
        digest = hashlib.sha1('|'.join(ident).encode()).hexdigest()[:10]
        run_root = output / 'runs' / f'sweep-{experiment}' / f'point-{digest}'
        execute = make_executor('fast', run_root, f'{experiment} point {n}/{len(grid_points)}')
        started = time.monotonic()
        values = module.sweep_trials(cfg, seed, trials, execute)
        if execute.failures:
            raise RuntimeError(f'sweep point {ident[0]}: {len(execute.failures)} runs failed:\n'
                               + '\n'.join(execute.failures))
        stats = module.statistics_config(cfg) if hasattr(module, 'statistics_config') else \
            {'interval': 0.95, 'resamples': 10000, 'seed': 0}
        rows = point_rows(experiment, point, overrides or {}, seed, trials, values, stats)
        table.extend(rows)
        mine.extend(rows)
        write_rows(path, table, list(grid))
        log(f'sweep point {n}/{len(grid_points)} {ident[0]}: '
            + ', '.join(f"{r['variant']} median {r['median']} [{r['median_low']}, "
                        f"{r['median_high']}]" for r in rows)
            + f' ({time.monotonic() - started:.0f} s)')
    png = plot(mine, list(grid), output / f'sweep_{experiment}.png',
               getattr(module, 'SWEEP_METRIC', ('metric', 'event'))[0])
    log(f'sweep of {experiment}: {len(grid_points)} points, rows in {path}, plot {png}')
    return mine


def _label(value: str) -> str:
    text = value.strip('"')
    return text.replace('fig10_', '').replace('_', ' ')


def plot(rows: Sequence[Mapping[str, str]], keys: Sequence[str], path: Path,
         metric: str = 'metric') -> Path:
    """The sweep's chart: a line plot over one grid key, a heat map over two.

    With two keys the cells are the median (text: median and its interval), one panel per
    controller unless every point has one controller (a grid over ``only``).

    :param rows: the sweep's rows.
    :param keys: the grid keys.
    :param path: PNG to write.
    :param metric: the metric's name (axis and colour bar).
    :return: `path`.
    """
    plt = pyplot()
    if len(keys) == 1:
        key = keys[0]
        xs = list(dict.fromkeys(r[key] for r in rows))
        fig, ax = plt.subplots(figsize=(7, 4.5), layout='constrained')
        for k, variant in enumerate(dict.fromkeys(r['variant'] for r in rows)):
            mine = {r[key]: r for r in rows if r['variant'] == variant}
            at = [i for i, x in enumerate(xs) if x in mine]
            med = np.array([float(mine[xs[i]]['median']) for i in at])
            low = np.array([float(mine[xs[i]]['median_low']) for i in at])
            high = np.array([float(mine[xs[i]]['median_high']) for i in at])
            high = np.where(np.isfinite(high), high, 10 * np.nanmax(med))
            ax.errorbar(np.array(at) + 0.05 * k, med, yerr=[med - low, high - med],
                        marker='o', capsize=4, label=variant)
        ax.set_xticks(range(len(xs)))
        ax.set_xticklabels([_label(x) for x in xs])
        ax.set_xlabel(key)
        ax.set_ylabel(f'{metric}, median and 95 % interval')
        ax.set_yscale('log')
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    elif len(keys) == 2:
        ky, kx = keys
        ys = list(dict.fromkeys(r[ky] for r in rows))
        xs = list(dict.fromkeys(r[kx] for r in rows))
        per_point = {}
        for r in rows:
            per_point.setdefault((r[ky], r[kx]), []).append(r)
        single = all(len(v) == 1 for v in per_point.values())
        panels = ['all'] if single else list(dict.fromkeys(r['variant'] for r in rows))
        fig, axes = plt.subplots(1, len(panels), figsize=(2.6 + 2.2 * len(xs) * len(panels),
                                                          1.6 + 0.9 * len(ys)), squeeze=False,
                                 layout='constrained')
        finite = [float(r['median']) for r in rows if math.isfinite(float(r['median']))]
        vmin, vmax = (min(finite), max(finite)) if finite else (1.0, 10.0)
        vmax = max(vmax, vmin * 1.01)
        for ax, panel in zip(axes[0], panels):
            grid = np.full((len(ys), len(xs)), np.nan)
            for (y, x), found in per_point.items():
                r = found[0] if single else next((f for f in found if f['variant'] == panel),
                                                 None)
                if r is None:
                    continue
                i, j = ys.index(y), xs.index(x)
                grid[i, j] = float(r['median'])
                # Light text on the dark (high) end of the reversed colour map.
                dark = math.log(max(grid[i, j], vmin) / vmin) > 0.6 * math.log(vmax / vmin)
                ax.text(j, i, f"{float(r['median']):.3g}\n[{float(r['median_low']):.3g}, "
                        f"{float(r['median_high']):.3g}]", ha='center', va='center',
                        fontsize=7, color='w' if dark else 'k')
            from matplotlib.colors import LogNorm
            image = ax.imshow(grid, cmap='viridis_r', aspect='auto',
                              norm=LogNorm(vmin=max(vmin, 1e-6), vmax=vmax))
            ax.set_xticks(range(len(xs)))
            ax.set_xticklabels([_label(x) for x in xs], fontsize=8)
            ax.set_yticks(range(len(ys)))
            ax.set_yticklabels([_label(y) for y in ys], fontsize=8)
            ax.set_xlabel(kx)
            ax.set_ylabel(ky)
            if not single:
                ax.set_title(panel, fontsize=9)
        fig.colorbar(image, ax=list(axes[0]), label=f'{metric} (median; lower is better)')
    else:
        raise ValueError('a sweep plot takes one or two grid keys (the rows are written anyway)')
    fig.suptitle(f'Sweep: {metric}, median [95 % bootstrap interval] per point', fontsize=9)
    return save_figure(fig, path)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of ``experiment sweep``.

    :param argv: arguments after ``sweep``.
    :return: 0 when every point ran, 1 when a point failed, 2 on bad use.
    """
    from shape_compliance.experiments.engines import add_engine_arguments, engine
    parser = argparse.ArgumentParser(prog='experiment sweep',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('experiment', nargs='?', default='fig10',
                        help='the experiment to sweep (default fig10)')
    parser.add_argument('--grid', action='append', default=[], metavar='KEY=YAML_LIST',
                        help="a grid key and its values, e.g. 'compliance_scale=[0.5, 1, 2]'")
    parser.add_argument('--grid-file', type=Path, default=None,
                        help='YAML with grid: {key: [values]} and optionally set: {key: '
                             'value}, trials, seed')
    parser.add_argument('--trials', type=int, default=None)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--set', action='append', default=[], metavar='KEY=YAML',
                        help='override a config key (dotted keys allowed) under the grid')
    parser.add_argument('--output', type=Path, default=Path('runs/sweeps'))
    parser.add_argument('--jobs', type=int, default=None)
    add_engine_arguments(parser)
    args = parser.parse_args(argv)
    grid: Grid = {}
    overrides: Dict[str, Any] = {}
    trials, seed = args.trials, args.seed
    try:
        if args.grid_file:
            spec = yaml.safe_load(args.grid_file.read_text()) or {}
            for key, values in (spec.get('grid') or {}).items():
                grid.update(_flatten(str(key), values))
            overrides.update(spec.get('set') or {})
            trials = trials if trials is not None else spec.get('trials')
            seed = int(spec.get('seed', seed)) if args.seed == 0 else seed
        grid.update(parse_grid(args.grid))
        for item in args.set:
            key, _, value = item.partition('=')
            overrides[key] = yaml.safe_load(value)
    except (ValueError, OSError, yaml.YAMLError) as exc:
        parser.error(str(exc))
    if not grid:
        parser.error('give at least one --grid KEY=VALUES (or --grid-file)')
    try:
        with engine(args.engine, args.jobs, args.scheduler) as make:
            run_sweep(args.experiment, grid, trials, seed, args.output, overrides, make)
    except (RuntimeError, ValueError) as exc:
        print(f'error: sweep: {exc}', file=sys.stderr)
        return 1
    return 0
