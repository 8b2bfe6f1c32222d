"""Joint commands by name: the bridge's reading of a ``sensor_msgs/JointState`` command.

Commands are matched by name (unknown names ignored, joints not named keep their command);
a command without names is taken as all positions in joint order. Non-finite values, a
name/position length mismatch or no known name reject the whole command with a reason.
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
    """

    command: Optional[np.ndarray]
    reason: str = ''
    text: str = ''


class CommandMatcher:
    """Reads commands for a robot with these joint names.

    :param names: the robot's joint names, in joint order.
    """

    def __init__(self, names: Sequence[str]) -> None:
        self.names = list(names)
        self.n = len(self.names)
        self._index = {name: i for i, name in enumerate(self.names)}
        self._order_cache: Dict[Tuple[str, ...], Optional[Tuple[np.ndarray, np.ndarray]]] = {}

    def match(self, names: Sequence[str], positions: Sequence[float],
              current: np.ndarray) -> Match:
        """The command vector for a message's ``name`` and ``position`` fields.

        :param names: joint names (empty: all joints in order).
        :param positions: one angle per name [rad].
        :param current: the command now (joints not named keep theirs).
        :return: the match.
        """
        try:
            return self._match(names, positions, current)
        except (TypeError, ValueError) as exc:  # a malformed message never takes us down
            return Match(None, 'malformed', str(exc))

    def _match(self, names: Sequence[str], positions: Sequence[float],
               current: np.ndarray) -> Match:
        n_pos = len(positions)
        if not names:
            if n_pos != self.n:
                return Match(None, 'bad_length', f'{n_pos} positions without names')
            values = np.asarray(positions, dtype=float)
            if not np.all(np.isfinite(values)):
                return Match(None, 'non_finite', 'non-finite position')
            return Match(values)
        if n_pos != len(names):
            return Match(None, 'bad_length', f'{n_pos} positions for {len(names)} names')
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
        if order is None:
            values = np.array(positions, dtype=float)
            if not np.all(np.isfinite(values)):
                return Match(None, 'non_finite', 'non-finite position')
            return Match(values)
        src, dst = order
        if src.size == 0:
            return Match(None, 'unknown_names', f'no known joint in {list(key)[:4]}...')
        values = np.asarray(positions, dtype=float)[src]
        if not np.all(np.isfinite(values)):
            return Match(None, 'non_finite', 'non-finite position')
        command = np.array(current, dtype=float)
        command[dst] = values
        return Match(command)
