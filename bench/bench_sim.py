"""Physics steps per second of the bare simulator loop at 1 kHz, PyBullet and MuJoCo side by side.

Scenes, each run on every engine in turn (``--engines``), in this order: the snake at rest on
the ground; a travelling serpenoid on the open floor (command every 5 ms, as a 200 Hz
controller would) under each module firmware (``strategy3``, the snake's default,
``strategy4`` and the first model's ``motor_servo``); the serpenoid with 'flatten' pushes on,
which read body poses every step; and the serpenoid in the peg field of the Fig. 10 protocol
(the first trial's layout, 20 solver iterations). Prints one line per scene: each engine's
steps/s, the best of ``--repeat`` rounds (the engines alternate within a round, so a change
of load hits both), and the ratio to the first engine. ``--seconds`` sets the simulated time
of each run. The load average is printed before and after: on a shared machine the figures
are only as good as the cores that were free, the ratios better.
"""

import argparse
from dataclasses import replace
import os
import time
from typing import List, Tuple

import numpy as np

from sim_bridge.plant.physics import ENGINES
from sim_bridge.plant.sea import SEAParams
from sim_bridge.plant.simulator import Push, SimConfig, SnakeSimulator


def run(cfg: SimConfig, seconds: float, wave: bool) -> float:
    """Simulate ``seconds`` and return physics steps per wall second."""
    with SnakeSimulator(cfg) as sim:
        s = np.arange(9) * 2 * cfg.snake.module_length
        substeps = int(round(cfg.physics_rate / 200.0))
        ticks = int(round(seconds * 200.0))
        start = time.perf_counter()
        for _ in range(ticks):
            if wave:
                cmd = np.zeros(sim.n_joints)
                cmd[0::2] = 0.7 * np.sin(2 * np.pi * 1.5 * s / 1.152 - sim.time)
                sim.set_command(cmd)
            sim.step(substeps)
            sim.joint_state()
        wall = time.perf_counter() - start
        return ticks * substeps / wall


def peg_field() -> SimConfig:
    """The snake among the pegs of the Fig. 10 protocol's first trial (no controller)."""
    from shape_compliance.experiments.figures import fig10
    from shape_compliance.experiments.configs import experiment_config
    from sim_bridge.plant_config import plant_from_parameters
    cfg = dict(experiment_config('fig10'), calibrate_offset=False, only='fig10_nine_windows')
    return plant_from_parameters(fig10.specs(cfg, 0, 1)[0].bridge).config


def _load() -> str:
    return ' '.join(f'{v:.2f}' for v in os.getloadavg())


def main() -> None:
    """Print steps/s per scene and engine, and the ratio of the engines."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seconds', type=float, default=3.0, help='simulated s per run')
    parser.add_argument('--repeat', type=int, default=3, help='rounds, best kept')
    parser.add_argument('--engines', default=','.join(ENGINES),
                        help='comma-separated, the first is the ratios\' baseline')
    args = parser.parse_args()
    engines = args.engines.split(',')
    pushes = [Push(links=[3, 4, 5], start=0.0, end=1e9, force=1.0),
              Push(links=[9, 10, 11], start=0.0, end=1e9, force=1.0)]
    pegs = peg_field()
    scenes: List[Tuple[str, SimConfig, bool]] = [
        ('rest', SimConfig(), False),
        ('serpenoid motor_servo', SimConfig(sea=SEAParams(control_strategy='motor_servo')),
         True),
        ('serpenoid strategy3', SimConfig(), True),
        ('serpenoid strategy4', SimConfig(sea=SEAParams(control_strategy='strategy4')), True),
        ('serpenoid + pushes', SimConfig(pushes=pushes), True),
        (f'Fig. 10 pegs ({len(pegs.pegs)})', pegs, True)]
    print(f'load average before: {_load()}, {os.cpu_count()} cores; {args.seconds:g} s '
          f'simulated per run, best of {args.repeat}')
    for name, cfg, wave in scenes:
        best = {e: 0.0 for e in engines}
        for _ in range(max(1, args.repeat)):
            for engine in engines:
                best[engine] = max(best[engine], run(replace(cfg, engine=engine), args.seconds,
                                                     wave))
        rates = '   '.join(f'{e} {best[e]:7.0f}' for e in engines)
        ratios = '   '.join(f'{e}/{engines[0]} {best[e] / best[engines[0]]:5.2f}'
                            for e in engines[1:])
        print(f'{name:22s} physics steps/s: {rates}   {ratios}   (real-time factor '
              f'{best[engines[0]] / cfg.physics_rate:4.2f} at {cfg.physics_rate:g} Hz)')
    print(f'load average after: {_load()}')


if __name__ == '__main__':
    main()
