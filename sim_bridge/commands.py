"""Joint commands by name: the bridge's reading of a ``sensor_msgs/JointState`` command.

Commands are matched by name (unknown names ignored, joints not named keep their command);
a command without names is taken as all positions in joint order. Velocities and efforts are
optional, as on the modules: an empty field or a NaN switches that loop off for the joint.
A non-finite position, an infinite velocity or effort, a length mismatch or no known name
reject the whole command with a reason.
"""

from typing import Dict, NamedTuple, Optional, Sequence, Tuple

import numpy as np

#: The reasons a command is rejected, as counted in the bridge's summary.
REJECT_REASONS = ('bad_length', 'non_finite', 'unknown_names', 'malformed')

# Distinct name orders remembered; a sender that varies its order forever costs a lookup.
_ORDER_CACHE = 64
_UNSEEN = object()


class Match(NamedTuple):
    """A command read: the full command vector, or why there is none.

    :param command: one angle per joint [rad], or ``None`` when rejected.
    :param reason: one of :data:`REJECT_REASONS` when rejected, else ''.
    :param text: what was wrong, for the log.
    :param velocity: one velocity per joint [rad/s], NaN where that loop is off.
    :param effort: one effort per joint [N m], NaN where that loop is off.
    """

    command: Optional[np.ndarray]
    reason: str = ''
    text: str = ''
    velocity: Optional[np.ndarray] = None
    effort: Optional[np.ndarray] = None


class CommandMatcher:
    """Reads commands for a robot with these joint names.

    :param names: the robot's joint names, in joint order.
    """

    def __init__(self, names: Sequence[str]) -> None:
        self.names = list(names)
        self.n = len(self.names)
        self._index = {name: i for i, name in enumerate(self.names)}
        self._order_cache: Dict[Tuple[str, ...], Optional[Tuple[np.ndarray, np.ndarray]]] = {}

    def match(self, names: Sequence[str], positions: Sequence[float], current: np.ndarray,
              velocities: Sequence[float] = (), efforts: Sequence[float] = (),
              current_velocity: Optional[np.ndarray] = None,
              current_effort: Optional[np.ndarray] = None) -> Match:
        """The command vectors for a message's ``name``, ``position``, ``velocity``, ``effort``.

        :param names: joint names (empty: all joints in order).
        :param positions: one angle per name [rad].
        :param current: the command now (joints not named keep theirs).
        :param velocities: one velocity per name [rad/s] (NaN: off), or none: off.
        :param efforts: one effort per name [N m] (NaN: off), or none: off.
        :param current_velocity: the velocity command now (``None``: all off).
        :param current_effort: the effort command now (``None``: all off).
        :return: the match.
        """
        try:
            return self._match(names, positions, current, velocities, efforts,
                               current_velocity, current_effort)
        except (TypeError, ValueError) as exc:  # a malformed message never takes us down
            return Match(None, 'malformed', str(exc))

    def _order(self, names: Sequence[str]) -> Optional[Tuple[np.ndarray, np.ndarray]]:
        """(source, destination) indices of the known names; ``None``: all joints in order."""
        key = tuple(names)
        order = self._order_cache.get(key, _UNSEEN)
        if order is _UNSEEN:
            src = [i for i, name in enumerate(key) if name in self._index]
            dst = [self._index[key[i]] for i in src]
            # Every joint in joint order (what the controller sends): None, no indexing.
            order = None if src == dst == list(range(self.n)) else \
                (np.array(src, dtype=int), np.array(dst, dtype=int))
            if len(self._order_cache) < _ORDER_CACHE:
                self._order_cache[key] = order
        return order

    def _match(self, names: Sequence[str], positions: Sequence[float], current: np.ndarray,
               velocities: Sequence[float], efforts: Sequence[float],
               current_velocity: Optional[np.ndarray],
               current_effort: Optional[np.ndarray]) -> Match:
        n_pos = len(positions)
        if not names and n_pos != self.n:
            return Match(None, 'bad_length', f'{n_pos} positions without names')
        if names and n_pos != len(names):
            return Match(None, 'bad_length', f'{n_pos} positions for {len(names)} names')
        for label, values in (('velocities', velocities), ('efforts', efforts)):
            if len(values) not in (0, n_pos):
                return Match(None, 'bad_length', f'{len(values)} {label} for {n_pos} positions')
        order = self._order(names) if names else None
        if order is not None and order[0].size == 0:
            return Match(None, 'unknown_names', f'no known joint in {list(names)[:4]}...')
        src = slice(None) if order is None else order[0]
        values = np.array(positions, dtype=float)[src]
        if not np.all(np.isfinite(values)):
            return Match(None, 'non_finite', 'non-finite position')
        extras = []
        for label, given in (('velocity', velocities), ('effort', efforts)):
            extra = np.array(given, dtype=float)[src] if len(given) else None
            if extra is not None and np.any(np.isinf(extra)):
                return Match(None, 'non_finite', f'infinite {label}')
            extras.append(extra)
        if order is None:
            velocity, effort = (np.full(self.n, np.nan) if e is None else e for e in extras)
            return Match(values, velocity=velocity, effort=effort)
        dst = order[1]
        command = np.array(current, dtype=float)
        command[dst] = values
        out = []
        for extra, now in zip(extras, (current_velocity, current_effort)):
            full = np.full(self.n, np.nan) if now is None else np.array(now, dtype=float)
            full[dst] = np.nan if extra is None else extra
            out.append(full)
        return Match(command, velocity=out[0], effort=out[1])
