"""Static terrain features. For now: the ground plane and vertical cylindrical pegs."""

from dataclasses import dataclass
import math
from typing import Any, Iterable, List, Mapping, Sequence

import pybullet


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
            else:
                pegs.append(Peg(*(float(v) for v in item)))
        except (TypeError, ValueError) as exc:
            raise ValueError(f'peg {i}: {exc}') from exc
    return pegs


def build_ground(client, friction: float = 1.0) -> int:
    """Create an infinite ground plane at z = 0.

    :param client: a ``BulletClient``.
    :param friction: its lateral friction (multiplied with the other body's).
    :return: the body unique id.
    """
    shape = client.createCollisionShape(pybullet.GEOM_PLANE)
    ground = client.createMultiBody(0.0, shape)
    client.changeDynamics(ground, -1, lateralFriction=friction, restitution=0.0)
    return ground


def build_pegs(client, pegs: Sequence[Peg], friction: float = 1.0) -> List[int]:
    """Create static pegs.

    :param client: a ``BulletClient``.
    :param pegs: the pegs.
    :param friction: their lateral friction (multiplied with the snake's).
    :return: body unique ids, one per peg.
    """
    ids = []
    for peg in pegs:
        shape = client.createCollisionShape(pybullet.GEOM_CYLINDER, radius=peg.radius,
                                            height=peg.height)
        body = client.createMultiBody(0.0, shape, -1, [peg.x, peg.y, peg.height / 2])
        client.changeDynamics(body, -1, lateralFriction=friction, restitution=0.0)
        ids.append(body)
    return ids
