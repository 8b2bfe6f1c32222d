"""Fault injection, off by default, all seeded.

Where each fault lives:

* in the sensor model (:class:`sim_bridge.plant.sea.SEAParams`): effort noise
  (``effort_noise_std``) and spikes (``effort_spike_probability``, ``effort_spike_magnitude``);
* in the simulator (:class:`Stall`): a motor that stops following its commands between two
  times, its spring still acting;
* in the bridge (:class:`BridgeFaults`): joint-state messages dropped or delayed on their way
  to the controller, and a restart of the simulation mid-run (sim time jumps back to 0),
  which exercises the controller's clock-jump handling.
"""

from collections import deque
from dataclasses import dataclass, fields
import math
from typing import Any, Deque, Generic, Iterable, List, Mapping, Optional, Sequence, TypeVar

import numpy as np

# Stream of the bridge's fault generator, so that it never shares draws with sensor noise.
FAULT_STREAM = 0xFA17

State = TypeVar('State')


@dataclass(frozen=True)
class Stall:
    """Joint ``joint`` (index, head/leg-major order) stops following commands in [start, end).

    :param joint: joint index, 0-based.
    :param start: sim time the motor seizes [s].
    :param end: sim time it follows again [s] (``inf``: never).
    """

    joint: int
    start: float
    end: float = math.inf

    def __post_init__(self) -> None:
        """Check the values."""
        object.__setattr__(self, 'joint', int(self.joint))
        object.__setattr__(self, 'start', float(self.start))
        object.__setattr__(self, 'end', float(self.end))
        if self.joint < 0:
            raise ValueError('Stall.joint must be >= 0')
        if not math.isfinite(self.start) or math.isnan(self.end) or self.end < self.start:
            raise ValueError('Stall needs a finite start and end >= start')

    def active(self, t: float) -> bool:
        """Whether the stall holds at sim time ``t``."""
        return self.start <= t < self.end


def stalls_from_config(items: Iterable[Any], joint_names: Optional[Sequence[str]] = None
                       ) -> List[Stall]:
    """Parse stalls: mappings ``{joint, start[, end]}``; ``joint`` an index or a joint name.

    :param items: the list.
    :param joint_names: names to resolve named joints with.
    :return: the stalls.
    :raises ValueError: on a malformed entry or an unknown name.
    """
    out = []
    for i, item in enumerate(items or []):
        try:
            if isinstance(item, Stall):
                out.append(item)
                continue
            if not isinstance(item, Mapping):
                raise ValueError('must be a mapping')
            unknown = set(item) - {'joint', 'start', 'end'}
            if unknown:
                raise ValueError(f'unknown keys {sorted(unknown)}')
            kw = dict(item)
            joint = kw.get('joint')
            if isinstance(joint, str):
                if joint_names is None or joint not in joint_names:
                    raise ValueError(f'unknown joint {joint!r}')
                kw['joint'] = list(joint_names).index(joint)
            out.append(Stall(**kw))
        except (TypeError, ValueError) as exc:
            raise ValueError(f'stall {i}: {exc}') from exc
    return out


class StallSchedule:
    """The stall mask over time for a set of stalls (cheap when there are none)."""

    def __init__(self, stalls: Sequence[Stall], n_joints: int) -> None:
        """Check the joint indices.

        :param stalls: the stalls.
        :param n_joints: number of joints of the robot.
        """
        for s in stalls:
            if s.joint >= n_joints:
                raise ValueError(f'stall joint {s.joint} out of range [0, {n_joints - 1}]')
        self.stalls = tuple(stalls)
        self.n = n_joints
        self._last: Optional[tuple] = None

    def mask(self, t: float) -> Optional[np.ndarray]:
        """Stalled joints at time ``t``; ``None`` if none.

        :param t: sim time [s].
        """
        active = tuple(s.joint for s in self.stalls if s.active(t))
        if not active:
            return None
        out = np.zeros(self.n, dtype=bool)
        out[list(active)] = True
        return out

    def changed(self, t: float) -> bool:
        """Whether the set of active stalls differs from the last call's (first call: True)."""
        active = tuple(s.active(t) for s in self.stalls)
        if active == self._last:
            return False
        self._last = active
        return True

    def reset(self) -> None:
        """Forget the last state (after a simulator reset)."""
        self._last = None


@dataclass(frozen=True)
class BridgeFaults:
    """Faults between the simulator and the controller (see the module docstring).

    :param drop_probability: probability that a tick's joint state is not published [0..1].
        In lockstep a dropped tick advances at once with the last command (the controller
        never saw the state), instead of waiting for the timeout.
    :param delay_ticks: joint states reach the controller this many ticks late (stamped with
        their measurement time; /clock is not delayed). Lockstep waits for the answer to the
        delayed state.
    :param restart_at: sim time [s] at which the bridge resets the simulation once (time
        jumps back to 0 and the robot to its start pose; the run's duration then counts from
        the restart); <= 0: never.
    """

    drop_probability: float = 0.0
    delay_ticks: int = 0
    restart_at: float = 0.0

    def __post_init__(self) -> None:
        """Check the values."""
        object.__setattr__(self, 'delay_ticks', int(self.delay_ticks))
        if not 0.0 <= float(self.drop_probability) <= 1.0:
            raise ValueError('drop_probability must be in [0, 1]')
        if not 0 <= self.delay_ticks <= 10000:
            raise ValueError('delay_ticks must be in [0, 10000]')
        if not math.isfinite(self.restart_at):
            raise ValueError('restart_at must be finite')

    @property
    def any(self) -> bool:
        """Whether any fault is switched on."""
        return self != BridgeFaults()


def bridge_faults_from_config(data: Optional[Mapping[str, Any]]) -> BridgeFaults:
    """Parse a mapping with the fields of :class:`BridgeFaults`.

    :param data: the mapping (``None``: no faults).
    :return: the faults.
    :raises ValueError: on unknown keys or bad values.
    """
    data = dict(data or {})
    allowed = {f.name for f in fields(BridgeFaults)}
    unknown = set(data) - allowed
    if unknown:
        raise ValueError(f'unknown fault keys {sorted(unknown)}')
    try:
        return BridgeFaults(**data)
    except TypeError as exc:
        raise ValueError(str(exc)) from exc


class FeedbackFaults(Generic[State]):
    """The joint states' way to the controller under :class:`BridgeFaults`: delays and drops.

    Call :meth:`send` once per tick with the tick's state; it returns what reaches the
    controller this tick. The drop draws come from a generator of their own (seed and
    :data:`FAULT_STREAM`), so that switching a fault on moves no other draw.

    :param faults: the faults.
    :param seed: the run's seed.
    """

    def __init__(self, faults: BridgeFaults, seed: int) -> None:
        self.faults = faults
        self._rng = np.random.default_rng([int(seed), FAULT_STREAM])
        self._delayed: Deque[State] = deque()
        self.dropped = 0

    def send(self, state: State) -> Optional[State]:
        """The state that goes out this tick.

        :param state: the state measured this tick.
        :return: the state ``delay_ticks`` ticks old (``None`` while the line fills), or
            ``None`` when the tick's message is dropped.
        """
        f = self.faults
        out: Optional[State] = state
        if f.delay_ticks:
            self._delayed.append(state)
            out = self._delayed.popleft() if len(self._delayed) > f.delay_ticks else None
        # One draw per tick, whether or not a state is due, so the drops follow the seed.
        if f.drop_probability > 0.0 and self._rng.random() < f.drop_probability:
            if out is not None:
                self.dropped += 1
            out = None
        return out

    def restart(self) -> None:
        """The simulation restarted: what was still on its way is lost."""
        self._delayed.clear()
