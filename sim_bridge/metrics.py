"""Ground-truth metrics of the peg experiments (Section VI, Fig. 10). Pure numpy.

* the trial ends when the front half of the snake (head to middle) has left the convex hull
  of the pegs: :func:`convex_hull`, :func:`front_half_outside`;
* the distance travelled is the integral of arc length of the head's path:
  :func:`arc_length_travelled`;
* the score is cycles per metre, cycles being how often the nominal wave passed from head to
  tail: :func:`wave_cycles`, :func:`cycles_per_metre`.
"""

from fractions import Fraction
import math
from typing import Iterable, List, Optional, Sequence, Tuple

import numpy as np


def _cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> Fraction:
    # Exact: in floating point, nearly collinear (or tiny) coordinates can round the
    # orientation to zero and drop a true hull vertex.
    ox, oy, ax, ay, bx, by = (Fraction(float(v)) for v in (o[0], o[1], a[0], a[1], b[0], b[1]))
    return (ax - ox) * (by - oy) - (ay - oy) * (bx - ox)


def convex_hull(points2d: Iterable[Sequence[float]]) -> np.ndarray:
    """Convex hull of points in the plane (Andrew's monotone chain).

    :param points2d: array-like (n, 2) (extra columns are ignored).
    :return: hull vertices (k, 2), counter-clockwise, no repeated first vertex and no
        collinear vertices; fewer than 3 rows when all points are collinear.
    """
    pts = np.asarray(points2d, dtype=float).reshape(-1, np.shape(points2d)[-1])[:, :2]
    if pts.size == 0:
        return np.zeros((0, 2))
    if not np.all(np.isfinite(pts)):
        raise ValueError('points must be finite')
    pts = np.unique(pts, axis=0)  # sorted by x, then y
    if len(pts) <= 2:
        return pts
    lower: list = []
    for p in pts:
        while len(lower) >= 2 and _cross(lower[-2], lower[-1], p) <= 0.0:
            lower.pop()
        lower.append(p)
    upper: list = []
    for p in pts[::-1]:
        while len(upper) >= 2 and _cross(upper[-2], upper[-1], p) <= 0.0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def points_in_hull(points: np.ndarray, hull: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Which points lie inside a convex polygon or on its boundary.

    :param points: array (n, >=2); only x and y are used.
    :param hull: counter-clockwise vertices from :func:`convex_hull`; with fewer than three
        (collinear input) a point must lie on that segment or point.
    :param tol: distance tolerance [m].
    :return: booleans (n,).
    """
    p = np.asarray(points, dtype=float).reshape(-1, np.shape(points)[-1])[:, :2]
    h = np.asarray(hull, dtype=float).reshape(-1, 2)
    if len(h) == 0:
        return np.zeros(len(p), dtype=bool)
    if len(h) < 3:
        a, b = h[0], h[-1]
        ab = b - a
        denom = float(ab @ ab)
        # Any non-zero length will do: a shorter segment than tol is within tol anyway.
        t = np.zeros(len(p)) if denom == 0.0 else np.clip((p - a) @ ab / denom, 0.0, 1.0)
        foot = a + t[:, None] * ab
        return np.linalg.norm(p - foot, axis=1) <= tol
    edges = np.roll(h, -1, axis=0) - h
    rel = p[:, None, :] - h[None, :, :]
    cross = edges[None, :, 0] * rel[:, :, 1] - edges[None, :, 1] * rel[:, :, 0]
    # cross / |edge| is the signed distance to each edge's line, positive inside. hypot, not
    # norm: the square of a 1e-200 m edge underflows to 0.
    length = np.hypot(edges[:, 0], edges[:, 1])
    proper = length > 0.0
    dist = cross[:, proper] / length[None, proper]
    return np.all(dist >= -tol, axis=1)


#: Modules 1-9: the front half of the 18-module snake (body indices 0-8, the tail cap left out).
FRONT_BODIES = 9


def front_half_outside(link_positions: np.ndarray, hull: np.ndarray,
                       front_bodies: int = FRONT_BODIES) -> bool:
    """Fig. 10's stopping rule: the robot's front half has left the pegs' hull.

    The front half has left when its centroid (of modules 1-9) lies outside, not when every
    one of its modules does: in free space beyond the pegs the front half has no propulsion
    (isotropic friction) and the head sweeps in and out of the hull while the rear, still in
    the pegs, pushes slowly; "every module outside" ends most trials on a stall at the exit
    edge and so measures the exit, not the traversal (docs/results/README.md, Fig. 10).

    :param link_positions: body positions (n, >=2), head first (e.g.
        ``SnakeSimulator.link_positions()``).
    :param hull: the pegs' convex hull (:func:`convex_hull` of the peg centres).
    :param front_bodies: how many bodies, from the head, make the front half.
    :return: True when the centroid of the front half is outside the hull.
    """
    centroid = np.asarray(link_positions, dtype=float)[:front_bodies, :2].mean(axis=0)
    return not bool(points_in_hull(centroid[None, :], hull)[0])


class PegCrossing:
    """A peg run as it happens: the head's path and when the front half left the pegs.

    Feed it the body positions every few ticks (:meth:`update`). With fewer than three pegs,
    or collinear ones, there is no hull and the rule never fires.

    :param peg_xy: peg centres (n, >=2) [m].
    :param front_bodies: how many bodies, from the head, make the front half.
    """

    def __init__(self, peg_xy: Iterable[Sequence[float]],
                 front_bodies: int = FRONT_BODIES) -> None:
        pts = [tuple(p) for p in peg_xy]
        hull = convex_hull(pts) if pts else np.zeros((0, 2))
        self.hull: Optional[np.ndarray] = hull if len(hull) >= 3 else None
        self.front_bodies = int(front_bodies)
        self.head_path = 0.0
        self.left_at: Optional[float] = None
        self._head_prev: Optional[Tuple[float, float]] = None
        # The hull's proper edges as floats, for a test of one point in plain Python: in a
        # lockstep tick the dozen small numpy calls of points_in_hull cost more than the
        # arithmetic (the same operations in the same order, so the same verdicts).
        self._edges: List[Tuple[float, float, float, float, float]] = []
        if self.hull is not None:
            edges = np.roll(self.hull, -1, axis=0) - self.hull
            length = np.hypot(edges[:, 0], edges[:, 1])
            self._edges = [(float(h[0]), float(h[1]), float(e[0]), float(e[1]), float(n))
                           for h, e, n in zip(self.hull, edges, length) if n > 0.0]

    @property
    def has_pegs(self) -> bool:
        """Whether there is a hull to leave."""
        return self.hull is not None

    def update(self, t: float, link_positions: np.ndarray) -> bool:
        """Take the body positions at sim time ``t``.

        :param t: sim time [s].
        :param link_positions: body positions (n, >=2), head first.
        :return: True the one time the front half is found outside the hull.
        """
        head = (float(link_positions[0, 0]), float(link_positions[0, 1]))
        if self._head_prev is not None:
            self.head_path += math.hypot(head[0] - self._head_prev[0],
                                         head[1] - self._head_prev[1])
        self._head_prev = head
        if self.hull is None or self.left_at is not None:
            return False
        cx, cy = np.asarray(link_positions, dtype=float)[:self.front_bodies, :2].mean(
            axis=0).tolist()
        if not self._inside(cx, cy):
            self.left_at = t
            return True
        return False

    def _inside(self, x: float, y: float, tol: float = 1e-9) -> bool:
        # points_in_hull for one point: cross / |edge| is the signed distance to the edge.
        for hx, hy, ex, ey, length in self._edges:
            if (ex * (y - hy) - ey * (x - hx)) / length < -tol:
                return False
        return True

    def restart(self) -> None:
        """The robot was put back: the path goes on from its new head position."""
        self._head_prev = None


def arc_length_travelled(head_positions: np.ndarray) -> float:
    """Length of a sampled path: the sum of the distances between consecutive samples.

    :param head_positions: array (n, d) of positions in time order [m] (pass ``[:, :2]`` for
        the length in the ground plane).
    :return: the path length [m]; 0 for fewer than two samples.
    """
    pos = np.asarray(head_positions, dtype=float)
    if pos.ndim != 2 or len(pos) < 2:
        return 0.0
    return float(np.sum(np.linalg.norm(np.diff(pos, axis=0), axis=1)))


def wave_cycles(temporal_frequency: float, duration: float) -> float:
    """How many times the nominal wave passed from head to tail: omega t / (2 pi).

    :param temporal_frequency: omega [rad/s].
    :param duration: trial length [s].
    :return: cycles.
    """
    return abs(float(temporal_frequency)) * float(duration) / (2.0 * math.pi)


def cycles_per_metre(cycles: float, distance: float) -> float:
    """Fig. 10's metric: cycles per metre of arc length travelled (lower is better).

    :param cycles: wave cycles of the trial.
    :param distance: arc length travelled [m].
    :return: cycles / distance; ``inf`` when the robot did not move.
    """
    return float(cycles) / distance if distance > 0.0 else math.inf
