"""The results table: one row per (experiment, mode, variant), kept as CSV and Markdown.

A rerun replaces its rows and leaves the others, so ``OUTPUT/results.{csv,md}`` collects
every experiment run into the same directory.
"""

import csv
from pathlib import Path
from typing import Any, Dict, List, Mapping, Sequence

COLUMNS = ('experiment', 'mode', 'variant', 'trials', 'metric', 'value', 'check', 'details',
           'wall_s', 'date')
KEY = ('experiment', 'mode', 'variant')


def _read(path: Path) -> List[Dict[str, str]]:
    if not path.exists():
        return []
    with open(path, newline='', encoding='utf-8') as handle:
        return [dict(row) for row in csv.DictReader(handle)]


def update(output: Path, rows: Sequence[Mapping[str, Any]]) -> List[Dict[str, str]]:
    """Insert or replace `rows` in ``output/results.csv`` and rewrite ``results.md``.

    :param output: the results directory.
    :param rows: mappings with (some of) :data:`COLUMNS`; the key is experiment, mode,
        variant.
    :return: the whole table after the update.
    """
    output = Path(output)
    output.mkdir(parents=True, exist_ok=True)
    csv_path = output / 'results.csv'
    table = _read(csv_path)
    for row in rows:
        clean = {c: _text(row.get(c, '')) for c in COLUMNS}
        key = tuple(clean[k] for k in KEY)
        for i, old in enumerate(table):
            if tuple(old.get(k, '') for k in KEY) == key:
                table[i] = clean
                break
        else:
            table.append(clean)
    table.sort(key=_order)
    with open(csv_path, 'w', newline='', encoding='utf-8') as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS)
        writer.writeheader()
        for row in table:
            writer.writerow({c: row.get(c, '') for c in COLUMNS})
    (output / 'results.md').write_text(markdown(table), encoding='utf-8')
    return table


def _order(row: Mapping[str, str]):
    exp = row.get('experiment', '')
    digits = ''.join(ch for ch in exp if ch.isdigit())
    # Stable: rows of one experiment and mode keep the order they were first written in.
    return (int(digits) if digits else 999, exp, row.get('mode', ''))


def _text(value: Any) -> str:
    if isinstance(value, float):
        return f'{value:.4g}'
    return str(value)


def markdown(table: Sequence[Mapping[str, str]]) -> str:
    """The table as Markdown.

    :param table: rows with :data:`COLUMNS`.
    :return: the text.
    """
    lines = ['# Results', '',
             'Written by `experiment` (shape_compliance.experiments.runner); one row per '
             'experiment, mode and variant. `check` is the figure-specific behaviour check '
             '(PASS/FAIL), `wall_s` the wall time of the run that wrote the row.', '',
             '| ' + ' | '.join(COLUMNS) + ' |',
             '|' + '---|' * len(COLUMNS)]
    for row in table:
        cells = [str(row.get(c, '')).replace('|', '/').replace('\n', ' ') for c in COLUMNS]
        lines.append('| ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines) + '\n'
