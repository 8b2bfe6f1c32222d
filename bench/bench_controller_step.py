"""Time one controller step: nine travelling windows, the whole-body serpenoid, CPG with force.

18 joints (9 in-plane driven), forcing from a measured effort every tick, Jacobian included.
Prints median and 99th percentile over >= 20k steps; no assertions (goal: median <= 20 us).

    python bench/bench_controller_step.py [--steps N] [--profile]
"""

import argparse
import cProfile
import math
import pstats
import time

import numpy as np

from shape_compliance.control.factory import build_controller

NINE_WINDOWS = {
    'shape_family': 'windows', 'window_layout': 'joints', 'window_width': 0.3695991,
    'window_travel': True, 'amplitude': 1.0, 'spatial_frequency': 1.5,
    'temporal_frequency': 1.0, 'mass': [1.0], 'damping': [6.3], 'stiffness': [10.0],
}
SERPENOID = {
    'shape_family': 'serpenoid', 'amplitude': 1.0, 'spatial_frequency': 1.5,
    'temporal_frequency': 1.0, 'compliant_parameters': ['A1', 'A2'],
    'mass': [1.0], 'damping': [6.3], 'stiffness': [10.0],
}
CPG_FORCE = {
    'shape_family': 'cpg_force', 'amplitude': 1.0, 'spatial_frequency': 1.5,
    'temporal_frequency': 1.0, 'mass': [1.0], 'damping': [6.3], 'stiffness': [10.0],
}


def time_steps(config: dict, steps: int, dt: float = 0.005) -> np.ndarray:
    """Per-step wall times [us] of `steps` ticks under a slowly varying torque pattern.

    :param config: controller configuration.
    :param steps: number of timed ticks.
    :param dt: control period [s].
    :return: durations in microseconds.
    """
    ctl = build_controller(config)
    rng = np.random.default_rng(0)
    pattern = rng.normal(scale=1.0, size=(64, 18))
    efforts = [pattern[k % 64] for k in range(steps)]
    for k in range(2000):                       # warm caches and branch predictors
        ctl.step(dt, efforts[k % 64])
    out = np.empty(steps)
    clock = time.perf_counter
    for k in range(steps):
        t0 = clock()
        ctl.step(dt, efforts[k])
        out[k] = clock() - t0
    return out * 1e6


def main() -> None:
    """Run the benchmark and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--steps', type=int, default=30000)
    parser.add_argument('--profile', action='store_true', help='cProfile the windows step')
    args = parser.parse_args()
    steps = max(args.steps, 20000)
    for name, cfg in (('nine travelling windows', NINE_WINDOWS), ('serpenoid', SERPENOID),
                      ('CPG with force', CPG_FORCE)):
        t = time_steps(cfg, steps)
        print(f'{name:24s} median {np.median(t):6.2f} us   p99 {np.percentile(t, 99):6.2f} us'
              f'   ({steps} steps, {math.ceil(steps * 0.005)} s of control)')
    if args.profile:
        ctl = build_controller(NINE_WINDOWS)
        effort = np.full(18, 0.5)
        prof = cProfile.Profile()
        prof.enable()
        for _ in range(steps):
            ctl.step(0.005, effort)
        prof.disable()
        pstats.Stats(prof).sort_stats('tottime').print_stats(12)


if __name__ == '__main__':
    main()
