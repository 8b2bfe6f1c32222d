"""Shared parts of the paper's experiments: configs, the in-process lockstep loop, traces.

An experiment's simulation is described once, as the ``/sim_bridge`` parameters the bridge
node would get (pushes and pegs as YAML strings, ``snake.*`` and ``sea.*`` as nested
mappings). Fast mode turns that dictionary into a :class:`sim_bridge.simulator.SimConfig`
exactly as the bridge does and steps simulator and controller in lockstep in this process;
nodes mode writes the same dictionary to a parameter file for the real bridge. Both modes
produce a :class:`Trace`, which the figure modules analyse and plot.

Lockstep, as the bridge and the controller node do it: at tick k the simulator's joint state
(time t_k) goes to the controller, whose command is applied for the next
``physics_rate / control_rate`` physics steps; the controller's first tick uses dt = one
period and starts from the measured joint positions.
"""

import contextlib
from dataclasses import dataclass, field, replace
import math
import os
from pathlib import Path
import sys
import time
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence

import numpy as np
import yaml

from shape_compliance.factory import build_controller, DEFAULTS

#: config/ of the source tree; an installed package uses its share directory instead.
REPO_CONFIG = Path(__file__).resolve().parents[2] / 'config'

#: Largest PNG the experiments keep (docs/results holds them).
MAX_PNG_BYTES = 200_000


# ------------------------------------------------------------------------------ configs
def config_dir() -> Path:
    """The package's config directory: the source tree's, else the installed share.

    :return: the directory.
    """
    if REPO_CONFIG.is_dir():
        return REPO_CONFIG
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory('shape_compliance')) / 'config'


def controller_parameters(path: Path) -> Dict[str, Any]:
    """The ``/shape_controller`` parameters of a config file.

    :param path: the YAML file.
    :return: its ``ros__parameters``.
    """
    with open(path, encoding='utf-8') as handle:
        return yaml.safe_load(handle)['/shape_controller']['ros__parameters']


def experiment_config(name: str) -> Dict[str, Any]:
    """The experiment definition ``config/experiments/<name>.yaml``.

    :param name: experiment name ('fig2', 'fig5', ...).
    :return: the parsed mapping.
    """
    path = config_dir() / 'experiments' / f'{name}.yaml'
    with open(path, encoding='utf-8') as handle:
        return yaml.safe_load(handle)


def controller_config_path(name: str) -> Path:
    """Path of a controller config given by file stem ('fig5_windows') or path.

    :param name: stem in config/ or a path to a YAML file.
    :return: the path.
    """
    path = Path(name)
    if path.suffix in ('.yaml', '.yml') and path.exists():
        return path
    return config_dir() / f'{name}.yaml'


def controller_dict(name: str, overrides: Optional[Mapping[str, Any]] = None
                    ) -> Dict[str, Any]:
    """The factory keys of a controller config (node-only keys such as ``rate`` dropped).

    :param name: stem in config/ or a path.
    :param overrides: values to set on top.
    :return: a dict for :func:`shape_compliance.factory.build_controller`.
    """
    params = controller_parameters(controller_config_path(name))
    params = {k: v for k, v in params.items() if k in DEFAULTS}
    params.update(overrides or {})
    return params


def scenario_specs(name: str, cfg: Mapping[str, Any], seed: int, pose_rate: float = 50.0,
                   trial: Optional[int] = None) -> List[Dict[str, Any]]:
    """One run spec per variant of an experiment on a seeded scenario (Figs. 6, 7, 9).

    Variants (``cfg['variants']``) have a label, optional controller ``overrides`` and
    ``open_loop`` (the rigid baseline, last by convention). ``bridge`` holds the bridge node's
    parameters of the same run (``scenario``, ``seed``), so nodes mode runs it too.

    :param name: experiment name (labels: ``<name>-v<i>``, or ``<name>-t<trial>-v<i>``).
    :param cfg: the experiment config (controller, scenario, duration, control_rate,
        pose_rate, variants).
    :param seed: scenario seed.
    :param pose_rate: body-pose samples per second unless the config gives ``pose_rate``.
    :param trial: trial number, if the experiment has several.
    :return: the specs.
    """
    tag = name if trial is None else f'{name}-t{trial}'
    out = []
    for i, v in enumerate(cfg['variants']):
        spec = {'name': name, 'variant': v['label'],
                'controller': controller_dict(cfg['controller'], v.get('overrides') or {}),
                'controller_name': cfg['controller'], 'sim': 'scenario',
                'scenario': cfg['scenario'], 'seed': int(seed),
                'bridge': with_plant({'scenario': cfg['scenario'], 'seed': int(seed)}, cfg),
                'duration': float(cfg['duration']),
                'control_rate': float(cfg.get('control_rate', 200.0)),
                'pose_rate': float(cfg.get('pose_rate', pose_rate)),
                'open_loop': bool(v.get('open_loop', False)), 'label': f'{tag}-v{i}'}
        if trial is not None:
            spec['trial'] = trial
        out.append(spec)
    return out


def with_plant(bridge: Dict[str, Any], cfg: Mapping[str, Any]) -> Dict[str, Any]:
    """Bridge parameters with the experiment's module overrides (``cfg['sea']``) added.

    An experiment config may name SEA module parameters (``sea: {stiffness: 7.0}``, or
    ``--set sea='{control_strategy: motor_servo}'``) to rerun it on another plant; they
    reach the simulator in fast mode and the bridge's ``sea.*`` parameters in nodes mode.

    :param bridge: the run's bridge parameters (changed in place).
    :param cfg: the experiment config.
    :return: ``bridge``.
    """
    sea = cfg.get('sea') or {}
    if not isinstance(sea, Mapping):
        raise ValueError(f"experiment key 'sea' must be a mapping of module parameters, "
                         f'got {sea!r}')
    if sea:
        bridge['sea'] = {**bridge.get('sea', {}), **sea}
    return bridge


def write_controller_yaml(path: Path, params: Mapping[str, Any]) -> Path:
    """Write controller parameters in the ``/shape_controller: ros__parameters:`` form.

    :param path: file to write.
    :param params: the parameters (lists of floats stay lists of floats).
    :return: `path`.
    """
    clean = {k: _plain(v) for k, v in params.items()}
    Path(path).write_text(yaml.safe_dump({'/shape_controller': {'ros__parameters': clean}}))
    return Path(path)


def write_bridge_yaml(path: Path, params: Mapping[str, Any]) -> Path:
    """Write bridge parameters in the ``/sim_bridge: ros__parameters:`` form.

    :param path: file to write.
    :param params: the parameters.
    :return: `path`.
    """
    clean = {k: _plain(v) for k, v in params.items()}
    Path(path).write_text(yaml.safe_dump({'/sim_bridge': {'ros__parameters': clean}}))
    return Path(path)


def _plain(value: Any) -> Any:
    """Numpy values to plain Python (floats stay floats, so ROS types them as doubles)."""
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def sim_config_from_bridge(params: Mapping[str, Any]):
    """The :class:`SimConfig` the bridge node builds from these parameters.

    Mirrors ``SimBridgeNode._sim_config``: ``pushes``/``pegs`` are YAML strings (or lists),
    ``base_pose`` is ``[x, y, yaw]`` with the head module resting on the ground, ``snake``
    and ``sea`` are mappings. Node-only keys (mode, rates of publishing, duration, ...) are
    ignored.

    :param params: bridge parameters.
    :return: the simulator configuration.
    """
    from sim_bridge.simulator import config_from_dict
    from sim_bridge.snake import SnakeParams
    data: Dict[str, Any] = {'sea': dict(params.get('sea', {})),
                            'snake': dict(params.get('snake', {}))}
    for key in ('pushes', 'pegs'):
        value = params.get(key, '[]')
        data[key] = (yaml.safe_load(value) if isinstance(value, str) else value) or []
    for key in ('physics_rate', 'gravity', 'seed', 'peg_friction', 'solver_iterations'):
        if key in params:
            data[key] = params[key]
    if 'initial_joint_positions' in params:
        data['initial_joint_positions'] = list(params['initial_joint_positions'])
    base = list(params.get('base_pose', [0.0, 0.0, 0.0]))
    radius = float(data['snake'].get('module_radius', SnakeParams().module_radius))
    data['base_position'] = (float(base[0]), float(base[1]), radius + 5e-4)
    data['base_yaw'] = float(base[2])
    if 'fixed_base' in params:
        data['fixed_base'] = bool(params['fixed_base'])
    return config_from_dict(data)


# ------------------------------------------------------------------------------ traces
@dataclass
class Trace:
    """What one run recorded, in either mode (arrays, one row per sample).

    Controller samples (every control tick): ``t``, ``nominal`` (sigma_0), ``desired``
    (sigma_d), ``external`` (J^T tau_ext), ``shape_force`` (F_sigma), ``phase``.
    Pose samples (``pose_t``): ``positions`` (samples, bodies, 3) [m] and ``orientations``
    (samples, bodies, 4) quaternions (x, y, z, w) of every body, head first.
    """

    names: List[str]
    t: np.ndarray
    nominal: np.ndarray
    desired: np.ndarray
    external: np.ndarray
    shape_force: np.ndarray
    phase: np.ndarray
    pose_t: np.ndarray
    positions: np.ndarray
    orientations: np.ndarray
    meta: Dict[str, Any] = field(default_factory=dict)

    def save(self, path: Path) -> Path:
        """Write the trace as a compressed .npz (meta as YAML text).

        :param path: file to write.
        :return: `path`.
        """
        np.savez_compressed(path, names=np.asarray(self.names), t=self.t, nominal=self.nominal,
                            desired=self.desired, external=self.external,
                            shape_force=self.shape_force, phase=self.phase,
                            pose_t=self.pose_t, positions=self.positions.astype(np.float32),
                            orientations=self.orientations.astype(np.float32),
                            meta=np.asarray(yaml.safe_dump(_plain(self.meta))))
        return Path(path)

    @classmethod
    def load(cls, path: Path) -> 'Trace':
        """Read a trace written by :meth:`save`.

        :param path: the .npz file.
        :return: the trace.
        """
        with np.load(path) as data:
            arrays = {k: data[k] for k in data.files}
        meta = yaml.safe_load(str(arrays.pop('meta')))
        names = [str(n) for n in arrays.pop('names')]
        arrays = {k: np.asarray(v, dtype=float) for k, v in arrays.items()}
        return cls(names=names, meta=meta or {}, **arrays)


class TraceRecorder:
    """Collects a :class:`Trace` tick by tick (fast mode)."""

    def __init__(self, names: Sequence[str]) -> None:
        """Start an empty recording.

        :param names: names of the shape parameters.
        """
        self.names = list(names)
        self.rows: Dict[str, List[Any]] = {k: [] for k in (
            't', 'nominal', 'desired', 'external', 'shape_force', 'phase')}
        self.pose_rows: Dict[str, List[Any]] = {'pose_t': [], 'positions': [],
                                                'orientations': []}

    def control(self, t: float, out) -> None:
        """Record one control tick.

        :param t: tick time [s].
        :param out: the controller's ControlOutput.
        """
        rows = self.rows
        rows['t'].append(t)
        rows['nominal'].append(np.array(out.nominal, dtype=float))
        rows['desired'].append(np.array(out.desired, dtype=float))
        rows['external'].append(np.array(out.external_force, dtype=float))
        rows['shape_force'].append(np.array(out.shape_force, dtype=float))
        rows['phase'].append(float(out.phase))

    def pose(self, t: float, positions: np.ndarray, orientations: np.ndarray) -> None:
        """Record one pose sample of every body.

        :param t: sample time [s].
        :param positions: (bodies, 3) [m].
        :param orientations: (bodies, 4) quaternions.
        """
        self.pose_rows['pose_t'].append(t)
        self.pose_rows['positions'].append(np.array(positions, dtype=float))
        self.pose_rows['orientations'].append(np.array(orientations, dtype=float))

    def trace(self, meta: Optional[Dict[str, Any]] = None) -> Trace:
        """The recording so far as a :class:`Trace`.

        :param meta: run description to attach.
        :return: the trace.
        """
        arrays = {k: np.asarray(v, dtype=float) for k, v in self.rows.items()}
        poses = {k: np.asarray(v, dtype=float) for k, v in self.pose_rows.items()}
        if poses['positions'].size == 0:
            poses['positions'] = np.zeros((0, 0, 3))
            poses['orientations'] = np.zeros((0, 0, 4))
        return Trace(names=self.names, meta=dict(meta or {}), **arrays, **poses)


# ------------------------------------------------------------------------------ fast mode
def run_lockstep(controller, sim, duration: float, control_rate: float = 200.0,
                 pose_rate: float = 50.0, stop: Optional[Callable[[float, Any], bool]] = None,
                 progress: Optional['Progress'] = None, effort_filter=None) -> Trace:
    """Step simulator and controller in lockstep, in this process, and record the run.

    :param controller: a ShapeController or CPGController (fresh, at phase 0).
    :param sim: a simulator with ``joint_state``, ``set_command``, ``step``, ``time``,
        ``body_poses``, ``config.physics_rate`` (SnakeSimulator, HexapodSimulator).
    :param duration: simulated seconds.
    :param control_rate: controller ticks per simulated second [Hz].
    :param pose_rate: body-pose samples per simulated second [Hz] (0: none).
    :param stop: called at each pose sample with (t, positions); True ends the run early.
    :param progress: optional progress line, advanced in simulated seconds.
    :param effort_filter: optional callable (t, effort) -> effort seen by the controller.
    :return: the trace (meta: 'duration' actually run, 'stopped_early').
    """
    substeps = max(1, int(round(sim.config.physics_rate / control_rate)))
    dt = substeps / sim.config.physics_rate
    pose_every = 0 if pose_rate <= 0 else max(1, int(round(1.0 / (pose_rate * dt))))
    ticks = int(round(duration / dt))
    rec = TraceRecorder(controller.shape.names)
    # The first tick starts from the reading it steps with, as the controller node does: one
    # reading per tick keeps the sensor noise draws in step with the bridge's.
    q, _, effort = sim.joint_state()
    controller.start_from(q)
    stopped = False
    shown = 0.0
    for k in range(ticks):
        t = k * dt
        if pose_every and k % pose_every == 0:
            pos, orn = sim.body_poses()
            rec.pose(t, pos, orn)
            if stop is not None and stop(t, pos):
                stopped = True
                break
        if k:
            _, _, effort = sim.joint_state()
        if effort_filter is not None:
            effort = effort_filter(t, effort)
        out = controller.step(dt, effort)
        rec.control(t, out)
        sim.set_command(out.command)
        sim.step(substeps)
        if progress is not None and t - shown >= 1.0:
            progress.advance(t - shown)
            shown = t
    end = sim.time
    if not stopped and pose_every:
        pos, orn = sim.body_poses()
        rec.pose(end, pos, orn)
    if progress is not None:
        progress.advance(end - shown)
    return rec.trace({'duration': end, 'stopped_early': stopped, 'control_rate': 1.0 / dt,
                      'physics_rate': sim.config.physics_rate})


def build(params: Mapping[str, Any]):
    """:func:`build_controller`, re-exported for the figure modules.

    :param params: factory keys.
    :return: the controller.
    """
    return build_controller(params)


# ------------------------------------------------------------------------------ progress
class Progress:
    """A one-line progress bar on stderr (no dependencies): done/total, elapsed, ETA."""

    def __init__(self, label: str, total: float, unit: str = '', stream=None,
                 min_interval: float = 0.5) -> None:
        """Start the bar.

        :param label: text in front.
        :param total: amount of work (trials, simulated seconds, ...).
        :param unit: shown after the counts.
        :param stream: where to write (default stderr).
        :param min_interval: least wall time between redraws [s].
        """
        self.label, self.total, self.unit = label, float(total), unit
        self.stream = stream or sys.stderr
        self.done = 0.0
        self.start = time.monotonic()
        self._drawn = 0.0
        self.min_interval = min_interval
        self._tty = hasattr(self.stream, 'isatty') and self.stream.isatty()
        self._finished = False
        self.draw(force=True)

    def advance(self, amount: float = 1.0) -> None:
        """Count `amount` more work done and redraw (throttled).

        :param amount: work done since the last call.
        """
        self.done = min(self.total, self.done + amount)
        self.draw()

    def draw(self, force: bool = False) -> None:
        """Redraw the line now (if forced or due).

        :param force: ignore the redraw interval.
        """
        now = time.monotonic()
        if not force and now - self._drawn < self.min_interval and self.done < self.total:
            return
        if not self._tty and not force and now - self._drawn < 10.0 and \
                self.done < self.total:
            return   # a log file gets a line every 10 s, not a stream of them
        self._drawn = now
        frac = self.done / self.total if self.total > 0 else 1.0
        width = 24
        bar = '#' * int(round(frac * width))
        elapsed = now - self.start
        eta = elapsed * (1.0 - frac) / frac if frac > 0 else math.nan
        text = (f'{self.label} [{bar:<{width}}] {self.done:g}/{self.total:g}{self.unit} '
                f'{elapsed:5.0f} s elapsed, ETA {eta:4.0f} s')
        finished = self.done >= self.total
        if finished and self._finished:
            return
        self._finished = finished
        end = '\r' if self._tty and not finished else '\n'
        self.stream.write(text + end)
        self.stream.flush()

    def close(self) -> None:
        """Finish the line."""
        if self.done < self.total:
            self.done = self.total
        self.draw(force=True)


# ------------------------------------------------------------------------------ output
def save_figure(fig, path: Path, dpi: int = 100) -> Path:
    """Save a matplotlib figure as a PNG under :data:`MAX_PNG_BYTES`, lowering dpi if needed.

    :param fig: the figure (closed afterwards).
    :param path: PNG to write.
    :param dpi: first resolution tried.
    :return: `path`.
    """
    import matplotlib.pyplot as plt
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    while True:
        fig.savefig(path, dpi=dpi)
        if path.stat().st_size <= MAX_PNG_BYTES or dpi <= 50:
            break
        dpi = int(dpi * 0.8)
    plt.close(fig)
    return path


def pyplot():
    """matplotlib.pyplot with the Agg backend (no display needed).

    :return: the pyplot module.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def default_jobs() -> int:
    """Worker processes by default: every core.

    :return: os.cpu_count() (1 if unknown).
    """
    return os.cpu_count() or 1


# ------------------------------------------------------------------------------ one run
def make_simulator(spec: Mapping[str, Any]):
    """The simulator a run spec asks for.

    ``spec['sim']``: 'snake' (the SEA snake from the bridge parameters ``spec['bridge']``)
    or 'scenario' (``sim_bridge.scenarios.load_scenario(spec['scenario'], seed)``, e.g. the
    hexapod or rock terrains). ``spec['terrain']`` may add bodies to a snake world after its
    reset (see :func:`build_extra_terrain`).

    :param spec: the run spec.
    :return: a simulator (close it when done).
    """
    kind = spec.get('sim', 'snake')
    with quiet_stdout():    # PyBullet prints its build time and argv on every connect
        if kind == 'scenario':
            from sim_bridge.scenarios import load_scenario
            scenario = load_scenario(spec['scenario'], int(spec.get('seed', 0)))
            sea = spec.get('bridge', {}).get('sea')
            if not sea:
                return scenario.make_simulator()
            return scenario.make_simulator(sea=replace(scenario.config.sea, **sea))
        if kind != 'snake':
            raise ValueError(f'unknown simulator kind {kind!r}')
        from sim_bridge.simulator import SnakeSimulator
        return SnakeSimulator(sim_config_from_bridge(spec['bridge']))


@contextlib.contextmanager
def quiet_stdout():
    """Send what C code writes to file descriptor 1 to /dev/null for a while."""
    sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:
        yield
        return
    try:
        with open(os.devnull, 'wb') as null:
            os.dup2(null.fileno(), 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def controller_params(spec: Mapping[str, Any]) -> Dict[str, Any]:
    """The controller keys of a run spec; ``open_loop`` turns compliance off.

    Open loop, the nominal gait is played with F_sigma = 0 while J^T tau_ext is still
    measured and reported (a rigid baseline; F_offset calibration in free locomotion).

    :param spec: the run spec.
    :return: factory keys (the node's parameters).
    """
    params = dict(spec['controller'])
    if spec.get('open_loop'):
        params['compliance_enabled'] = False
    return params


def run_fast(spec: Mapping[str, Any], progress=None) -> Trace:
    """Run one spec in this process (fast mode) and return its trace.

    :param spec: run spec (controller, sim, bridge/scenario, duration, rates, stop, seed;
        ``open_loop``: play the nominal gait, measuring but not applying the shape force).
    :param progress: optional object with ``advance(simulated seconds)``.
    :return: the trace, with the spec's name, variant and seed in its meta.
    """
    controller = build_controller(controller_params(spec))
    sim = make_simulator(spec)
    started = time.monotonic()
    try:
        stop = make_stop(spec.get('stop'))
        trace = run_lockstep(controller, sim, float(spec['duration']),
                             float(spec.get('control_rate', 200.0)),
                             float(spec.get('pose_rate', 50.0)), stop, progress)
    finally:
        sim.close()
    trace.meta.update({k: spec[k] for k in ('name', 'variant', 'seed', 'label') if k in spec})
    trace.meta['wall'] = time.monotonic() - started
    trace.meta['mode'] = 'fast'
    if spec.get('trace_path'):
        folder = Path(spec['trace_path']).parent
        folder.mkdir(parents=True, exist_ok=True)
        trace.save(Path(spec['trace_path']))
        # The parameter files the nodes would get: the run can be repeated through them.
        write_controller_yaml(folder / 'controller.yaml', controller_params(spec))
        if 'bridge' in spec:
            write_bridge_yaml(folder / 'sim_bridge.yaml', dict(spec['bridge'],
                                                               duration=spec['duration']))
    return trace


def make_stop(stop: Optional[Mapping[str, Any]]):
    """The early-stop rule of a spec (None: run the whole duration).

    ``{'kind': 'hull', 'hull': [[x, y], ...], 'front_bodies': n}``: stop once the first n
    bodies all lie outside the convex polygon (the Fig. 10 trial end).

    :param stop: the rule or None.
    :return: a callable (t, positions) -> bool, or None.
    """
    if not stop:
        return None
    if stop.get('kind') == 'hull':
        from sim_bridge.metrics import front_half_outside
        hull = np.asarray(stop['hull'], dtype=float)
        front = int(stop['front_bodies'])
        return lambda t, pos: front_half_outside(pos, hull, front)
    raise ValueError(f'unknown stop rule {stop!r}')


def truncate(trace: Trace, t_end: float) -> Trace:
    """The part of a trace before `t_end` (pose samples up to and including it).

    :param trace: the trace.
    :param t_end: end time [s].
    :return: a new trace with meta['duration'] = t_end.
    """
    keep = trace.t < t_end
    pkeep = trace.pose_t <= t_end
    meta = dict(trace.meta, duration=float(t_end))
    return Trace(names=list(trace.names), t=trace.t[keep], nominal=trace.nominal[keep],
                 desired=trace.desired[keep], external=trace.external[keep],
                 shape_force=trace.shape_force[keep], phase=trace.phase[keep],
                 pose_t=trace.pose_t[pkeep], positions=trace.positions[pkeep],
                 orientations=trace.orientations[pkeep], meta=meta)
