"""Experiments of the paper as seeded YAML scenarios: robot, start pose, terrain, pushes, faults.

``load_scenario(path_or_mapping, seed=None) -> Scenario``; ``Scenario.make_simulator()`` builds
a :class:`SnakeSimulator` or :class:`HexapodSimulator`. Files live in ``config/scenarios/``.
Every random draw comes from the seed (the file's ``seed``, or the ``seed`` argument, which wins):
terrain item ``i`` draws from ``numpy.random.default_rng([seed, i])``, so editing one item does
not move the others, and the simulator's sensor noise is seeded with ``seed`` too.

Schema (all keys optional except ``robot``; lengths in m, angles in rad, times in s)::

  name: fig3b_random_pegs            # default: the file name
  description: text
  robot: snake                       # snake | hexapod
  seed: 0
  duration: 120.0                    # simulated seconds (0: forever)
  stop_when_out_of_pegs: false       # Fig. 10 rule, used by the bridge
  physics_rate: 1000.0               # and gravity, solver_iterations, peg_friction
  engine: pybullet                   # pybullet | mujoco (sim_bridge.plant.physics)
  sea: {stiffness: 8.0, ...}         # SEAParams fields
  snake: {friction: 0.2, ...}        # SnakeParams fields (robot: snake)
  hexapod: {body_mass: 2.4, ...}     # HexapodParams fields (robot: hexapod)
  start:
    # the joint angles, one of:
    joint_positions: [...]           # head first / leg-major
    serpenoid: {amplitude: 1.0, spatial_frequency: 1.5, phase: 0.0, offset: 0.0,
                joints: odd}         # theta = offset + A sin(eta s - phase), s of those joints
    controller_config: ../controllers/fig9_hexapod.yaml   # its nominal shape (relative path)
    position: [0.0, 0.0]             # snake: mass-weighted centroid; hexapod: body centre
    heading: 0.0                     # snake: principal axis, head-ward; hexapod: body yaw
    z: 0.1                           # optional; default: resting on whatever is underneath
    fixed_base: false                # snake only: weld the head module to the world
  terrain:                           # a list of items
    - {type: pegs, pegs: [[x, y, r], {x: 0, y: 0, radius: 0.02, height: 0.2}]}
    - {type: peg_grid, origin: [x0, y0], spacing: [dx, dy], counts: [nx, ny],
       radius: 0.02, height: 0.2, stagger: 0.0}         # odd rows shifted by stagger * dx
    - {type: random_pegs, region: [xmin, ymin, xmax, ymax], density: 8.0,   # pegs / m^2
       radius: 0.02, height: 0.2, min_gap: 0.07,        # free gap between peg surfaces
       keep_out: [[x, y, r], ...]}                      # circles without pegs
    - {type: rock_pile, center: [x, y], radius: 0.6, height: 0.15, count: 40,
       size: [0.04, 0.12], shapes: [box, sphere], friction: 1.0}
    - {type: box, position: [x, y, z], size: [lx, ly, lz], rpy: [0, 0, 0], friction: 1.0}
    - {type: sphere, position: [x, y, z], radius: 0.05, friction: 1.0}
    - {type: platform, center: [x, y], size: [lx, ly], thickness: 0.2, initial_height: 0.0,
       height: 0.05, start: 2.0, end: 3.0}              # hexapod only: Fig. 9
  start_clearance: 0.01              # remove pegs closer than this to the start body
  pushes: [{links: [3, 4, 5], start: 1.0, end: 3.5, force: 4.0, mode: flatten, ...}]
  stalls: [{joint: joint_05, start: 1.0, end: 2.0}]     # name or index
  faults: {drop_probability: 0.0, delay_ticks: 0, restart_at: 0.0}   # the bridge's
"""

from dataclasses import dataclass, field, replace
import math
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from shape_compliance.params.configuration import DEFAULTS
from shape_compliance.control.families import nominal_joint_positions
from shape_compliance.params.files import read_parameter_file
from shape_compliance.ros_common.resources import config_dir, ResourceNotFoundError
import yaml

from ..faults import BridgeFaults, bridge_faults_from_config, stalls_from_config
from .hexapod import (HEXAPOD_SEA, HexapodConfig, HexapodParams, HexapodSimulator,
                      joint_names as hex_names, Platform)
from ..metrics import convex_hull
from .sea import SEAParams
from .simulator import pushes_from_config, SimConfig, SnakeSimulator
from .snake import (centred_base_pose, joint_names as snake_names, planar_body_positions,
                    SnakeParams)
from .terrain import Box, Obstacle, Peg, pegs_from_config, Sphere, support_height

ROBOTS = ('snake', 'hexapod')
TOP_KEYS = {'name', 'description', 'robot', 'seed', 'duration', 'stop_when_out_of_pegs',
            'physics_rate', 'gravity', 'solver_iterations', 'peg_friction', 'engine', 'sea',
            'snake', 'hexapod', 'start', 'terrain', 'start_clearance', 'pushes', 'stalls',
            'faults'}
START_KEYS = {'joint_positions', 'serpenoid', 'controller_config', 'position', 'heading', 'z',
              'fixed_base'}
TerrainItem = Union[Peg, Box, Sphere, Platform]


@dataclass
class Scenario:
    """A loaded scenario.

    :param name: its name.
    :param robot: 'snake' or 'hexapod'.
    :param config: the simulator configuration (:class:`SimConfig` or :class:`HexapodConfig`).
    :param terrain: every terrain object: pegs, boxes, spheres and the platform.
    :param duration: simulated seconds (0: forever).
    :param seed: the seed everything was drawn with.
    :param faults: the bridge's faults.
    :param stop_when_out_of_pegs: end the run when the front half leaves the pegs' hull.
    :param description: free text.
    :param source: the file it came from, if any.
    """

    name: str
    robot: str
    config: Union[SimConfig, HexapodConfig]
    terrain: List[TerrainItem] = field(default_factory=list)
    duration: float = 0.0
    seed: int = 0
    faults: BridgeFaults = field(default_factory=BridgeFaults)
    stop_when_out_of_pegs: bool = False
    description: str = ''
    source: Optional[Path] = None

    @property
    def pegs(self) -> Tuple[Peg, ...]:
        """The pegs."""
        return tuple(self.config.pegs)

    def peg_hull(self) -> np.ndarray:
        """Convex hull of the peg centres (k, 2), counter-clockwise; empty without pegs."""
        return convex_hull([(p.x, p.y) for p in self.pegs]) if self.pegs else np.zeros((0, 2))

    def make_simulator(self, **overrides: Any) -> Union[SnakeSimulator, HexapodSimulator]:
        """Build the simulator (call ``close()`` or use it as a context manager).

        :param overrides: fields of the configuration to replace (e.g. ``gui=True``).
        :return: a :class:`SnakeSimulator` or :class:`HexapodSimulator`.
        """
        cfg = replace(self.config, **overrides) if overrides else self.config
        if self.robot == 'hexapod':
            return HexapodSimulator(cfg)
        return SnakeSimulator(cfg)


# --------------------------------------------------------------------------------- terrain
def random_peg_array(rng: np.random.Generator, region: Sequence[float], density: float,
                     radius: float, min_gap: float,
                     keep_out: Optional[Sequence[Sequence[float]]] = None,
                     height: float = 0.2, max_tries: int = 200) -> List[Peg]:
    """Fig. 3(b): pegs at random, with a free gap of at least ``min_gap`` between any two.

    Random sequential placement: candidates are uniform in ``region``; one is kept unless it is
    within ``2 radius + min_gap`` (centre to centre) of a kept peg or its surface is inside a
    keep-out circle. Stops at ``round(density * area)`` pegs, or earlier when
    ``max_tries`` candidates in a row were rejected (the gap rule leaves no room).

    :param rng: the generator (e.g. ``numpy.random.default_rng(seed)``).
    :param region: (xmin, ymin, xmax, ymax) of the peg centres [m].
    :param density: pegs per m².
    :param radius: peg radius [m].
    :param min_gap: smallest free gap between two pegs' surfaces [m]; make it at least the
        snake's diameter plus a margin, so the snake fits between any two.
    :param keep_out: circles (x, y, r) [m] that no peg may touch, e.g. around the start pose.
    :param height: peg height [m].
    :param max_tries: consecutive rejections before giving up.
    :return: the pegs, in placement order.
    """
    x0, y0, x1, y1 = (float(v) for v in region)
    if not (x1 > x0 and y1 > y0):
        raise ValueError('region needs xmin < xmax and ymin < ymax')
    if not (density >= 0.0 and radius > 0.0 and min_gap >= 0.0):
        raise ValueError('need density >= 0, radius > 0, min_gap >= 0')
    target = int(round(density * (x1 - x0) * (y1 - y0)))
    circles = np.asarray(keep_out if keep_out is not None else [], dtype=float).reshape(-1, 3)
    spacing = 2.0 * radius + min_gap
    centres = np.zeros((0, 2))
    fails = 0
    while len(centres) < target and fails < max_tries:
        c = np.array([rng.uniform(x0, x1), rng.uniform(y0, y1)])
        far = len(centres) == 0 or np.min(np.linalg.norm(centres - c, axis=1)) >= spacing
        free = len(circles) == 0 or np.all(
            np.linalg.norm(circles[:, :2] - c, axis=1) >= circles[:, 2] + radius)
        if far and free:
            centres = np.vstack([centres, c])
            fails = 0
        else:
            fails += 1
    return [Peg(float(x), float(y), float(radius), float(height)) for x, y in centres]


def peg_grid(origin: Sequence[float], spacing: Union[float, Sequence[float]],
             counts: Sequence[int], radius: float, height: float = 0.2,
             stagger: float = 0.0) -> List[Peg]:
    """Fig. 3(a): a regular array, rows along x; odd rows shifted by ``stagger * dx``.

    :param origin: first peg (x, y) [m].
    :param spacing: dx, dy [m] (one number: both).
    :param counts: pegs per row, rows.
    :param radius: peg radius [m].
    :param height: peg height [m].
    :param stagger: shift of odd rows as a fraction of dx (0.5: a staggered array).
    :return: the pegs.
    """
    dx, dy = (float(spacing), float(spacing)) if np.isscalar(spacing) else \
        (float(spacing[0]), float(spacing[1]))
    nx, ny = int(counts[0]), int(counts[1])
    if nx < 1 or ny < 1:
        raise ValueError('peg_grid counts must be >= 1')
    return [Peg(float(origin[0]) + (i + (stagger if j % 2 else 0.0)) * dx,
                float(origin[1]) + j * dy, float(radius), float(height))
            for j in range(ny) for i in range(nx)]


def rock_pile(rng: np.random.Generator, center: Sequence[float], radius: float, height: float,
              count: int, size: Sequence[float] = (0.04, 0.12),
              shapes: Sequence[str] = ('box', 'sphere'), friction: float = 1.0
              ) -> List[Obstacle]:
    """Fig. 7: a heap of static stones, boxes and spheres at random under a mound profile.

    Stone k sits at a random point of the disc, sized uniformly in ``size``, randomly turned,
    its top on the mound ``height (1 - (r / radius)^2)`` plus half its size, so that the
    stones overlap (static bodies may) into an uneven surface.

    :param rng: the generator.
    :param center: (x, y) of the pile [m].
    :param radius: footprint radius [m].
    :param height: peak height of the mound [m].
    :param count: number of stones.
    :param size: (smallest, largest) stone edge / diameter [m].
    :param shapes: which shapes to draw from ('box', 'sphere').
    :param friction: stone friction.
    :return: the stones.
    """
    if not (radius > 0.0 and height >= 0.0 and count >= 0 and 0.0 < size[0] <= size[1]):
        raise ValueError('rock_pile needs radius > 0, height >= 0, count >= 0, '
                         '0 < size[0] <= size[1]')
    shapes = list(shapes)
    if not shapes or set(shapes) - {'box', 'sphere'}:
        raise ValueError("rock_pile shapes must be from 'box', 'sphere'")
    out: List[Obstacle] = []
    for _ in range(int(count)):
        r = radius * math.sqrt(rng.uniform())
        a = rng.uniform(0.0, 2.0 * math.pi)
        x, y = center[0] + r * math.cos(a), center[1] + r * math.sin(a)
        mound = height * (1.0 - (r / radius) ** 2)
        kind = shapes[int(rng.integers(len(shapes)))]
        if kind == 'box':
            dims = rng.uniform(size[0], size[1], 3)
            rpy = rng.uniform(-math.pi, math.pi, 3)
            out.append(Box((x, y, mound), tuple(dims), tuple(rpy), friction))
        else:
            d = rng.uniform(size[0], size[1])
            out.append(Sphere((x, y, mound), d / 2.0, friction))
    return out


def _terrain_item(item: Mapping[str, Any], rng: np.random.Generator) -> List[TerrainItem]:
    kw = dict(item)
    kind = kw.pop('type', None)
    allowed = {
        'pegs': {'pegs'},
        'peg_grid': {'origin', 'spacing', 'counts', 'radius', 'height', 'stagger'},
        'random_pegs': {'region', 'density', 'radius', 'min_gap', 'keep_out', 'height'},
        'rock_pile': {'center', 'radius', 'height', 'count', 'size', 'shapes', 'friction'},
        'box': {'position', 'size', 'rpy', 'friction'},
        'sphere': {'position', 'radius', 'friction'},
        'platform': {'center', 'size', 'thickness', 'initial_height', 'height', 'start',
                     'end', 'friction'},
    }
    if kind not in allowed:
        raise ValueError(f'type must be one of {sorted(allowed)}, got {kind!r}')
    unknown = set(kw) - allowed[kind]
    if unknown:
        raise ValueError(f'unknown keys {sorted(unknown)} for {kind}')
    if kind == 'pegs':
        return list(pegs_from_config(kw.get('pegs') or []))
    if kind == 'peg_grid':
        return list(peg_grid(**kw))
    if kind == 'random_pegs':
        return list(random_peg_array(rng, **kw))
    if kind == 'rock_pile':
        return list(rock_pile(rng, **kw))
    if kind == 'box':
        return [Box(**kw)]
    if kind == 'sphere':
        return [Sphere(**kw)]
    return [Platform(**kw)]


# --------------------------------------------------------------------------------- start pose
def serpenoid_joint_positions(n_joints: int, amplitude: float, spatial_frequency: float,
                              phase: float = 0.0, offset: float = 0.0,
                              joints: str = 'odd') -> np.ndarray:
    """theta = offset + A sin(eta s - phase) on the chosen joints, 0 elsewhere.

    ``s`` follows the package's convention (:func:`shape_compliance.shapes.base.
    body_arc_length`): 0 at the head joint, 2 pi at the tail joint of the whole chain, the
    chosen joints at their own s.

    :param n_joints: joints in the chain.
    :param amplitude: A [rad].
    :param spatial_frequency: eta.
    :param phase: omega t [rad].
    :param offset: kappa [rad].
    :param joints: 'odd' (joint 1, 3, ...: the yaw joints, index 0, 2, ...), 'even' or 'all'.
    :return: joint angles (n_joints,) [rad].
    """
    s = np.linspace(0.0, 2.0 * math.pi, n_joints)
    sel = {'odd': slice(0, None, 2), 'even': slice(1, None, 2), 'all': slice(None)}
    if joints not in sel:
        raise ValueError("joints must be 'odd', 'even' or 'all'")
    q = np.zeros(n_joints)
    q[sel[joints]] = offset + amplitude * np.sin(spatial_frequency * s[sel[joints]] - phase)
    return q


def controller_nominal(path: Union[str, Path]) -> np.ndarray:
    """theta_0 = h(sigma_0) of a controller configuration file.

    Read from the shape function the file describes (:mod:`shape_compliance.control.families`), the
    controller's own nominal command before its first tick; keys that are not the
    controller's (``rate``) are ignored.
    """
    params = read_parameter_file(path)
    return nominal_joint_positions({k: v for k, v in params.items() if k in DEFAULTS})


def _start_joints(start: Mapping[str, Any], n: int, base_dir: Optional[Path]) -> np.ndarray:
    given = [k for k in ('joint_positions', 'serpenoid', 'controller_config') if k in start]
    if len(given) > 1:
        raise ValueError(f'start: give one of joint_positions, serpenoid, controller_config, '
                         f'not {given}')
    if not given:
        return np.zeros(n)
    if given[0] == 'joint_positions':
        q = np.asarray(start['joint_positions'], dtype=float).reshape(-1)
    elif given[0] == 'serpenoid':
        sp = dict(start['serpenoid'])
        unknown = set(sp) - {'amplitude', 'spatial_frequency', 'phase', 'offset', 'joints'}
        if unknown:
            raise ValueError(f'start.serpenoid: unknown keys {sorted(unknown)}')
        q = serpenoid_joint_positions(n, float(sp.get('amplitude', 1.0)),
                                      float(sp.get('spatial_frequency', 1.5)),
                                      float(sp.get('phase', 0.0)), float(sp.get('offset', 0.0)),
                                      str(sp.get('joints', 'odd')))
    else:
        path = Path(start['controller_config'])
        if not path.is_absolute() and base_dir is not None:
            path = base_dir / path
        q = controller_nominal(path)
    if q.shape != (n,) or not np.all(np.isfinite(q)):
        raise ValueError(f'start: needs {n} finite joint positions, got {q.size}')
    return q


def _clear_start(pegs: List[Peg], body_xy: np.ndarray, body_radius: float,
                 clearance: float) -> List[Peg]:
    if not pegs or len(body_xy) == 0:
        return pegs
    keep = []
    for p in pegs:
        d = np.min(np.hypot(body_xy[:, 0] - p.x, body_xy[:, 1] - p.y))
        if d >= p.radius + body_radius + clearance:
            keep.append(p)
    return keep


# --------------------------------------------------------------------------------- loading
def load_scenario(path_or_mapping: Union[str, Path, Mapping[str, Any]],
                  seed: Optional[int] = None) -> Scenario:
    """Load a scenario from a YAML file, a scenario name, or a mapping.

    :param path_or_mapping: a path; a bare name (``'fig3b_random_pegs'``) looked up in the
        package's ``config/scenarios/``; or the parsed mapping itself.
    :param seed: overrides the file's ``seed`` (``None``: the file's, else 0).
    :return: the scenario.
    :raises ValueError: naming what is wrong; FileNotFoundError for a missing file.
    """
    source = None
    if isinstance(path_or_mapping, Mapping):
        data = dict(path_or_mapping)
        base_dir = None
    else:
        source = resolve_scenario_path(path_or_mapping)
        with open(source, encoding='utf-8') as handle:
            data = yaml.safe_load(handle) or {}
        if not isinstance(data, Mapping):
            raise ValueError(f'{source}: a scenario must be a mapping')
        base_dir = source.parent
    try:
        return _build(dict(data), seed, source, base_dir)
    except (TypeError, ValueError, KeyError) as exc:
        where = f'{source}: ' if source is not None else ''
        raise ValueError(f'{where}{exc}') from exc


def resolve_scenario_path(path: Union[str, Path]) -> Path:
    """A scenario file: the path itself, else ``<name>.yaml`` in the package's scenarios.

    :param path: a path or a bare name.
    :return: an existing path.
    :raises FileNotFoundError: when neither exists.
    """
    p = Path(path)
    if p.is_file():
        return p
    for d in _scenario_dirs():
        for candidate in (d / p.name, d / f'{p.name}.yaml'):
            if candidate.is_file() and len(p.parts) == 1:
                return candidate
    raise FileNotFoundError(f'scenario {str(path)!r} not found')


def _scenario_dirs() -> List[Path]:
    try:
        return [config_dir() / 'scenarios']
    except ResourceNotFoundError:
        return []


def _build(data: Dict[str, Any], seed: Optional[int], source: Optional[Path],
           base_dir: Optional[Path]) -> Scenario:
    unknown = set(data) - TOP_KEYS
    if unknown:
        raise ValueError(f'unknown keys {sorted(unknown)}')
    robot = data.get('robot')
    if robot not in ROBOTS:
        raise ValueError(f'robot must be one of {ROBOTS}, got {robot!r}')
    seed = int(data.get('seed', 0) if seed is None else seed)
    if seed < 0:
        raise ValueError('seed must be >= 0')
    name = str(data.get('name') or (source.stem if source is not None else 'scenario'))
    duration = float(data.get('duration', 0.0))
    if not (math.isfinite(duration) and duration >= 0.0):
        raise ValueError('duration must be >= 0')
    start = dict(data.get('start') or {})
    unknown = set(start) - START_KEYS
    if unknown:
        raise ValueError(f'start: unknown keys {sorted(unknown)}')
    terrain: List[TerrainItem] = []
    for i, item in enumerate(data.get('terrain') or []):
        if not isinstance(item, Mapping):
            raise ValueError(f'terrain {i}: must be a mapping')
        try:
            terrain += _terrain_item(item, np.random.default_rng([seed, i]))
        except (TypeError, ValueError) as exc:
            raise ValueError(f'terrain {i} ({item.get("type")}): {exc}') from exc
    pegs = [t for t in terrain if isinstance(t, Peg)]
    obstacles = [t for t in terrain if isinstance(t, (Box, Sphere))]
    platforms = [t for t in terrain if isinstance(t, Platform)]
    sea = replace(HEXAPOD_SEA if robot == 'hexapod' else SEAParams(), **(data.get('sea') or {}))
    common = {k: data[k] for k in ('physics_rate', 'gravity', 'solver_iterations',
                                   'peg_friction', 'engine') if k in data}
    common['pushes'] = pushes_from_config(data.get('pushes') or [])
    clearance = float(data.get('start_clearance', 0.01))
    position = [float(v) for v in start.get('position', (0.0, 0.0))]
    if len(position) != 2:
        raise ValueError('start.position needs [x, y]')
    heading = float(start.get('heading', 0.0))
    if robot == 'snake':
        if platforms:
            raise ValueError('a platform is for the hexapod')
        if 'hexapod' in data:
            raise ValueError("'hexapod' parameters for robot: snake")
        snake = replace(SnakeParams(), **(data.get('snake') or {}))
        q0 = _start_joints(start, snake.n_joints, base_dir)
        head_xy, yaw = centred_base_pose(snake, q0, position, heading)
        body_xy = planar_body_positions(snake, q0, head_xy, yaw)
        pegs = _clear_start(pegs, body_xy, snake.module_radius, clearance)
        terrain = [t for t in terrain if not isinstance(t, Peg)] + pegs
        if 'z' in start:
            z = float(start['z'])
        else:
            support = max(support_height(obstacles, x, y) for x, y in body_xy)
            z = support + snake.module_radius + 5e-4
        config: Union[SimConfig, HexapodConfig] = SimConfig(
            sea=sea, snake=snake, pegs=pegs, obstacles=obstacles,
            stalls=stalls_from_config(data.get('stalls') or [], snake_names(snake.n_joints)),
            initial_joint_positions=tuple(q0), base_position=(head_xy[0], head_xy[1], z),
            base_yaw=yaw, fixed_base=bool(start.get('fixed_base', False)), seed=seed,
            **common)
    else:
        if 'snake' in data:
            raise ValueError("'snake' parameters for robot: hexapod")
        if 'fixed_base' in start:
            raise ValueError('start.fixed_base is for the snake')
        if len(platforms) > 1:
            raise ValueError('at most one platform')
        hexapod = replace(HexapodParams(), **(data.get('hexapod') or {}))
        q0 = _start_joints(start, hexapod.n_joints, base_dir)
        base = tuple(position) + ((float(start['z']),) if 'z' in start else ())
        config = HexapodConfig(
            sea=sea, hexapod=hexapod, platform=platforms[0] if platforms else None,
            pegs=pegs, obstacles=obstacles,
            stalls=stalls_from_config(data.get('stalls') or [], hex_names()),
            initial_joint_positions=tuple(q0), base_position=base, base_yaw=heading,
            seed=seed, **common)
    return Scenario(name=name, robot=robot, config=config, terrain=terrain, duration=duration,
                    seed=seed, faults=bridge_faults_from_config(data.get('faults')),
                    stop_when_out_of_pegs=bool(data.get('stop_when_out_of_pegs', False)),
                    description=str(data.get('description', '')), source=source)


def list_scenarios() -> List[Path]:
    """The scenario files shipped with the package (source tree first)."""
    for d in _scenario_dirs():
        files = sorted(d.glob('*.yaml'))
        if files:
            return files
    return []
