"""The plant a bridge run simulates, from the bridge's flat parameters. No ROS here.

One function, :func:`plant_from_parameters`, for the bridge node and for the experiments'
fast mode, so that a run spec's ``bridge`` parameters give the same robot in both: the
simulator configuration (:class:`sim_bridge.plant.simulator.SimConfig` for the snake,
:class:`sim_bridge.plant.hexapod.HexapodConfig` for a hexapod scenario), the bridge's faults, the
duration and the peg stopping rule.

Parameters are the node's (:data:`BRIDGE_SCHEMA`), flat (``sea.stiffness``) or nested
(``{'sea': {'stiffness': 7.0}}``, as in a parameter file); a missing one takes its default, an
unknown one is an error. Without ``scenario`` the snake is described by the parameters;
with one, ``initial_joint_positions``, ``base_pose``, ``pushes`` and ``pegs`` are not used
(:attr:`BridgePlant.ignored` names those that were given) and ``sea.*``, ``snake.*``,
``physics_rate``, ``gravity``, ``solver_iterations``, ``peg_friction``, ``engine``, ``gui``
and ``fault.*`` override the scenario where they differ from their defaults.
"""

from dataclasses import dataclass, replace
import functools
import math
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

from shape_compliance.params.schema import flat_parameters, ParameterSchema
import yaml

from .plant.description import RobotDescription, Ros2Control
from .faults import BridgeFaults, Stall
from .plant.hexapod import (HexapodConfig, hexapod_description,
                            joint_names as hexapod_joint_names)
from .plant.scenarios import load_scenario, Scenario
from .plant.simulator import config_from_dict, SimConfig
from .plant.snake import joint_names as snake_joint_names, snake_description, SnakeParams

#: The bridge node's parameter schema (generate_parameter_library's YAML form).
BRIDGE_SCHEMA = Path(__file__).with_name('bridge_parameters.yaml')

#: ``sea.control_strategy``'s default: whatever the robot's modules run.
ROBOT_DEFAULT = ''

#: Parameters a scenario replaces (given with one, they are ignored).
SCENARIO_REPLACES = ('initial_joint_positions', 'base_pose', 'pushes', 'pegs')

#: Parameters that override a scenario where they differ from their defaults.
SCENARIO_OVERRIDES = ('physics_rate', 'gravity', 'solver_iterations', 'peg_friction',
                      'engine')

#: The ``fault.*`` parameters that are :class:`BridgeFaults` fields (the others make a stall).
BRIDGE_FAULTS = ('drop_probability', 'delay_ticks', 'restart_at')

PlantConfig = Union[SimConfig, HexapodConfig]


@dataclass(frozen=True)
class BridgePlant:
    """What a bridge run simulates.

    :param config: the simulator's configuration.
    :param faults: the faults between simulator and controller.
    :param duration: simulated seconds to run; 0: forever.
    :param stop_when_out_of_pegs: end the run once the front half has left the pegs' hull.
    :param scenario: the scenario it came from, or ``None``.
    :param ignored: parameters given but replaced by the scenario.
    """

    config: PlantConfig
    faults: BridgeFaults
    duration: float
    stop_when_out_of_pegs: bool
    scenario: Optional[Scenario] = None
    ignored: Tuple[str, ...] = ()

    @property
    def robot(self) -> str:
        """'snake' or 'hexapod'."""
        return 'hexapod' if isinstance(self.config, HexapodConfig) else 'snake'

    @property
    def joint_names(self) -> List[str]:
        """The robot's joint names, in joint order."""
        return plant_joint_names(self.config)

    def make_simulator(self):
        """A simulator of this plant (close it when done).

        :return: a :class:`sim_bridge.plant.simulator.SnakeSimulator` or
            :class:`sim_bridge.plant.hexapod.HexapodSimulator`.
        """
        if isinstance(self.config, HexapodConfig):
            from sim_bridge.plant.hexapod import HexapodSimulator
            return HexapodSimulator(self.config)
        from sim_bridge.plant.simulator import SnakeSimulator
        return SnakeSimulator(self.config)


def plant_joint_names(config: PlantConfig) -> List[str]:
    """The joint names of a configuration's robot.

    :param config: a snake or hexapod configuration.
    :return: the names, in joint order.
    """
    if isinstance(config, HexapodConfig):
        return hexapod_joint_names()
    return snake_joint_names(config.snake.n_joints)


@functools.lru_cache(maxsize=None)
def bridge_schema() -> ParameterSchema:
    """The bridge node's parameter schema (read once).

    :return: the schema of :data:`BRIDGE_SCHEMA`.
    """
    return ParameterSchema.from_file(BRIDGE_SCHEMA)


def bridge_defaults() -> Dict[str, Any]:
    """Every bridge parameter's default, flat, from :data:`BRIDGE_SCHEMA`.

    :return: name -> default (a fresh dict).
    """
    return bridge_schema().defaults()


def plant_from_parameters(params: Mapping[str, Any],
                          defaults: Optional[Mapping[str, Any]] = None) -> BridgePlant:
    """The plant that the bridge builds from its parameters.

    :param params: bridge parameters, flat or nested; missing ones take their defaults.
    :param defaults: every parameter's default (default: :func:`bridge_defaults`).
    :return: the plant.
    :raises ValueError: naming the parameter, on an unknown name, a bad value or scenario.
    """
    defaults = bridge_defaults() if defaults is None else dict(defaults)
    given = flat_parameters(params)
    unknown = sorted(set(given) - set(defaults))
    if unknown:
        near = bridge_schema().nearest(unknown[0])
        hint = f"; did you mean '{near}'?" if near else ''
        raise ValueError(f"parameter '{unknown[0]}': not a parameter of the bridge{hint}")
    p = {**defaults, **given}
    if not p['scenario']:
        cfg = _snake_config(p)
        cfg = replace(cfg, stalls=tuple(_stalls(p, plant_joint_names(cfg))))
        return BridgePlant(cfg, _faults(p, defaults, BridgeFaults()), float(p['duration']),
                           bool(p['stop_when_out_of_pegs']))
    seed = int(p['seed'])
    try:
        sc = load_scenario(p['scenario'], seed=None if seed < 0 else seed)
    except FileNotFoundError as exc:
        raise ValueError(f"parameter 'scenario': {exc}") from exc
    cfg = sc.config
    ignored = tuple(name for name in SCENARIO_REPLACES
                    if _plain(p[name]) != _plain(defaults[name]))
    over: Dict[str, Any] = {}
    sea = _changed(p, defaults, 'sea')
    if sea:
        over['sea'] = _dataclass_replace(cfg.sea, sea, 'sea')
    snake = _changed(p, defaults, 'snake')
    if snake:
        if sc.robot != 'snake':
            raise ValueError(f'snake.* parameters {sorted(snake)} for a {sc.robot}')
        over['snake'] = _dataclass_replace(cfg.snake, snake, 'snake')
    for name in SCENARIO_OVERRIDES:
        if p[name] != defaults[name]:
            over[name] = p[name]
    if p['gui']:
        over['gui'] = True
    stalls = _stalls(p, plant_joint_names(cfg))
    if stalls:
        over['stalls'] = tuple(cfg.stalls) + tuple(stalls)
    try:
        cfg = replace(cfg, **over)
    except TypeError as exc:
        raise ValueError(str(exc)) from exc
    duration = float(p['duration']) if p['duration'] > 0.0 else sc.duration
    return BridgePlant(cfg, _faults(p, defaults, sc.faults), duration,
                       bool(p['stop_when_out_of_pegs'] or sc.stop_when_out_of_pegs), sc,
                       ignored)


def _plain(value: Any) -> Any:
    """A parameter value as ROS gives it: tuples (and ROS arrays) as lists of plain values."""
    if isinstance(value, (str, bool, int, float)) or value is None:
        return value
    if hasattr(value, 'item') and not hasattr(value, '__len__'):
        return value.item()  # a numpy scalar
    return [_plain(v) for v in value]


def _changed(p: Mapping[str, Any], defaults: Mapping[str, Any], prefix: str) -> Dict[str, Any]:
    """The ``prefix.*`` parameters that differ from their defaults (the robot's default aside)."""
    out = {}
    for key, value in p.items():
        if key.startswith(prefix + '.'):
            if _plain(value) not in (_plain(defaults[key]), ROBOT_DEFAULT):
                out[key.split('.', 1)[1]] = value
    return out


def _dataclass_replace(obj: Any, changes: Mapping[str, Any], prefix: str) -> Any:
    try:
        return replace(obj, **changes)
    except TypeError as exc:
        raise ValueError(f'{prefix}.*: {exc}') from exc


def _faults(p: Mapping[str, Any], defaults: Mapping[str, Any], base: BridgeFaults
            ) -> BridgeFaults:
    kw = {name: p[f'fault.{name}'] for name in BRIDGE_FAULTS
          if p[f'fault.{name}'] != defaults[f'fault.{name}']}
    try:
        return replace(base, **kw)
    except ValueError as exc:
        raise ValueError(f'fault.*: {exc}') from exc


def _stalls(p: Mapping[str, Any], names: List[str]) -> List[Stall]:
    joint = p['fault.stall_joint']
    if not joint:
        return []
    if joint not in names:
        raise ValueError(f"parameter 'fault.stall_joint': unknown joint {joint!r}")
    start, end = p['fault.stall_start'], p['fault.stall_end']
    return [Stall(names.index(joint), start, end if end > start else math.inf)]


def _snake_config(p: Mapping[str, Any]) -> SimConfig:
    """The snake described by the parameters alone (no scenario)."""
    data: Dict[str, Any] = {'sea': {}, 'snake': {}}
    for key, value in p.items():
        if key.startswith(('sea.', 'snake.')) and value != ROBOT_DEFAULT:
            prefix, field_name = key.split('.', 1)
            data[prefix][field_name] = _plain(value)
    for key in ('pushes', 'pegs'):
        value = p[key]
        if isinstance(value, str):
            try:
                value = yaml.safe_load(value)
            except yaml.YAMLError as exc:
                raise ValueError(f"parameter '{key}': not valid YAML: {exc}") from exc
        value = value or []
        if not isinstance(value, list):
            raise ValueError(f"parameter '{key}': must be a YAML list")
        data[key] = value
    try:
        base = [float(v) for v in p['base_pose']]
    except (TypeError, ValueError):
        base = []
    if len(base) != 3 or not all(math.isfinite(v) for v in base):
        raise ValueError("parameter 'base_pose': needs [x, y, yaw]")
    # The head module rests on the ground, half a millimetre clear of it.
    radius = _dataclass_replace(SnakeParams(), data['snake'], 'snake').module_radius
    data.update(physics_rate=p['physics_rate'], gravity=p['gravity'], gui=bool(p['gui']),
                seed=max(0, int(p['seed'])), peg_friction=p['peg_friction'],
                solver_iterations=int(p['solver_iterations']), engine=p['engine'],
                initial_joint_positions=[float(v) for v in p['initial_joint_positions']],
                base_position=(base[0], base[1], radius + 5e-4), base_yaw=base[2])
    return config_from_dict(data)


def plant_description(config: PlantConfig) -> RobotDescription:
    """The robot description of a plant's robot, from the parameters it is simulated with.

    :param config: the plant's simulator configuration.
    :return: the description (what the engine loads and the bridge publishes as URDF).
    """
    if isinstance(config, HexapodConfig):
        return hexapod_description(config.hexapod, config.sea)
    return snake_description(config.snake, config.sea)


def robot_description_urdf(params: Mapping[str, Any]) -> str:
    """``/robot_description`` for the bridge's parameters: the URDF robot_state_publisher takes.

    For launch files and tools that need the description without starting the bridge; the
    bridge publishes the same text.

    :param params: the bridge's parameters (flat or nested; missing ones take defaults).
    :return: the URDF, with the ``<ros2_control>`` block if ``description.ros2_control``.
    :raises ValueError: on a bad parameter.
    """
    p = dict(bridge_defaults())
    p.update(flat_parameters(params))
    block = None
    if p['description.ros2_control']:
        block = Ros2Control(joint_commands_topic=p['description.joint_commands_topic'],
                            joint_states_topic=p['description.joint_states_topic'])
    plant = plant_from_parameters(p)
    return plant_description(plant.config).urdf('ros', ros2_control=block)
