"""The launch files' side of :mod:`.graph`: its entries become launch_ros Nodes.

``launch/simulation.launch.py`` and ``launch/robot.launch.py`` are one call each to
:func:`generate` with the graph's arguments and builder. ``launch`` and ``launch_ros`` exist
only on a ROS install (not in the PyPI venv), so they are imported inside the functions: this
module imports anywhere, and only using it needs them.
"""

import os
from pathlib import Path
from typing import Any, Callable, Dict, List, Sequence

from shape_compliance.ros_common.discovery import discovery_environment
from shape_compliance.ros_common.graph import (container_arguments, LaunchArgument, NodeEntry,
                                               parse_arguments)
from shape_compliance.ros_common.resources import config_dir


def package_installed(package: str) -> bool:
    """Whether a ROS package is in the ament index.

    :param package: its name.
    :return: True when ``get_package_share_directory`` finds it.
    """
    from ament_index_python.packages import get_package_share_directory, PackageNotFoundError
    try:
        get_package_share_directory(package)
    except PackageNotFoundError:
        return False
    return True


def launch_node(entry: NodeEntry, config: Path) -> Any:
    """One graph entry as a ``launch_ros.actions.Node``.

    :param entry: the entry.
    :param config: the package's config directory.
    :return: the action.
    """
    from launch_ros.actions import Node
    if entry.composed:
        return _launch_container(entry, config)
    parameters: List[Any] = entry.parameter_paths(config)
    if entry.parameters:
        parameters.append(dict(entry.parameters))
    return Node(package=entry.package, executable=entry.executable, name=entry.name,
                namespace=entry.namespace or None, parameters=parameters,
                remappings=list(entry.remappings), arguments=list(entry.arguments),
                output='screen', emulate_tty=True)


def _launch_container(entry: NodeEntry, config: Path) -> Any:
    # The nodes' names, namespaces and parameters go in each one's own arguments: a name or
    # namespace given to launch_ros would apply to every node of the process.
    from launch_ros.actions import Node
    arguments = container_arguments(entry, config)
    return Node(package=entry.package, executable=entry.executable, arguments=arguments,
                output='screen', emulate_tty=True)


def generate(arguments: Sequence[LaunchArgument],
             build: Callable[..., List[NodeEntry]]) -> Any:
    """A LaunchDescription: the arguments declared, the graph built when they are known.

    :param arguments: the graph's launch arguments.
    :param build: the graph builder, called with the typed arguments as keywords.
    :return: the launch description.
    """
    from launch import LaunchDescription
    from launch.actions import (DeclareLaunchArgument, LogInfo, OpaqueFunction,
                                SetEnvironmentVariable)
    from launch.substitutions import LaunchConfiguration

    def nodes(context) -> List[Any]:
        values: Dict[str, str] = {a.name: LaunchConfiguration(a.name).perform(context)
                                  for a in arguments}
        config = config_dir()
        actions: List[Any] = []
        for entry in build(**parse_arguments(arguments, values)):
            if entry.optional and not package_installed(entry.package):
                actions.append(LogInfo(msg=f'{entry.package} is not installed: not starting '
                                           f'{entry.key}'))
                continue
            actions.append(launch_node(entry, config))
        return actions

    declared = [DeclareLaunchArgument(a.name, default_value=a.default,
                                      description=a.description,
                                      **({'choices': list(a.choices)} if a.choices else {}))
                for a in arguments]
    # The nodes match each other faster with the localhost discovery profile (unless the
    # environment names a profile or another middleware).
    profile = [SetEnvironmentVariable(name, value)
               for name, value in discovery_environment(os.environ).items()]
    return LaunchDescription(declared + profile + [OpaqueFunction(function=nodes)])
