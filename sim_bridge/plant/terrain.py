"""Static terrain features: the ground plane, vertical cylindrical pegs, boxes and spheres.

Pegs are the peg boards of Figs. 3 and 10; boxes and spheres make rocks (Fig. 6) and rock piles
(Fig. 7). Everything here is static (mass 0): Bullet does not collide static bodies with each
other, so rocks may overlap one another and the ground freely. The engines of
:mod:`sim_bridge.plant.physics` build them.
"""

from dataclasses import dataclass
import math
from typing import Any, Iterable, List, Mapping, Sequence, Tuple, Union

import numpy as np

from .description import rotation_matrix


@dataclass(frozen=True)
class Peg:
    """A vertical static cylinder standing on the ground (the paper's peg board, Fig. 3).

    :param x: centre x [m].
    :param y: centre y [m].
    :param radius: radius [m].
    :param height: height [m].
    """

    x: float
    y: float
    radius: float
    height: float = 0.2

    def __post_init__(self) -> None:
        """Reject impossible pegs."""
        if not all(math.isfinite(v) for v in (self.x, self.y, self.radius, self.height)):
            raise ValueError('peg values must be finite')
        if self.radius <= 0.0 or self.height <= 0.0:
            raise ValueError('peg radius and height must be > 0')


@dataclass(frozen=True)
class Box:
    """A static box, e.g. a rock (Fig. 6) or one stone of a pile.

    :param position: centre (x, y, z) [m].
    :param size: full edge lengths (x, y, z) in the box's own frame [m].
    :param rpy: orientation as roll, pitch, yaw [rad].
    :param friction: lateral friction (multiplied with the robot's).
    """

    position: Tuple[float, float, float]
    size: Tuple[float, float, float]
    rpy: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    friction: float = 1.0

    def __post_init__(self) -> None:
        """Normalise to float tuples and reject impossible boxes."""
        for name in ('position', 'size', 'rpy'):
            value = tuple(float(v) for v in getattr(self, name))
            if len(value) != 3 or not all(math.isfinite(v) for v in value):
                raise ValueError(f'Box.{name} needs 3 finite values')
            object.__setattr__(self, name, value)
        if min(self.size) <= 0.0:
            raise ValueError('Box.size must be > 0')
        if not (math.isfinite(self.friction) and self.friction >= 0.0):
            raise ValueError('Box.friction must be finite and >= 0')

    @property
    def top(self) -> float:
        """Highest point [m] (from the rotated corners)."""
        return float(self.position[2] + np.max(_corners(self.size, self.rpy)[:, 2]))

    def covers(self, x: float, y: float) -> bool:
        """Whether (x, y) lies inside the box's footprint (its rotated corners' hull in xy)."""
        corners = _corners(self.size, self.rpy)[:, :2] + np.asarray(self.position[:2])
        from sim_bridge.metrics import convex_hull, points_in_hull
        return bool(points_in_hull(np.array([[x, y]]), convex_hull(corners))[0])


@dataclass(frozen=True)
class Sphere:
    """A static sphere (a round stone).

    :param position: centre (x, y, z) [m].
    :param radius: radius [m].
    :param friction: lateral friction (multiplied with the robot's).
    """

    position: Tuple[float, float, float]
    radius: float
    friction: float = 1.0

    def __post_init__(self) -> None:
        """Normalise and reject impossible spheres."""
        value = tuple(float(v) for v in self.position)
        if len(value) != 3 or not all(math.isfinite(v) for v in value):
            raise ValueError('Sphere.position needs 3 finite values')
        object.__setattr__(self, 'position', value)
        if not (math.isfinite(self.radius) and self.radius > 0.0):
            raise ValueError('Sphere.radius must be > 0')
        if not (math.isfinite(self.friction) and self.friction >= 0.0):
            raise ValueError('Sphere.friction must be finite and >= 0')

    @property
    def top(self) -> float:
        """Highest point [m]."""
        return self.position[2] + self.radius

    def covers(self, x: float, y: float) -> bool:
        """Whether (x, y) lies over the sphere."""
        return math.hypot(x - self.position[0], y - self.position[1]) <= self.radius


Obstacle = Union[Box, Sphere]


def _corners(size: Sequence[float], rpy: Sequence[float]) -> np.ndarray:
    half = np.asarray(size, dtype=float) / 2.0
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
    rot = np.array(rotation_matrix(rpy))
    return (signs * half) @ rot.T


def support_height(obstacles: Sequence[Obstacle], x: float, y: float) -> float:
    """Height of the highest obstacle top over (x, y), 0 (the ground) if there is none.

    Conservative: a box counts with its highest corner over its whole footprint.

    :param obstacles: boxes and spheres.
    :param x: world x [m].
    :param y: world y [m].
    :return: height [m].
    """
    tops = [o.top for o in obstacles if o.covers(x, y)]
    return max([0.0] + tops)


def obstacles_from_config(items: Iterable[Any]) -> List[Obstacle]:
    """Parse obstacles: mappings ``{type: box, position, size[, rpy, friction]}`` or
    ``{type: sphere, position, radius[, friction]}``.

    :param items: the list from a YAML file.
    :return: the obstacles.
    :raises ValueError: on a malformed entry.
    """
    out: List[Obstacle] = []
    kinds = {'box': (Box, {'position', 'size', 'rpy', 'friction'}),
             'sphere': (Sphere, {'position', 'radius', 'friction'})}
    for i, item in enumerate(items or []):
        try:
            if isinstance(item, (Box, Sphere)):
                out.append(item)
                continue
            if not isinstance(item, Mapping):
                raise ValueError('must be a mapping')
            kw = dict(item)
            kind = kw.pop('type', None)
            if kind not in kinds:
                raise ValueError(f"type must be 'box' or 'sphere', got {kind!r}")
            cls, allowed = kinds[kind]
            unknown = set(kw) - allowed
            if unknown:
                raise ValueError(f'unknown keys {sorted(unknown)}')
            out.append(cls(**kw))
        except (TypeError, ValueError) as exc:
            raise ValueError(f'obstacle {i}: {exc}') from exc
    return out


def pegs_from_config(items: Iterable[Any]) -> List[Peg]:
    """Parse pegs from plain data: mappings ``{x, y, radius[, height]}`` or ``[x, y, r]``.

    :param items: the list from a YAML file.
    :return: the pegs.
    :raises ValueError: on a malformed entry.
    """
    pegs = []
    for i, item in enumerate(items or []):
        try:
            if isinstance(item, Mapping):
                unknown = set(item) - {'x', 'y', 'radius', 'height'}
                if unknown:
                    raise ValueError(f'unknown keys {sorted(unknown)}')
                pegs.append(Peg(**{k: float(v) for k, v in item.items()}))
            elif isinstance(item, Peg):
                pegs.append(item)
            else:
                pegs.append(Peg(*(float(v) for v in item)))
        except (TypeError, ValueError) as exc:
            raise ValueError(f'peg {i}: {exc}') from exc
    return pegs
