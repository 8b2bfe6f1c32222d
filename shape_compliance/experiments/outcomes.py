"""Why Fig. 10 trials end as they do: each trial classified from its recorded body motion.

Classes (rules fixed before they were applied to the pre-registered trials; exploratory, not
a registered hypothesis):

* **crossed**: the front half left the pegs' hull, and its centroid's displacement since the
  start points more along the start heading than across it;
* **left sideways**: it left the hull with the larger part of that displacement across the
  heading (or backwards);
* a trial that ran out of time is judged on its last ``window`` seconds: **slow progress**
  when the front half's centroid still moved at least ``moving`` metres in them; else
  **jammed at a peg** when the head's own path in them is shorter than ``swinging`` metres (the
  body pinned: the joints cannot swing it), **thrashing in place** when it is longer (the body
  swings and gets nowhere).
"""

from typing import Dict, Mapping, Sequence

import numpy as np

from shape_compliance.experiments.plotting import pyplot, save_figure
from shape_compliance.experiments.trace import Trace
from sim_bridge.metrics import arc_length_travelled, FRONT_BODIES

CLASSES = ('crossed', 'left sideways', 'slow progress', 'jammed at a peg', 'thrashing in place')
#: Defaults of :func:`classify` [s, m, m].
WINDOW, MOVING, SWINGING = 30.0, 0.3, 1.0


def classify(trace: Trace, window: float = WINDOW, moving: float = MOVING,
             swinging: float = SWINGING) -> str:
    """The class of one trial (see the module).

    :param trace: a Fig. 10 trial (body positions, meta ``stopped_early``).
    :param window: the last seconds a timed-out trial is judged on.
    :param moving: least net motion of the front half in them for 'slow progress' [m].
    :param swinging: least head path in them for 'thrashing in place' [m].
    :return: one of :data:`CLASSES`.
    """
    trace.require('trial class', poses=2)
    xy = np.asarray(trace.positions, dtype=float)[:, :, :2]
    front = xy[:, :FRONT_BODIES].mean(axis=1)
    if trace.meta.get('stopped_early'):
        heading = xy[0, 0] - xy[0, -1]
        heading = heading / max(float(np.hypot(*heading)), 1e-12)
        moved = front[-1] - front[0]
        along = float(moved @ heading)
        across = abs(float(moved[0] * heading[1] - moved[1] * heading[0]))
        return 'crossed' if along >= across else 'left sideways'
    late = trace.pose_t >= trace.pose_t[-1] - window
    if float(np.hypot(*(front[late][-1] - front[late][0]))) >= moving:
        return 'slow progress'
    head_path = arc_length_travelled(xy[late, 0])
    return 'jammed at a peg' if head_path < swinging else 'thrashing in place'


def class_figure(examples: Mapping[str, Sequence], path, amplitudes: Trace = None):
    """One picture per class: the body's path among the pegs; a jam's amplitudes over time.

    :param examples: class -> (trace, pegs (k, 3) x, y, r, title).
    :param path: PNG to write.
    :param amplitudes: a jammed compliant trial whose window amplitudes to plot (or None).
    :return: `path`.
    """
    plt = pyplot()
    panels = list(examples)
    extra = 1 if amplitudes is not None else 0
    fig, axes = plt.subplots(1, len(panels) + extra, figsize=(4.2 * (len(panels) + extra), 4.4),
                             squeeze=False)
    for ax, name in zip(axes[0], panels):
        trace, pegs, title = examples[name]
        xy = np.asarray(trace.positions)[:, :, :2]
        for x, y, r in np.asarray(pegs, dtype=float):
            ax.add_patch(plt.Circle((x, y), r, color='0.55'))
        ax.plot(xy[:, 0, 0], xy[:, 0, 1], lw=0.6, color='C0', label='head')
        front = xy[:, :FRONT_BODIES].mean(axis=1)
        ax.plot(front[:, 0], front[:, 1], lw=1.6, color='C3', label='front-half centroid')
        ax.plot(xy[0, :, 0], xy[0, :, 1], 'k-', lw=2.5, alpha=0.5, label='start')
        ax.plot(xy[-1, :, 0], xy[-1, :, 1], 'g-', lw=2.5, alpha=0.8, label='end')
        ax.set_aspect('equal')
        ax.set_title(f'{name}\n{title}', fontsize=8)
        ax.legend(fontsize=6, loc='lower left')
    if amplitudes is not None:
        ax = axes[0][-1]
        for j in range(amplitudes.desired.shape[1]):
            ax.plot(amplitudes.t, amplitudes.desired[:, j], lw=0.8, label=amplitudes.names[j])
        ax.axhline(0.0, color='k', lw=0.5)
        ax.set_xlabel('t [s]')
        ax.set_ylabel('window amplitude sigma_d')
        ax.set_title(f"a jam: window amplitudes\n{amplitudes.meta.get('label', '')}", fontsize=8)
        ax.legend(fontsize=5, ncol=3)
    fig.tight_layout()
    return save_figure(fig, path)


def counts(classes: Mapping[str, str]) -> Dict[str, int]:
    """Trials per class.

    :param classes: trial -> class.
    :return: class -> count (every class, zeros included).
    """
    out = {c: 0 for c in CLASSES}
    for c in classes.values():
        out[c] += 1
    return out
