"""One run of the bridge: the simulator, its pacing, faults, commands and peg metrics.

No ROS here. :class:`BridgeRun` holds the run state that the ``sim_bridge`` node only
translates: it reads commands (:class:`sim_bridge.commands.CommandMatcher`), paces the
simulation (:mod:`sim_bridge.pacing`), passes the joint states through the feedback faults
(:class:`sim_bridge.faults.FeedbackFaults`), restarts the simulation once on
``fault.restart_at``, watches the peg run (:class:`sim_bridge.metrics.PegCrossing`) and
ends the run at its duration. What goes out goes to a :class:`RunOutput`, in the order the
node publishes it; wall time comes from an injected clock, so that a test drives a run
in-process with a clock of its own.
"""

from dataclasses import dataclass
import time
from typing import Callable, Dict, List, Optional, Protocol, Sequence, Tuple

import numpy as np

from .commands import CommandMatcher, Match
from .faults import FeedbackFaults
from .metrics import PegCrossing
from .pacing import Lockstep, LockstepPacer, RealtimePacer
from .plant_config import BridgePlant

MODES = ('realtime', 'lockstep')
#: How often the front-half rule is checked when no poses are published [Hz, sim time].
METRICS_RATE = 50.0


@dataclass(frozen=True)
class TickState:
    """A joint state as measured at one tick, in joint order.

    :param stamp_ns: sim time of the measurement [ns].
    :param position: joint angles [rad].
    :param velocity: joint velocities [rad/s].
    :param effort: reported efforts [N m].
    """

    stamp_ns: int
    position: List[float]
    velocity: List[float]
    effort: List[float]


class RunOutput(Protocol):
    """Where a run's output goes (the node publishes and logs it)."""

    def joint_state(self, state: TickState) -> None:
        """Send a joint state (``/joint_states``)."""

    def tick(self, time_ns: int, poses: bool) -> None:
        """Send the tick's clock and external force, and the body poses when ``poses``."""

    def left_pegs(self) -> None:
        """The front half has left the pegs (``/sim/left_pegs`` True)."""

    def log(self, level: str, text: str, throttle: bool = False) -> None:
        """Log ``text`` at ``level`` ('info' or 'warn'), throttled when ``throttle``."""


class BridgeRun:
    """The bridge's run state and decisions, for a simulator built from ``plant``.

    Use: :meth:`start` once the listeners are there, then :meth:`on_command` for every
    command and :meth:`on_timer` from a wall-clock timer (every tick in realtime mode, every
    :data:`sim_bridge.pacing.LOCKSTEP_IDLE_PERIOD` in lockstep); :attr:`done` is True once
    the run is over.

    :param sim: the simulator (``plant.make_simulator()``).
    :param plant: what it simulates (faults, duration, stopping rule).
    :param output: where the messages and log lines go.
    :param mode: 'realtime' or 'lockstep'.
    :param publish_rate: joint-state ticks per simulated second [Hz].
    :param pose_rate: body-pose rate [Hz, sim time]; 0: none.
    :param lockstep_timeout: lockstep: wall seconds to wait for a command.
    :param clock: wall clock [s] (default ``time.monotonic``).
    :param on_finish: called once when the run is over.
    :raises ValueError: on an unknown mode.
    """

    def __init__(self, sim, plant: BridgePlant, output: RunOutput, mode: str = 'realtime',
                 publish_rate: float = 200.0, pose_rate: float = 50.0,
                 lockstep_timeout: float = 1.0,
                 clock: Callable[[], float] = time.monotonic,
                 on_finish: Optional[Callable[[], None]] = None) -> None:
        if mode not in MODES:
            raise ValueError(f"parameter 'mode': must be 'realtime' or 'lockstep', got "
                             f'{mode!r}')
        self.sim = sim
        self.plant = plant
        self.output = output
        self.mode = mode
        self.clock = clock
        self._on_finish = on_finish
        rate = plant.config.physics_rate
        self.substeps = max(1, int(round(rate / publish_rate)))
        self.tick_rate = rate / self.substeps
        self.pose_every = 0 if pose_rate <= 0.0 else \
            max(1, int(round(self.tick_rate / pose_rate)))
        self.duration = plant.duration
        self.faults = plant.faults
        self.stop_when_out_of_pegs = plant.stop_when_out_of_pegs
        self.commands = CommandMatcher(sim.joint_names)
        self.realtime = RealtimePacer(self.tick_rate)
        self.lockstep = LockstepPacer(lockstep_timeout)
        self.feedback: FeedbackFaults[Optional[TickState]] = FeedbackFaults(
            plant.faults, int(plant.config.seed))
        self.pegs = PegCrossing([(q.x, q.y) for q in plant.config.pegs])
        self._check_every = self.pose_every or \
            max(1, int(round(self.tick_rate / METRICS_RATE)))
        self._command = np.asarray(sim.sea.command)
        self._velocity = sim.sea.velocity_command
        self._effort = sim.sea.effort_command
        self.ticks = 0
        self.commands_received = 0
        self.rejected: Dict[str, int] = {}
        self.restarts = 0
        self._epoch = 0  # counts simulation restarts
        # Per tick: (epoch, steps) -> the joint state sent (None: dropped or still delayed),
        # so that a tick said again is the very same state (noise drawn once per tick).
        self._tick_key: Optional[Tuple[int, int]] = None
        self._tick_state: Optional[TickState] = None
        self.done = False
        self.started = False
        self._run_started: Optional[float] = None
        self._run_ended: Optional[float] = None

    @property
    def misses(self) -> int:
        """Lockstep ticks advanced without their answer."""
        return self.lockstep.misses

    @property
    def dropped_ticks(self) -> int:
        """Realtime ticks given up because the timer ran late."""
        return self.realtime.dropped_ticks

    @property
    def dropped_states(self) -> int:
        """Joint states dropped by the feedback faults."""
        return self.feedback.dropped

    @property
    def left_pegs_at(self) -> Optional[float]:
        """Sim time the front half left the pegs, or ``None``."""
        return self.pegs.left_at

    @property
    def head_path(self) -> float:
        """Length of the head's path so far [m]."""
        return self.pegs.head_path

    # ----------------------------------------------------------------------------- pacing
    def start(self) -> None:
        """Start the clock: tick 0 goes out (and, in lockstep, the wait for its answer)."""
        if self.started:
            return
        self.started = True
        now = self.clock()
        self._run_started = now
        self.realtime.start(now)
        self.lockstep.published_at = now
        self._publish()
        if self.mode == 'lockstep' and self.lockstep.expected is None:
            self._advance()

    def on_timer(self) -> None:
        """The wall-clock timer fired: run the due ticks, or the lockstep idle decisions."""
        if self.done or not self.started:
            return
        if self.mode == 'realtime':
            self._realtime_timer()
        else:
            self._lockstep_timer()

    def _realtime_timer(self) -> None:
        now = self.clock()
        due, dropped = self.realtime.due(now, self.ticks)
        if due <= 0:
            return
        if dropped:
            factor, window = self.realtime.real_time_factor(now, self.ticks)
            self.output.log('warn', f'running late: {factor:.2f} times real time over the '
                            f'last {window:.1f} s, {self.dropped_ticks} ticks dropped so far',
                            throttle=True)
        for _ in range(due):
            if not self._step_tick():
                break
        self._publish()

    def _lockstep_timer(self) -> None:
        action = self.lockstep.on_timer(self.clock(), self.commands_received)
        if action is Lockstep.ADVANCE:
            self._advance()  # nothing was sent for this tick: nobody will answer it
        elif action is Lockstep.REPUBLISH:
            self._publish()  # the controller may not be up yet: say the tick again
        elif action is Lockstep.MISS:
            self.output.log('warn', f'no command for t = {self.sim.time:.3f} s within '
                            f'{self.lockstep.timeout:g} s; advancing with the last one '
                            f'({self.misses} misses)', throttle=True)
            self._advance()

    def _advance(self) -> None:
        # In lockstep a tick whose joint state was dropped (or is still in the delay line)
        # has no answer to wait for: go on with the last command at once.
        while not self.done:
            self._step_tick()
            self._publish()
            if self.mode != 'lockstep' or self.lockstep.expected is not None:
                break

    def _step_tick(self) -> bool:
        """Advance one tick; False (and stop) once the run is over."""
        self.sim.step(self.substeps)
        self.ticks += 1
        restart = self.faults.restart_at
        pending = restart > 0.0 and not self.restarts
        if pending and self.sim.time >= restart - 0.5 * self.sim.dt:
            self._restart()
            pending = False
        if self.ticks % self._check_every == 0:
            self._check_metrics()
        # With a restart to come, the duration counts from the restart.
        if not pending and self.duration > 0.0 and \
                self.sim.time >= self.duration - 0.5 * self.sim.dt:
            self._finish()
        return not self.done

    def _restart(self) -> None:
        self.output.log('warn', f'fault injection: restarting the simulation at '
                        f't = {self.sim.time:.3f} s; sim time jumps back to 0')
        self.sim.reset()
        self.restarts += 1
        self._epoch += 1
        self.feedback.restart()
        self.lockstep.restart()
        self._command = np.asarray(self.sim.sea.command)
        self._velocity = self.sim.sea.velocity_command
        self._effort = self.sim.sea.effort_command
        self.pegs.restart()

    def _finish(self) -> None:
        self.done = True
        self._run_ended = self.clock()
        if self._on_finish is not None:
            self._on_finish()

    def _check_metrics(self) -> None:
        if self.pegs.update(self.sim.time, self.sim.link_positions()):
            self.output.left_pegs()
            self.output.log('info', f'the front half left the pegs at t = {self.sim.time:.3f}'
                            f' s (head path {self.head_path:.3f} m)')
            if self.stop_when_out_of_pegs:
                self._finish()

    # ----------------------------------------------------------------------------- commands
    def on_command(self, names: Sequence[str], positions: Sequence[float], stamp_ns: int,
                   velocities: Sequence[float] = (), efforts: Sequence[float] = ()) -> None:
        """A command arrived (``sensor_msgs/JointState``'s fields and stamp).

        A rejected one is counted by reason and logged (throttled); it changes nothing.

        :param names: joint names (empty: all joints in order).
        :param positions: one angle per name [rad].
        :param stamp_ns: its stamp [ns] (lockstep: the tick it answers).
        :param velocities: one velocity per name [rad/s], or none (NaN or none: that loop off).
        :param efforts: one effort per name [N m], or none (NaN or none: that loop off).
        """
        match = self.commands.match(names, positions, self._command, velocities, efforts,
                                    self._velocity, self._effort)
        if match.command is None:
            self.rejected[match.reason] = self.rejected.get(match.reason, 0) + 1
            self.output.log('warn', f'command rejected ({match.reason}): {match.text}',
                            throttle=True)
            return
        if self.done:
            return
        self.commands_received += 1
        if self.commands_received == 1 and self._run_started is not None:
            # How long the robot's side waited for its controller (bench/bench_restart.py).
            self.output.log('info', f'first command {self.clock() - self._run_started:.3f} s '
                            'after the first joint state')
        if self.mode == 'realtime':
            self._set_command(match)
            return
        action = self.lockstep.on_command(stamp_ns, self.sim.time_ns)
        if action is not Lockstep.NOTHING:
            self._set_command(match)
        if action is Lockstep.ADVANCE:
            self._advance()

    def _set_command(self, match: Match) -> None:
        self._command, self._velocity, self._effort = match.command, match.velocity, match.effort
        self.sim.set_command(match.command, match.velocity, match.effort)

    # ----------------------------------------------------------------------------- output
    def tick_state(self) -> Optional[TickState]:
        """The joint state sent for the current tick (measured and faulted once per tick).

        :return: the state, or ``None`` when this tick sends none.
        """
        key = (self._epoch, self.sim.steps)
        if key == self._tick_key:
            return self._tick_state
        q, qd, effort = self.sim.joint_state()
        state = TickState(self.sim.time_ns, q.tolist(), qd.tolist(), effort.tolist())
        self._tick_key, self._tick_state = key, self.feedback.send(state)
        return self._tick_state

    def _publish(self) -> None:
        # The joint state first: the controller starts working while the rest goes out.
        state = self.tick_state()
        if state is not None:
            self.output.joint_state(state)
        self.output.tick(self.sim.time_ns,
                         bool(self.pose_every and self.ticks % self.pose_every == 0))
        self.lockstep.published(None if state is None else state.stamp_ns, self.clock())

    def summary(self) -> str:
        """One line on how the run went (ticks, misses, drops, faults, rejected commands).

        :return: the line.
        """
        extra = ''
        if self.faults.any:
            extra += (f', {self.dropped_states} joint states dropped, {self.restarts} '
                      f'restarts')
        if self.pegs.has_pegs:
            left = 'never' if self.left_pegs_at is None else f't = {self.left_pegs_at:.3f} s'
            extra += f', left the pegs: {left}'
        if self._run_started is not None:
            wall = (self._run_ended or self.clock()) - self._run_started
            sim_s = self.ticks * self.substeps * self.sim.dt
            extra += f', wall {wall:.3f} s, real-time factor {sim_s / max(wall, 1e-9):.3f}'
        return (f'sim_bridge: {self.ticks} ticks, t = {self.sim.time:.3f} s, '
                f'{self.commands_received} commands, {self.misses} lockstep misses, '
                f'{self.dropped_ticks} dropped ticks, head path {self.head_path:.3f} m, '
                f'rejected {self.rejected}{extra}')
