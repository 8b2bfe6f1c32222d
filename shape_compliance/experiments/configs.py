"""The package's config files: experiment definitions, controller configs, node parameter files.

An experiment's simulation is described once, as the parameters the bridge
node would get (pushes and pegs as YAML strings, ``snake.*`` and ``sea.*`` as nested
mappings); nodes mode writes them to a parameter file for the real bridge, fast mode builds the
same simulator from them in this process (:mod:`shape_compliance.experiments.lockstep`).
"""

import copy
from pathlib import Path
from typing import Any, Dict, Mapping, Optional

import yaml

from shape_compliance.params.files import read_parameter_file
from shape_compliance.params.schema import ParameterError, ParameterSchema, SCHEMA_DIR
from shape_compliance.ros_common.resources import config_dir

#: The experiment files' schemas: ``common.yaml`` and one per experiment.
EXPERIMENT_SCHEMAS = SCHEMA_DIR / 'experiments'
_SCHEMAS: Dict[str, ParameterSchema] = {}


def controller_parameters(path: Path) -> Dict[str, Any]:
    """The controller's parameters of a config file.

    :param path: the YAML file (a node's parameter file, :mod:`..parameter_files`).
    :return: its ``ros__parameters``.
    """
    return read_parameter_file(path)


def experiment_schema(name: str) -> ParameterSchema:
    """The keys of experiment ``name``: its own schema and the common one.

    :param name: experiment name ('fig2', 'fig5', ...).
    :return: the schema (``shape_compliance/params/schemas/experiments``).
    """
    if name not in _SCHEMAS:
        common, own = (ParameterSchema.from_file(EXPERIMENT_SCHEMAS / f'{stem}.yaml')
                       for stem in ('common', name))
        _SCHEMAS[name] = ParameterSchema(
            name, [common.spec(n) for n in common.names()] + [own.spec(n) for n in own.names()])
    return _SCHEMAS[name]


def experiment_config(name: str, overrides: Optional[Mapping[str, Any]] = None
                      ) -> Dict[str, Any]:
    """The experiment definition ``config/experiments/<name>.yaml``, checked and complete.

    Every key is checked against the experiment's schema (:func:`experiment_schema`), after
    the overrides: a misspelt key in the file or in ``--set`` is an error that names it, and
    a key the file leaves out has its schema default, so that no code keeps a default of its
    own.

    :param name: experiment name ('fig2', 'fig5', ...).
    :param overrides: dotted key -> value, set on top of the file
        (:func:`apply_overrides`).
    :return: every key of the experiment, nested as in the file.
    :raises ValueError: naming the file and the key, for an unknown key, a bad value or a
        key that must be given.
    """
    path = config_dir() / 'experiments' / f'{name}.yaml'
    with open(path, encoding='utf-8') as handle:
        cfg = apply_overrides(yaml.safe_load(handle) or {}, overrides or {})
    try:
        return experiment_schema(name).complete(cfg)
    except ParameterError as exc:
        where = f'{path.name} or --set' if overrides else path.name
        detail = 'unknown key' + exc.hint if exc.unknown else exc.detail
        raise ValueError(f"experiment {name} ({where}): key '{exc.name}': {detail}") from None


def apply_overrides(cfg: Mapping[str, Any], overrides: Mapping[str, Any]) -> Dict[str, Any]:
    """A copy of an experiment config with values set (dotted keys reach into mappings).

    :param cfg: the experiment config.
    :param overrides: dotted key -> value (``pegs.density``).
    :return: the new config.
    :raises ValueError: where a dotted key goes through a value that is not a mapping.
    """
    out = copy.deepcopy(dict(cfg))
    for key, value in overrides.items():
        *parents, leaf = key.split('.')
        node = out
        for part in parents:
            child = node.get(part)
            if child is None:
                child = node[part] = {}
            elif not isinstance(child, dict):
                raise ValueError(f'key {key!r}: {part!r} is not a mapping in the config')
            node = child
        node[leaf] = copy.deepcopy(value)
    return out


def controller_config_path(name: str) -> Path:
    """Path of a controller config given by file stem ('fig5_windows') or path.

    :param name: stem in config/ or a path to a YAML file.
    :return: the path.
    """
    path = Path(name)
    if path.suffix in ('.yaml', '.yml') and path.exists():
        return path
    return config_dir() / 'controllers' / f'{name}.yaml'


def controller_dict(name: str, overrides: Optional[Mapping[str, Any]] = None
                    ) -> Dict[str, Any]:
    """The controller node's parameters of a controller config, with overrides.

    The factory reads the controller's keys and checks all of them against the schema, so a
    misspelt key is an error there, not silently dropped; the loop's keys (``rate``, ...)
    pass through to the node in nodes mode.

    :param name: stem in config/ or a path.
    :param overrides: values to set on top.
    :return: a dict for :func:`shape_compliance.control.factory.build_controller`.
    """
    params = controller_parameters(controller_config_path(name))
    params.update(overrides or {})
    return params


def with_plant(bridge: Dict[str, Any], cfg: Mapping[str, Any]) -> Dict[str, Any]:
    """Bridge parameters with the experiment's plant overrides (``sea``, ``engine``) added.

    An experiment config may name SEA module parameters (``sea: {stiffness: 7.0}``, or
    ``--set sea='{control_strategy: motor_servo}'``) to rerun it on another plant, and the
    physics engine (``--set engine=mujoco``); they reach the simulator in fast mode and the
    bridge's ``sea.*`` and ``engine`` parameters in nodes mode.

    :param bridge: the run's bridge parameters (changed in place).
    :param cfg: the experiment config.
    :return: ``bridge``.
    """
    if cfg.get('engine'):
        bridge['engine'] = str(cfg['engine'])
    sea = cfg.get('sea') or {}
    if not isinstance(sea, Mapping):
        raise ValueError(f"experiment key 'sea' must be a mapping of module parameters, "
                         f'got {sea!r}')
    if sea:
        bridge['sea'] = {**bridge.get('sea', {}), **sea}
    return bridge
