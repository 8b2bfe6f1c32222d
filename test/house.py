"""The import graph of the two packages, parsed with ``ast`` (nothing is imported).

Module-level and function-local imports both count, relative imports are resolved.
``test_architecture`` holds the graph to the house's arrows; ``test_packaging`` reads which
external packages it names.
"""

import ast
from pathlib import Path
from typing import Dict, Iterator, Tuple

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ('shape_compliance', 'sim_bridge')
# Top-level names of ROS client libraries and interface packages.
ROS = {'rclpy', 'rosidl_runtime_py', 'rosbag2_py', 'rclpy_message_converter', 'launch',
       'launch_ros', 'ament_index_python', 'builtin_interfaces', 'std_msgs', 'sensor_msgs',
       'geometry_msgs', 'diagnostic_msgs', 'rosgraph_msgs', 'rcl_interfaces',
       'lifecycle_msgs', 'shape_compliance_msgs', 'tf2_ros', 'tf2_msgs', 'visualization_msgs'}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix('').parts)
    if parts[-1] == '__init__':
        parts.pop()
    return '.'.join(parts)


def modules() -> Dict[str, Path]:
    """Every module of the two packages by dotted name."""
    found = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob('*.py')):
            found[_module_name(path)] = path
    return found


def imported(tree: ast.AST, name: str, is_package: bool) -> Iterator[Tuple[str, int]]:
    """(absolute dotted target, line) of every import in `tree`, at any depth."""
    package = name if is_package else name.rpartition('.')[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split('.')
                base = base[:len(base) - node.level + 1]
                prefix = '.'.join(base + ([node.module] if node.module else []))
            else:
                prefix = node.module
            for alias in node.names:
                # `from pkg import mod` imports the submodule when there is one.
                yield f'{prefix}.{alias.name}', node.lineno
                yield prefix, node.lineno


def import_graph() -> Dict[str, Dict[str, int]]:
    """module -> {imported target (module of ours, or an external top-level name): line}."""
    mods = modules()
    graph: Dict[str, Dict[str, int]] = {}
    for name, path in mods.items():
        tree = ast.parse(path.read_text(encoding='utf-8'), str(path))
        edges: Dict[str, int] = {}
        for target, line in imported(tree, name, path.name == '__init__.py'):
            if target.split('.')[0] in PACKAGES:
                # The longest prefix that is a module of ours (names inside it drop off).
                while target and target not in mods:
                    target = target.rpartition('.')[0]
                if not target or target == name or name.startswith(target + '.') and \
                        mods[target].name == '__init__.py':
                    continue   # a package's own __init__ seen from inside is not an arrow
            else:
                target = target.split('.')[0]
            edges.setdefault(target, line)
        graph[name] = edges
    return graph


GRAPH = import_graph()
