"""Run specs: one simulated run of an experiment, described by plain values.

A run is a pure function of its spec: fast mode (:mod:`shape_compliance.experiments.lockstep`)
and nodes mode (:mod:`shape_compliance.experiments.node_runs`) both take a :class:`RunSpec`,
and the same spec gives the same trace in fast mode wherever it runs.
"""

from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional, Sequence

import numpy as np

from shape_compliance.experiments.configs import controller_dict, with_plant

SIMULATORS = ('snake', 'scenario')


@dataclass(frozen=True)
class HullExit:
    """The Fig. 10 trial end: the first bodies have all left the peg array's convex hull."""

    hull: Sequence[Sequence[float]]     # polygon vertices [[x, y], ...] [m]
    front_bodies: int                   # bodies counted from the head

    def __call__(self, t: float, positions: np.ndarray) -> bool:
        """Whether the run ends at this pose sample.

        :param t: sample time [s] (unused: the rule is geometric).
        :param positions: (bodies, 3) body positions [m].
        :return: True once the front bodies are all outside the hull.
        """
        from sim_bridge.metrics import front_half_outside
        return front_half_outside(positions, np.asarray(self.hull, dtype=float),
                                  int(self.front_bodies))


@dataclass
class RunSpec:
    """One run of an experiment: controller, plant, duration, rates and stop rule.

    ``sim`` says where the plant comes from: 'snake' (the SEA snake built from the bridge
    parameters ``bridge``) or 'scenario' (``sim_bridge.plant.scenarios.load_scenario(scenario,
    seed)``; ``bridge`` then names the scenario for the bridge node and may add ``sea``
    overrides). ``open_loop`` plays the nominal gait with F_sigma = 0 while J^T tau_ext is
    still measured (a rigid baseline; F_offset and F_g calibration).
    """

    name: str                                   # experiment ('fig2', ...)
    variant: str                                # controller or variant label
    controller: Dict[str, Any]                  # factory keys
    duration: float                             # simulated seconds
    bridge: Dict[str, Any] = field(default_factory=dict)   # the /sim_bridge parameters
    sim: str = 'snake'
    scenario: str = ''
    seed: int = 0
    control_rate: float = 200.0                 # [Hz]
    pose_rate: float = 50.0                     # body-pose samples per second [Hz]
    open_loop: bool = False
    stop: Optional[HullExit] = None
    label: str = ''                             # unique within an experiment run
    controller_name: str = ''                   # the controller config it came from
    trial: Optional[int] = None
    # Where the executor puts the run's files (set when it is scheduled).
    index: int = 0
    run_dir: str = ''
    trace_path: str = ''

    def __post_init__(self) -> None:
        """Reject a spec that no mode could run."""
        if self.sim not in SIMULATORS:
            raise ValueError(f'unknown simulator kind {self.sim!r}; known: {SIMULATORS}')
        if not self.duration > 0.0:
            raise ValueError(f'run {self.label or self.name}: duration must be > 0')

    def controller_parameters(self) -> Dict[str, Any]:
        """The controller node's parameters for this run (``open_loop``: compliance off).

        :return: factory keys.
        """
        params = dict(self.controller)
        if self.open_loop:
            params['compliance_enabled'] = False
        return params

    def meta(self) -> Dict[str, Any]:
        """What a trace of this run records about it.

        :return: name, variant, seed, label.
        """
        return {'name': self.name, 'variant': self.variant, 'seed': self.seed,
                'label': self.label}


def scenario_specs(name: str, cfg: Mapping[str, Any], seed: int,
                   trial: Optional[int] = None) -> List[RunSpec]:
    """One run spec per variant of an experiment on a seeded scenario (Figs. 6, 7, 9).

    Variants (``cfg['variants']``) have a label, optional controller ``overrides`` and
    ``open_loop`` (the rigid baseline, last by convention). ``bridge`` holds the bridge node's
    parameters of the same run (``scenario``, ``seed``), so nodes mode runs it too.

    :param name: experiment name (labels: ``<name>-v<i>``, or ``<name>-t<trial>-v<i>``).
    :param cfg: the experiment config, complete (controller, scenario, duration,
        control_rate, pose_rate, variants; :func:`..configs.experiment_config`).
    :param seed: scenario seed.
    :param trial: trial number, if the experiment has several.
    :return: the specs.
    """
    tag = name if trial is None else f'{name}-t{trial}'
    return [RunSpec(name=name, variant=v['label'],
                    controller=controller_dict(cfg['controller'], v.get('overrides') or {}),
                    controller_name=cfg['controller'], sim='scenario', scenario=cfg['scenario'],
                    seed=int(seed),
                    bridge=with_plant({'scenario': cfg['scenario'], 'seed': int(seed)}, cfg),
                    duration=float(cfg['duration']),
                    control_rate=float(cfg['control_rate']),
                    pose_rate=float(cfg['pose_rate']),
                    open_loop=bool(v.get('open_loop', False)), label=f'{tag}-v{i}', trial=trial)
            for i, v in enumerate(cfg['variants'])]
