"""Run every benchmark under bench/ and print their figures and a summary table.

    python bench/run_all.py [--quick] [--only NAME ...]

Each benchmark is its own process (so one cannot disturb the next through leftover state)
with a time limit; its printed figures are repeated here under its name, then a table gives
wall time and exit status of each. --quick passes the shorter settings each benchmark knows.
"""

import argparse
import os
from pathlib import Path
import platform
import subprocess
import sys
import time

BENCH = Path(__file__).resolve().parent
QUICK_ARGS = {
    'bench_control_loop.py': ['--seconds', '5'],
    'bench_loop_floor.py': ['--seconds', '3'],
    'bench_sim.py': ['--seconds', '2'],
    'bench_lockstep.py': ['--seconds', '3', '--rounds', '1'],
    'bench_fig10.py': ['--trials', '1'],
    'bench_engine.py': ['--trials', '4', '--duration', '4'],
}
#: Further runs of a benchmark with other arguments (the first run has none).
VARIANTS = {
    'bench_control_loop.py': [
        ['--trigger', 'deadline'], ['--trigger', 'deadline', '--spin-us', '300'],
        ['--priority', '50'], ['--trigger', 'deadline', '--priority', '50'],
        ['--rate', '200'], ['--rate', '200', '--trigger', 'deadline'],
        ['--rate', '200', '--trigger', 'deadline', '--spin-us', '300'],
        ['--rate', '200', '--trigger', 'feedback'],
        ['--rate', '100'], ['--rate', '100', '--trigger', 'deadline']],
}


def machine() -> str:
    """One line describing this machine."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                cpu = line.split(':', 1)[1].strip()
                break
    except OSError:
        pass
    return f'{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}'


def _run(script: Path, extra: list, timeout: float) -> tuple:
    """Run one benchmark, print its figures; (wall time, status)."""
    print(f'\n== {script.name} {" ".join(extra)}', flush=True)
    start = time.monotonic()
    try:
        proc = subprocess.run([sys.executable, str(script), *extra], capture_output=True,
                              text=True, timeout=timeout)
        out, code = proc.stdout, proc.returncode
        if code:
            out += proc.stderr[-2000:]
    except subprocess.TimeoutExpired as exc:
        out, code = (exc.stdout or b'').decode(errors='replace') + '\n(timed out)', 124
    wall = time.monotonic() - start
    lines = [line for line in out.splitlines() if line.strip()
             and not line.startswith(('pybullet build time', 'argv['))]
    print('\n'.join(lines), flush=True)
    return wall, 'ok' if code == 0 else f'exit {code}'


def main() -> int:
    """Run the benchmarks; exit code 1 if any failed."""
    parser = argparse.ArgumentParser()
    parser.add_argument('--quick', action='store_true')
    parser.add_argument('--only', nargs='*', default=None)
    parser.add_argument('--timeout', type=float, default=900.0)
    args = parser.parse_args()
    scripts = sorted(p for p in BENCH.glob('bench_*.py')
                     if args.only is None or p.stem in args.only or p.name in args.only)
    print(f'machine: {machine()}')
    rows = []
    for script in scripts:
        for variant in [[]] + VARIANTS.get(script.name, []):
            extra = (QUICK_ARGS.get(script.name, []) if args.quick else []) + variant
            name = ' '.join([script.name] + variant)
            rows.append((name, *_run(script, extra, args.timeout)))
    print('\n| benchmark | wall [s] | status |\n|---|---:|---|')
    for name, wall, status in rows:
        print(f'| {name} | {wall:.1f} | {status} |')
    return 0 if all(status == 'ok' for *_, status in rows) else 1


if __name__ == '__main__':
    sys.exit(main())
