"""Fig. 10 trial classes from the body's motion."""

import numpy as np

from shape_compliance.experiments import outcomes
from shape_compliance.experiments.trace import Trace


def _trial(body_xy, stopped, rate=50.0):
    """A trace of (samples, bodies, 2) positions."""
    xy = np.asarray(body_xy, dtype=float)
    n, bodies = xy.shape[:2]
    positions = np.concatenate([xy, np.zeros((n, bodies, 1))], axis=2)
    z = np.zeros((1, 1))
    return Trace(names=['A1'], t=np.zeros(1), nominal=z, desired=z, external=z,
                 shape_force=z, phase=np.zeros(1), pose_t=np.arange(n) / rate,
                 positions=positions, orientations=np.zeros((n, bodies, 4)),
                 meta={'stopped_early': stopped})


def _straight(n, step, direction=(1.0, 0.0), swing=0.0):
    """18 bodies in a line along +x (head first), the whole body moved `step` per sample."""
    body = np.stack([-0.1 * np.arange(18), np.zeros(18)], axis=1)
    t = np.arange(n)
    shift = step * t[:, None] * np.asarray(direction)[None, :]
    out = body[None] + shift[:, None, :]
    out[:, 0, 1] += swing * np.sin(t / 5.0)            # the head alone swings across
    return out


def test_exits_are_crossed_or_sideways_by_the_direction_of_travel():
    assert outcomes.classify(_trial(_straight(500, 0.005), True)) == 'crossed'
    assert outcomes.classify(_trial(_straight(500, 0.005, (0.3, 1.0)), True)) == 'left sideways'
    assert outcomes.classify(_trial(_straight(500, 0.005, (-1.0, 0.0)), True)) == \
        'left sideways'


def test_timeouts_are_slow_progress_jammed_or_thrashing_by_their_last_seconds():
    n = 50 * 120
    assert outcomes.classify(_trial(_straight(n, 0.0004), False)) == 'slow progress'
    assert outcomes.classify(_trial(_straight(n, 0.0), False)) == 'jammed at a peg'
    assert outcomes.classify(_trial(_straight(n, 0.0, swing=0.1), False)) == \
        'thrashing in place'
    # Progress early in a trial does not count once the body stopped.
    moved = _straight(n // 2, 0.001)
    moved_then_stuck = np.concatenate([moved, np.repeat(moved[-1:], n // 2, axis=0)])
    assert outcomes.classify(_trial(moved_then_stuck, False)) == 'jammed at a peg'


def test_counts_list_every_class():
    assert outcomes.counts({'a': 'crossed', 'b': 'crossed', 'c': 'jammed at a peg'}) == {
        'crossed': 2, 'left sideways': 0, 'slow progress': 0, 'jammed at a peg': 1,
        'thrashing in place': 0}
