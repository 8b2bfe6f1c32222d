"""The input gate: only well-formed joint states reach the controller.

A joint state is integrated only if its names are the configured joints (in any order, each
once; others only with ``allow_extra_joints``), it has one effort per name, and every effort
is finite and plausible. Every rejection is counted by reason, for the diagnostics.
"""

from typing import Callable, Dict, Optional, Sequence, Tuple

import numpy as np

#: Largest |effort| believed [N m]: no SEA module reports kN m, and 1e300 would overflow J^T tau.
MAX_EFFORT = 1e4

#: Reasons a joint state is rejected (the diagnostics' ``rejected_<reason>`` keys).
REASONS = ('duplicate_names', 'unknown_names', 'missing_names', 'bad_length', 'non_finite',
           'bad_position')

_CACHE_SIZE = 16


class JointStateGate:
    """Validates joint states and puts their values in the configured joint order.

    :param joint_names: the configured joints, in the order of the command arrays.
    :param allow_extra_joints: accept messages that also carry other joints.
    :param on_reject: called with (reason, detail) for every rejection (e.g. a throttled log).
    """

    def __init__(self, joint_names: Sequence[str], allow_extra_joints: bool = False,
                 on_reject: Optional[Callable[[str, str], None]] = None) -> None:
        self.joint_names = list(joint_names)
        self._index = {name: i for i, name in enumerate(self.joint_names)}
        self._allow_extra = bool(allow_extra_joints)
        self._on_reject = on_reject
        self._orders: Dict[Tuple[str, ...], np.ndarray] = {}
        self.received = 0      # joint states offered
        self.accepted = 0      # of which passed
        self.rejected: Dict[str, int] = {}

    @property
    def allow_extra_joints(self) -> bool:
        """Return whether messages may carry joints beyond the configured ones."""
        return self._allow_extra

    @allow_extra_joints.setter
    def allow_extra_joints(self, allow: bool) -> None:
        self._allow_extra = bool(allow)
        self._orders.clear()     # an order cached under the old rule must be checked again

    def _reject(self, reason: str, detail: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1
        if self._on_reject is not None:
            self._on_reject(reason, detail)

    def order(self, names: Sequence[str]) -> Optional[np.ndarray]:
        """Where each configured joint is in a message with these names (None: rejected).

        :param names: the message's joint names.
        :return: ``order[i]`` = index in the message of configured joint ``i``.
        """
        key = tuple(names)
        order = self._orders.get(key)
        if order is not None:
            return order
        if len(set(key)) != len(key):
            self._reject('duplicate_names', 'duplicate joint names')
            return None
        unknown = [n for n in key if n not in self._index]
        if unknown and not self._allow_extra:
            self._reject('unknown_names', f'unknown joints {unknown[:3]}')
            return None
        missing = set(self.joint_names) - set(key)
        if missing:
            self._reject('missing_names', f'missing joints {sorted(missing)[:3]}')
            return None
        order = np.array([key.index(n) for n in self.joint_names])
        if len(self._orders) < _CACHE_SIZE:
            self._orders[key] = order
        return order

    def admit(self, names: Sequence[str], effort: Sequence[float]
              ) -> Optional[Tuple[np.ndarray, np.ndarray]]:
        """Check one joint state; count it as received, and as accepted or rejected.

        :param names: the message's joint names.
        :param effort: its efforts, one per name.
        :return: (efforts in configured order, the order), or None if rejected.
        """
        self.received += 1
        order = self.order(names)
        if order is None:
            return None
        n = len(names)
        if len(effort) != n:
            self._reject('bad_length', f'{len(effort)} efforts for {n} names')
            return None
        values = np.asarray(effort, dtype=float)[order]
        if not np.all(np.isfinite(values)) or np.any(np.abs(values) > MAX_EFFORT):
            self._reject('non_finite', 'non-finite or absurd effort')
            return None
        self.accepted += 1
        return values, order

    def start_positions(self, position: Sequence[float], order: np.ndarray,
                        n_names: int) -> Optional[np.ndarray]:
        """The positions of an admitted joint state, checked for a start from them.

        :param position: the message's positions.
        :param order: the order :meth:`admit` returned.
        :param n_names: the number of names in the message.
        :return: positions in configured order, or None (counted as ``bad_position``).
        """
        if len(position) != n_names or not np.all(np.isfinite(position)):
            self._reject('bad_position', 'first joint state needs finite positions')
            return None
        return np.asarray(position, dtype=float)[order]
