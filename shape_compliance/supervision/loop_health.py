"""The control loop's health: the values and the level the diagnostics report."""

from dataclasses import dataclass, field
import enum
from typing import Dict, List, Mapping, Sequence, Tuple


class Level(enum.IntEnum):
    """Diagnostic levels (diagnostic_msgs/DiagnosticStatus's numbers)."""

    OK = 0
    WARN = 1
    ERROR = 2


#: Share of late ticks beyond which the loop is reported late.
LATE_SHARE_WARN = 0.005


@dataclass
class LoopSnapshot:
    """What the loop knows of itself at one moment (filled by the node)."""

    family: str
    active: bool
    started: bool
    stale: bool
    input_age: float                       # s; inf before the first joint state
    watchdog_trips: int
    rejected_commands: int
    tuning_running: bool
    received: int
    accepted: int
    rejected: Mapping[str, int] = field(default_factory=dict)   # reason -> count
    timing: Mapping[str, float] = field(default_factory=dict)   # LoopStats.summary()
    behind: str = ''                       # OverloadMonitor.report(): '' while keeping up
    load: Sequence[Tuple[str, str]] = ()   # OverloadMonitor.values


def loop_health(snap: LoopSnapshot) -> Tuple[Level, str, List[Tuple[str, str]]]:
    """The level, message and key-value pairs of one diagnostics report.

    :param snap: the loop's state.
    :return: (level, message, [(key, value), ...]) in the order they are published.
    """
    values: Dict[str, str] = {f'{k}': f'{v:.3f}' for k, v in snap.timing.items()}
    values.update({
        'family': snap.family,
        'active': str(snap.active).lower(),
        'input_age_ms': f'{snap.input_age * 1e3:.3f}',
        'watchdog': 'tripped' if snap.stale else 'ok',
        'watchdog_trips': str(snap.watchdog_trips),
        'rejected_commands': str(snap.rejected_commands),
        'tuning_ramp': 'running' if snap.tuning_running else 'idle',
        'joint_states_received': str(snap.received),
        'joint_states_accepted': str(snap.accepted),
    })
    for reason, count in sorted(snap.rejected.items()):
        values[f'rejected_{reason}'] = str(count)
    values['rejected_total'] = str(sum(snap.rejected.values()))
    values.update(snap.load)
    level, message = Level.OK, 'running'
    if not snap.active:
        level, message = Level.OK, 'inactive'
    elif not snap.started:
        level, message = Level.WARN, 'waiting for joint states'
    elif snap.stale:
        level, message = Level.WARN, 'joint states stale (watchdog)'
    elif snap.behind:
        level, message = Level.WARN, snap.behind
    elif snap.timing.get('late_share', 0.0) > LATE_SHARE_WARN:
        level, message = Level.WARN, 'loop late'
    if snap.rejected_commands:
        level, message = Level.ERROR, 'non-finite command held back'
    return level, message, list(values.items())
