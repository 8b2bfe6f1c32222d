"""The package's config files: experiment definitions, controller configs, node parameter files.

An experiment's simulation is described once, as the parameters the bridge
node would get (pushes and pegs as YAML strings, ``snake.*`` and ``sea.*`` as nested
mappings); nodes mode writes them to a parameter file for the real bridge, fast mode builds the
same simulator from them in this process (:mod:`shape_compliance.experiments.lockstep`).
"""

from pathlib import Path
from typing import Any, Dict, Mapping, Optional

import yaml

from shape_compliance.parameter_files import read_parameter_file
from shape_compliance.ros_common.resources import config_dir


def controller_parameters(path: Path) -> Dict[str, Any]:
    """The controller's parameters of a config file.

    :param path: the YAML file (a node's parameter file, :mod:`..parameter_files`).
    :return: its ``ros__parameters``.
    """
    return read_parameter_file(path)


def experiment_config(name: str) -> Dict[str, Any]:
    """The experiment definition ``config/experiments/<name>.yaml``.

    :param name: experiment name ('fig2', 'fig5', ...).
    :return: the parsed mapping.
    """
    path = config_dir() / 'experiments' / f'{name}.yaml'
    with open(path, encoding='utf-8') as handle:
        return yaml.safe_load(handle)


def controller_config_path(name: str) -> Path:
    """Path of a controller config given by file stem ('fig5_windows') or path.

    :param name: stem in config/ or a path to a YAML file.
    :return: the path.
    """
    path = Path(name)
    if path.suffix in ('.yaml', '.yml') and path.exists():
        return path
    return config_dir() / f'{name}.yaml'


def controller_dict(name: str, overrides: Optional[Mapping[str, Any]] = None
                    ) -> Dict[str, Any]:
    """The controller node's parameters of a controller config, with overrides.

    The factory reads the controller's keys and checks all of them against the schema, so a
    misspelt key is an error there, not silently dropped; the loop's keys (``rate``, ...)
    pass through to the node in nodes mode.

    :param name: stem in config/ or a path.
    :param overrides: values to set on top.
    :return: a dict for :func:`shape_compliance.factory.build_controller`.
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
