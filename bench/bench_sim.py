"""Physics steps per second and real-time factor of the bare simulator loop at 1 kHz.

Cases: the snake at rest on the ground, a travelling serpenoid (command every 5 ms, as a
200 Hz controller would) under each module firmware (``strategy3``, the snake's default,
``strategy4`` and the first model's ``motor_servo``, the baseline of the ratio), and the
serpenoid with 'flatten' pushes on, which read body poses every step. Prints one line per
case, the best of ``--repeat`` runs (this virtual machine's speed wanders by tens of per
cent); ``--seconds`` sets the simulated time of each.
"""

import argparse
import time

import numpy as np

from sim_bridge.sea import SEAParams
from sim_bridge.simulator import Push, SimConfig, SnakeSimulator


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


def main() -> None:
    """Print steps/s and the real-time factor for each case."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seconds', type=float, default=3.0, help='simulated s per case')
    parser.add_argument('--repeat', type=int, default=3, help='runs per case, best kept')
    args = parser.parse_args()
    pushes = [Push(links=[3, 4, 5], start=0.0, end=1e9, force=1.0),
              Push(links=[9, 10, 11], start=0.0, end=1e9, force=1.0)]
    cases = [('rest', SimConfig(), False),
             ('serpenoid motor_servo', SimConfig(sea=SEAParams(control_strategy='motor_servo')),
              True),
             ('serpenoid strategy3', SimConfig(), True),
             ('serpenoid strategy4', SimConfig(sea=SEAParams(control_strategy='strategy4')),
              True),
             ('serpenoid + pushes', SimConfig(pushes=pushes), True)]
    baseline = None
    for name, cfg, wave in cases:
        rate = max(run(cfg, args.seconds, wave) for _ in range(max(1, args.repeat)))
        if name == 'serpenoid motor_servo':
            baseline = rate
        ratio = f'   {rate / baseline:5.2f} x motor_servo' if baseline and wave else ''
        print(f'{name:22s} {rate:8.0f} physics steps/s   real-time factor '
              f'{rate / cfg.physics_rate:5.2f} at {cfg.physics_rate:g} Hz{ratio}')


if __name__ == '__main__':
    main()
