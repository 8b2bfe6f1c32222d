"""The house's arrows point one way: no import cycle, and no import against the layers.

Every module of ``shape_compliance`` and ``sim_bridge`` is parsed with ``ast`` (nothing is
imported; ``house.py``); module-level and function-local imports both count, relative imports
are resolved. The layers, bottom up:

- core: the rooms of :data:`CORE` (the control law, parameters, shapes, the rules around
  the loop, the gait); imports no ROS and nothing above it;
- ``sim_bridge`` may import the core, never the controller's construction (the factory),
  its nodes or the experiments, not even through another module;
- ``nodes`` never import the experiments or the simulator;
- only the experiments see both sides;
- a physics engine's API is called only by its implementation under ``sim_bridge.plant.physics``.
"""

import ast
from typing import Dict, List, Set

import pytest

from house import GRAPH, imported, modules, ROOT, ROS

#: The core, by room: every module of ``shape_compliance`` is in one of these or above them.
CORE = ('control', 'params', 'shapes', 'supervision', 'gait')
ABOVE_CORE = ('nodes', 'ros_common', 'experiments', 'recording', 'live')


def _layer(name: str) -> str:
    parts = name.split('.')
    if parts[0] == 'sim_bridge':
        return 'sim_bridge'
    if len(parts) == 1 or parts[1] in CORE:
        return 'core'
    if parts[1] in ABOVE_CORE:
        return parts[1]
    return 'no room'


def _edge(a: str, b: str) -> str:
    return f'{a} -> {b} (line {GRAPH[a][b]})'


def _cycles(graph: Dict[str, Set[str]]) -> List[List[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index: Dict[str, int] = {}
    low: Dict[str, int] = {}
    stack: List[str] = []
    on_stack: Set[str] = set()
    found: List[List[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def _internal() -> Dict[str, Set[str]]:
    return {a: {b for b in edges if b in GRAPH} for a, edges in GRAPH.items()}


def _reachable(start: str, graph: Dict[str, Set[str]]) -> Dict[str, str]:
    """Every module reachable from `start`, with the module it was reached from."""
    via = {start: ''}
    todo = [start]
    while todo:
        a = todo.pop()
        for b in sorted(graph[a]):
            if b not in via:
                via[b] = a
                todo.append(b)
    return via


def _path(via: Dict[str, str], end: str) -> str:
    chain = [end]
    while via[chain[-1]]:
        chain.append(via[chain[-1]])
    return ' -> '.join(reversed(chain))


def test_the_graph_sees_every_kind_of_import():
    # Module level, function-local and relative imports: a parser that missed one would
    # pass every rule below without looking.
    assert 'shape_compliance.control.cpg' in GRAPH['shape_compliance.control.factory']
    assert 'sim_bridge.faults' in GRAPH['sim_bridge.plant.scenarios']   # from ..faults import
    assert 'ament_index_python' in GRAPH['shape_compliance.ros_common.resources']  # in a function
    assert 'rclpy' in GRAPH['shape_compliance.nodes.controller_node']
    assert len(GRAPH) > 50


def test_every_module_is_in_a_room():
    # A module at the package's top (or in a folder no rule names) has no layer to be held to.
    lost = sorted(m for m in GRAPH if _layer(m) == 'no room')
    assert not lost, f'not in {CORE + ABOVE_CORE}: {lost}'


def test_no_import_cycle():
    cycles = _cycles(_internal())
    edges = [_edge(a, b) for c in cycles for a in c for b in sorted(GRAPH[a]) if b in c]
    assert not cycles, 'import cycles:\n  ' + '\n  '.join(edges)


def test_the_core_imports_no_ros_and_nothing_above_it():
    bad = [_edge(a, b) for a, edges in sorted(GRAPH.items()) if _layer(a) == 'core'
           for b in sorted(edges)
           if b in ROS or (b in GRAPH and _layer(b) != 'core')]
    assert not bad, 'the core imports against the arrow:\n  ' + '\n  '.join(bad)


@pytest.mark.parametrize('forbidden', ['shape_compliance.control.factory',
                                       'shape_compliance.nodes', 'shape_compliance.experiments'])
def test_the_simulator_never_reaches_the_controllers_construction(forbidden):
    graph = _internal()
    bad = []
    for a in sorted(m for m in GRAPH if _layer(m) == 'sim_bridge'):
        via = _reachable(a, graph)
        bad += [_path(via, b) for b in sorted(via)
                if b == forbidden or b.startswith(forbidden + '.')]
    assert not bad, f'sim_bridge reaches {forbidden}:\n  ' + '\n  '.join(sorted(set(bad)))


def test_nodes_never_import_the_experiments_or_the_simulator():
    bad = [_edge(a, b) for a, edges in sorted(GRAPH.items()) if _layer(a) == 'nodes'
           for b in sorted(edges)
           if b in GRAPH and _layer(b) in ('experiments', 'sim_bridge')]
    assert not bad, 'nodes import against the arrow:\n  ' + '\n  '.join(bad)


# Each physics engine's Python packages and the only modules that may import them.
ENGINE_APIS = {'pybullet': ('sim_bridge.plant.physics.pybullet_engine',
                            'sim_bridge.plant.physics.bullet_urdf'),
               'pybullet_utils': ('sim_bridge.plant.physics.pybullet_engine',),
               'mujoco': ('sim_bridge.plant.physics.mujoco_engine',)}


def test_only_the_engine_implementations_import_an_engine():
    bench = {f'bench.{path.stem}': path for path in sorted((ROOT / 'bench').glob('*.py'))}
    graph = dict(GRAPH)
    for name, path in bench.items():
        tree = ast.parse(path.read_text(encoding='utf-8'), str(path))
        graph[name] = {target.split('.')[0]: line for target, line in imported(tree, name, False)}
    bad = [f'{a} -> {b} (line {line})' for a, edges in sorted(graph.items())
           for b, line in sorted(edges.items()) if b in ENGINE_APIS and a not in ENGINE_APIS[b]]
    assert not bad, 'engine APIs called outside sim_bridge.plant.physics:\n  ' + '\n  '.join(bad)
    for api, owners in ENGINE_APIS.items():
        assert all(api in GRAPH[owner] for owner in owners), api


def test_every_module_imports():
    """What the graph names exists: a moved name fails here, not first in a node's process."""
    import importlib
    for name in sorted(modules()):
        importlib.import_module(name)
