"""Fast mode: simulator and controller stepped in lockstep in this process.

Lockstep, as the bridge and the controller node do it: at tick k the simulator's joint state
(time t_k) goes to the controller, whose command is applied for the next
``physics_rate / control_rate`` physics steps; the controller's first tick uses dt = one
period and starts from the measured joint positions. The simulator comes from the same
``/sim_bridge`` parameters the bridge node would get, so both modes run the same plant.
"""

import contextlib
import os
from pathlib import Path
import sys
import time
from typing import Any, Callable, Optional, Sequence


from shape_compliance.experiments.progress import Progress
from shape_compliance.experiments.run_spec import RunSpec
from shape_compliance.experiments.trace import Trace, TraceRecorder
from shape_compliance.control.factory import build_controller
from shape_compliance.params.files import write_parameter_file


def physics_steps_per_tick(physics_rate: float, control_rate: float) -> int:
    """How many physics steps one control tick spans.

    :raises ValueError: unless the control rate is the physics rate divided by a whole number
        (rounding would run the controller at another rate than the one asked for).
    """
    ratio = physics_rate / control_rate
    steps = int(round(ratio))
    if steps < 1 or abs(ratio - steps) > 1e-9 * ratio:
        raise ValueError(f'control_rate {control_rate:g} Hz is not physics_rate '
                         f'{physics_rate:g} Hz divided by a whole number (e.g. '
                         f'{physics_rate / max(1, steps):g} Hz)')
    return steps


def check_rates(specs: Sequence[RunSpec]) -> None:
    """Refuse, before any runs, specs whose control rate does not divide their physics rate.

    :param specs: the runs (one plant is built per distinct world and rate, not per run).
    :raises ValueError: naming the first such run.
    """
    from sim_bridge.plant_config import plant_from_parameters
    seen = set()
    for spec in specs:
        key = (spec.bridge.get('scenario'), spec.bridge.get('physics_rate'), spec.control_rate)
        if key in seen:
            continue
        seen.add(key)
        physics_rate = plant_from_parameters(spec.bridge).config.physics_rate
        try:
            physics_steps_per_tick(physics_rate, float(spec.control_rate))
        except ValueError as exc:
            raise ValueError(f'run {spec.label or spec.name}: {exc}') from None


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
    substeps = physics_steps_per_tick(sim.config.physics_rate, control_rate)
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


def make_simulator(spec: RunSpec):
    """The simulator of a run: the plant the bridge node builds from ``spec.bridge``.

    :param spec: the run spec.
    :return: a simulator (close it when done).
    """
    from sim_bridge.plant_config import plant_from_parameters
    plant = plant_from_parameters(spec.bridge)
    with quiet_stdout():    # PyBullet prints its build time and argv on every connect
        return plant.make_simulator()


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


def run_fast(spec: RunSpec, progress=None) -> Trace:
    """Run one spec in this process (fast mode) and return its trace.

    :param spec: the run spec.
    :param progress: optional object with ``advance(simulated seconds)``.
    :return: the trace, with the spec's name, variant, seed and label in its meta.
    """
    controller = build_controller(spec.controller_parameters())
    sim = make_simulator(spec)
    started = time.monotonic()
    try:
        trace = run_lockstep(controller, sim, float(spec.duration), float(spec.control_rate),
                             float(spec.pose_rate), spec.stop, progress)
    finally:
        sim.close()
    trace.meta.update(spec.meta())
    trace.meta['wall'] = time.monotonic() - started
    trace.meta['mode'] = 'fast'
    if spec.trace_path:
        save_run(spec, trace)
    return trace


def save_run(spec: RunSpec, trace: Trace) -> Path:
    """Write a fast run's trace and the parameter files the nodes would get.

    :param spec: the run spec (``trace_path`` set).
    :param trace: its trace.
    :return: the run's folder.
    """
    folder = Path(spec.trace_path).parent
    folder.mkdir(parents=True, exist_ok=True)
    trace.save(Path(spec.trace_path))
    # The parameter files the nodes would get: the run can be repeated through them.
    write_parameter_file(folder / 'controller.yaml', spec.controller_parameters())
    if spec.bridge:
        write_parameter_file(folder / 'sim_bridge.yaml',
                             dict(spec.bridge, duration=spec.duration))
    return folder
