"""Fig. 6 (Section IV-C): independent torsional compliance lets a cantilevered body conform.

Shape function eqs. (17)-(18) (:class:`shape_compliance.shapes.windows.TorsionalWindows`):
three static windows (omega = 0) whose twists sigma = (phi_1, phi_2, phi_3) rotate the planar
wave of the odd joints into the plane of the even (out-of-plane) joints; phi = 0 is the
planar wave. Controller ``config/controllers/fig6_torsional.yaml`` (DMP, eq. 10), scenario
``config/scenarios/fig6_rock.yaml``: the planar wave laid on a 10 cm box rock that carries
the middle of the body, head and tail cantilevered out, as in the paper's pictures at t = 0.
Gravity on the cantilevered ends loads the out-of-plane joints; the compliant controller
twists the windows under that load, and the paper reports phi_1, phi_3 falling and phi_2
rising as the body settles onto the rock (the carrier sin(eta s) has one sign under windows
1 and 3 and the other under window 2, so one downward bend of the whole body is
phi_1, phi_3 < 0 < phi_2 in this package's joint convention).

Runs (``variants`` of config/experiments/fig6.yaml): the compliant controller and, last, the
same nominal shape held open loop (F_sigma = 0: a rigid shape on the same series-elastic
modules). Metric: how far the cantilevered modules (those not over the rock at t = 0) hang
above what is under them at the end, modules touching the ground or the rock, the arch of
the shape the final twists command (:func:`commanded_arch`) and the twists themselves.
The plot shows the paper's quantities: phi_j vs t and the body's side view (z of every
module vs x, initial and final, both variants, the rock outlined). Check: the compliant
body's cantilevered modules end at least ``checks.min_lowering`` lower than the rigid one's.
"""

from dataclasses import dataclass
from pathlib import Path
from typing import Any, List, Mapping, Sequence

import numpy as np

from shape_compliance.experiments.figure import run_then_report
from shape_compliance.experiments.plotting import pyplot, save_figure
from shape_compliance.experiments.lockstep import quiet_stdout
from shape_compliance.experiments.run_spec import RunSpec, scenario_specs
from shape_compliance.experiments.trace import Trace
from shape_compliance.control.factory import build_controller


def specs(cfg: Mapping[str, Any], seed: int, trials: int) -> List[RunSpec]:
    """The runs of Fig. 6: every variant of the config on the rock, the last one open loop.

    :param cfg: config/experiments/fig6.yaml (``variants``: label, controller overrides,
        open_loop).
    :param seed: scenario seed.
    :param trials: ignored (the scenario is deterministic).
    :return: one run spec per variant. ``bridge`` holds the ``/sim_bridge`` parameters of
        the same run (the bridge node's ``scenario`` and ``seed``): fast mode writes them
        next to the trace, so a run can be repeated through the nodes.
    """
    return scenario_specs('fig6', cfg, seed)


def clearance(positions: np.ndarray, obstacles: Sequence[Any], radius: float) -> np.ndarray:
    """Gap between each module's surface and what is under it (ground or rock top).

    :param positions: (bodies, 3) module centres [m].
    :param obstacles: the scenario's boxes and spheres.
    :param radius: module radius [m].
    :return: (bodies,) gaps [m] (about 0 for a module resting on something).
    """
    from sim_bridge.plant.terrain import support_height
    support = np.array([support_height(obstacles, float(x), float(y))
                        for x, y in positions[:, :2]])
    return positions[:, 2] - support - radius


def commanded_arch(controller: Mapping[str, Any], twists: Sequence[float]) -> float:
    """How much the shape that `twists` command arches: middle height over the ends' mean.

    The joint angles h(phi) are put on the free snake kinematically (head module level, no
    physics step); the result is z of the middle module minus the mean z of head and tail.
    Positive: the commanded body bends down at both ends (it drapes over a rock); 0 for the
    planar wave.

    :param controller: factory keys of the controller.
    :param twists: phi_1..phi_W [rad].
    :return: the arch [m].
    """
    from sim_bridge.plant.simulator import SimConfig, SnakeSimulator
    params = dict(controller, window_twists=[float(v) for v in twists])
    q = build_controller(params).nominal_command()
    with quiet_stdout(), SnakeSimulator(SimConfig(initial_joint_positions=tuple(q))) as sim:
        z = sim.link_positions()[:, 2]
    return float(z[len(z) // 2] - 0.5 * (z[0] + z[-1]))


@dataclass
class Conformity:
    """How one run's body ended up on the rock."""

    start: np.ndarray            # (bodies, 3) pose at t = 0
    final: np.ndarray            # (bodies, 3) mean pose over the final window
    gap: np.ndarray              # (bodies,) final clearance [m]
    cantilevered: np.ndarray     # (bodies,) bool: not over the rock at t = 0
    twists: np.ndarray           # (W,) final phi [rad]
    peak: np.ndarray             # (W,) phi of largest magnitude during the run [rad]
    load: np.ndarray             # (W,) final J^T tau_ext [N m]
    contacts: int                # modules within the contact tolerance of a support
    arch: float                  # arch of the commanded final shape [m]

    @property
    def overhang(self) -> float:
        """Mean final clearance of the cantilevered modules [m]."""
        return float(np.mean(self.gap[self.cantilevered])) if self.cantilevered.any() \
            else 0.0

    @property
    def over_rock(self) -> float:
        """Mean final clearance of the modules that started over the rock [m]."""
        keep = ~self.cantilevered
        return float(np.mean(self.gap[keep])) if keep.any() else 0.0


def analyse(trace: Trace, spec: RunSpec, cfg: Mapping[str, Any]) -> Conformity:
    """The final pose, clearances, contacts and twists of one run.

    :param trace: the run.
    :param spec: its spec (scenario, seed, controller).
    :param cfg: the experiment config (final_window, contact_tolerance).
    :return: the result.
    :raises ShortRecording: with fewer than two controller or pose samples.
    """
    from sim_bridge.plant.scenarios import load_scenario
    trace.require('fig6 analysis', control=2, poses=2)
    scenario = load_scenario(spec.scenario, spec.seed)
    obstacles = scenario.config.obstacles
    radius = scenario.config.snake.module_radius
    end = float(trace.pose_t[-1])
    window = float(cfg['final_window'])
    final = trace.positions[trace.pose_t >= end - window].mean(axis=0)
    start = trace.positions[0]
    gap = clearance(final, obstacles, radius)
    cantilevered = clearance(start, obstacles, radius) > 0.5 * radius
    late = trace.t >= trace.t[-1] - window
    twists = trace.desired[late].mean(axis=0)
    dev = trace.desired - trace.nominal
    peak = trace.desired[np.argmax(np.abs(dev), axis=0), np.arange(dev.shape[1])]
    contacts = int(np.sum(gap < float(cfg['contact_tolerance'])))
    return Conformity(start, final, gap, cantilevered, twists, peak,
                      trace.external[late].mean(axis=0), contacts,
                      commanded_arch(spec.controller, twists))


def report(cfg: Mapping[str, Any], runs: list, out: Path, mode: str) -> list:
    """Analyse every variant, draw Fig. 6, one results row per variant.

    :param cfg: config/experiments/fig6.yaml.
    :param runs: [(spec, trace)].
    :param out: directory for the PNG.
    :param mode: 'fast' or 'nodes'.
    :return: results rows; the first variant's carries the check against the last one
        (the rigid shape).
    """
    by = {spec.variant: (spec, trace) for spec, trace in runs}
    order = [v['label'] for v in cfg['variants'] if v['label'] in by]
    stats = {name: analyse(by[name][1], by[name][0], cfg) for name in order}
    plot({k: by[k][1] for k in order}, stats, by[order[0]][0], Path(out) / f'fig6_{mode}.png')
    rigid = cfg['variants'][-1]['label']
    rows = []
    for name in order:
        s = stats[name]
        fmt = ', '.join
        row = {'experiment': 'fig6', 'mode': mode, 'variant': name, 'trials': 1,
               'metric': 'mean final height of the cantilevered modules above the ground',
               'value': f'{100 * s.overhang:.1f} cm',
               'details': f'final phi [{fmt(f"{v:+.3f}" for v in s.twists)}] rad, peak '
                          f'[{fmt(f"{v:+.3f}" for v in s.peak)}]; J^T tau_ext '
                          f'[{fmt(f"{v:+.2f}" for v in s.load)}] N m; '
                          f'{s.contacts}/{s.gap.size} modules touch ground or rock; '
                          f'{int(s.cantilevered.sum())} cantilevered; modules over the '
                          f'rock {100 * s.over_rock:.1f} cm above it; head/tail dropped '
                          f'{100 * (s.start[0, 2] - s.final[0, 2]):.1f}/'
                          f'{100 * (s.start[-1, 2] - s.final[-1, 2]):.1f} cm; commanded '
                          f'arch {100 * s.arch:.1f} cm'}
        if name == order[0] and rigid in stats and name != rigid:
            lower = stats[rigid].overhang - s.overhang
            need = float(cfg['checks']['min_lowering'])
            row['check'] = 'PASS' if lower >= need else 'FAIL'
            row['details'] += (f'; {100 * lower:.1f} cm lower than {rigid} '
                               f'(check: >= {100 * need:.1f} cm)')
        rows.append(row)
    return rows


def plot(by: Mapping[str, Trace], stats: Mapping[str, Conformity], spec: RunSpec,
         path: Path) -> Path:
    """phi_j vs t (every variant) and the side view z vs x (initial and final), rock outlined.

    :param by: variant -> trace (the last variant is the rigid one).
    :param stats: variant -> :class:`Conformity`.
    :param spec: a run spec (scenario and seed, for the rock).
    :param path: PNG to write.
    :return: `path`.
    """
    from sim_bridge.plant.scenarios import load_scenario
    from sim_bridge.plant.terrain import Box
    plt = pyplot()
    fig, (ax_p, ax_z) = plt.subplots(2, 1, figsize=(7, 6.5))
    names = list(by)
    for k, name in enumerate(names):
        trace = by[name]
        rigid = k == len(names) - 1
        for j in range(trace.desired.shape[1]):
            ax_p.plot(trace.t, trace.desired[:, j], color=f'C{j}', ls=':' if rigid else '-',
                      lw=1.2 if rigid else 2,
                      label=(f'$\\varphi_{j + 1}$' if k == 0 else None))
    ax_p.axhline(0.0, color='k', lw=0.6)
    ax_p.set_xlabel('time [s]')
    ax_p.set_ylabel(r'twist $\varphi_j$ [rad]')
    ax_p.grid(True, alpha=0.3)
    title = f'solid: {names[0]}' + (f', dotted: {names[-1]}' if len(names) > 1 else '')
    ax_p.legend(loc='best', fontsize=8, ncol=3, title=title, title_fontsize=8)
    ax_p.set_title('Torsional compliance of a body cantilevered over a rock (paper Fig. 6)',
                   fontsize=10)
    scenario = load_scenario(spec.scenario, spec.seed)
    for rock in scenario.config.obstacles:
        if isinstance(rock, Box):
            x0 = rock.position[0] - rock.size[0] / 2
            ax_z.add_patch(plt.Rectangle((x0, 0.0), rock.size[0], rock.top, color='0.85',
                                         lw=0, label='rock'))
    ax_z.axhline(0.0, color='k', lw=1)
    first = stats[names[0]]
    ax_z.plot(first.start[:, 0], first.start[:, 2], 'o-', color='0.6', ms=3, lw=1,
              label='t = 0')
    for k, name in enumerate(names):
        s = stats[name]
        rigid = k == len(names) - 1
        ax_z.plot(s.final[:, 0], s.final[:, 2], 'o' + ('--' if rigid else '-'),
                  color='k' if rigid else f'C{k + 3}', ms=4, lw=1.5,
                  label=f'{name}, end')
    ax_z.plot(first.start[0, 0], first.start[0, 2], 'k>', ms=7)
    ax_z.set_xlabel('x [m] (head at the right, >)')
    ax_z.set_ylabel('module centre z [m]')
    ax_z.set_ylim(-0.01, None)
    ax_z.grid(True, alpha=0.3)
    ax_z.legend(loc='lower center', fontsize=8, ncol=2)
    fig.tight_layout()
    return save_figure(fig, path)


run = run_then_report(specs, report)
