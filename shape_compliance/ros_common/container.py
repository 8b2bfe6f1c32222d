"""A node container: several nodes, loaded by name, in one process, one context, one executor.

What a component container does for C++ nodes, for this package's rclpy nodes: each node is
named as ``module:Class`` and given its own ROS arguments (name, namespace, parameter files,
parameters, remappings), which rclpy applies to that node alone (``Node(cli_args=...)``).
The nodes share one rclpy context, so one middleware participant: what one publishes and
another takes does not leave the process. They share one EventsExecutor, spun in this
thread, and one stop flag: SIGINT, SIGTERM or any node that is done ends the run of all
(:func:`shape_compliance.ros_common.spin.run_nodes`, the exit codes of every node).

A class can be held when it is built as ``Class(stop, cli_args=[...])`` (``stop``: the
:class:`shape_compliance.ros_common.spin.StopFlag`); after the run, a node's ``on_stop()``
is called, if it has one, and the first non-zero number one returns is the exit code.

This module imports no node: the classes are loaded by name, so the container has no layer
above it (the graph, :mod:`shape_compliance.ros_common.graph`, names the classes of this package's
executables).
"""

import importlib
import sys
from typing import Callable, List, Optional, Sequence, Tuple

from rclpy.node import Node

from shape_compliance.ros_common.spin import run_nodes, StopFlag

#: Starts each node's part of the command line.
NODE_FLAG = '--node'
USAGE = f"""usage: node_container [--ros-args ...] {NODE_FLAG} MODULE:CLASS [ARGS...] \
[{NODE_FLAG} MODULE:CLASS [ARGS...]]...

Runs the nodes in one process, on one rclpy context and one EventsExecutor, until SIGINT,
SIGTERM or until one of them is done. ARGS after MODULE:CLASS, up to the next {NODE_FLAG},
are that node's own (e.g. --ros-args -r __node:=NAME --params-file FILE -p NAME:=VALUE -r
FROM:=TO); --ros-args before the first {NODE_FLAG} apply to every node. Exit code: 0 on a clean
stop, 2 on bad use or when a node cannot start, else a node's own.

example (the lockstep simulation, composed):
  node_container \\
    {NODE_FLAG} shape_compliance.nodes.controller_node:ControllerNode \\
      --ros-args --params-file config/controllers/fig2_whole_body.yaml -p trigger:=feedback \\
      -p use_sim_time:=true \\
    {NODE_FLAG} sim_bridge.bridge_node:SimBridgeNode \\
      --ros-args --params-file config/bridge/sim_snake.yaml -p mode:=lockstep \\
      -r joint_commands:=shape_controller/joint_commands"""


def parse_command_line(argv: Sequence[str]) -> Tuple[List[str], List[Tuple[str, List[str]]]]:
    """Split a container's command line into its own arguments and each node's.

    :param argv: the arguments after the program name.
    :return: (the container's own arguments, [(``module:Class``, that node's arguments)]).
    :raises ValueError: without a node, or for a node that is not ``module:Class``.
    """
    own: List[str] = []
    nodes: List[Tuple[str, List[str]]] = []
    items = list(argv)
    while items:
        item = items.pop(0)
        if item != NODE_FLAG:
            (nodes[-1][1] if nodes else own).append(item)
            continue
        if not items:
            raise ValueError(f'{NODE_FLAG} needs MODULE:CLASS')
        name = items.pop(0)
        module, _, cls = name.partition(':')
        if not module or not cls or ':' in cls:
            raise ValueError(f'{NODE_FLAG} {name!r}: expected MODULE:CLASS, e.g. '
                             'shape_compliance.nodes.controller_node:ControllerNode')
        nodes.append((name, []))
    if not nodes:
        raise ValueError(f'no node: give at least one {NODE_FLAG} MODULE:CLASS')
    return own, nodes


def load_class(name: str) -> Callable[..., Node]:
    """Import a node class by its ``module:Class`` name.

    :param name: ``package.module:Class``.
    :return: the class.
    :raises ValueError: when the module or the class is not there, or is no Node.
    """
    module_name, _, attr = name.partition(':')
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise ValueError(f'cannot load {name!r}: {exc}') from None
    cls = getattr(module, attr, None)
    if not (isinstance(cls, type) and issubclass(cls, Node)):
        raise ValueError(f'cannot load {name!r}: {module_name} has no Node class {attr!r}')
    return cls


def _builder(cls: Callable[..., Node], cli_args: List[str]) -> Callable[[StopFlag], Node]:
    def build(stop: StopFlag) -> Node:
        return cls(stop, cli_args=cli_args)
    return build


def _on_stop(nodes: List[Node]) -> Optional[int]:
    code = None
    for node in nodes:
        hook = getattr(node, 'on_stop', None)
        result = hook() if callable(hook) else None
        if result and code is None:
            code = int(result)
    return code


def main(args: Optional[Sequence[str]] = None) -> int:
    """Entry point of the ``node_container`` console script.

    :param args: command line after the program name (default ``sys.argv[1:]``).
    :return: exit code (see the module's docstring).
    """
    argv = list(sys.argv[1:] if args is None else args)
    if not argv or argv[0] in ('-h', '--help'):
        print(USAGE)
        return 0 if argv else 2
    try:
        own, nodes = parse_command_line(argv)
        builds = [_builder(load_class(name), node_args) for name, node_args in nodes]
    except ValueError as exc:
        print(f'error: {exc}', file=sys.stderr, flush=True)
        return 2
    return run_nodes(builds, ['node_container', *own], _on_stop)


if __name__ == '__main__':
    sys.exit(main())
