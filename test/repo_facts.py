"""What the repository declares, read once for several tests: console scripts, node schemas."""

import ast
from pathlib import Path

from shape_compliance.params.configuration import SCHEMA as CONTROLLER_SCHEMA
from shape_compliance.params.schema import load_schema
from sim_bridge.plant_config import bridge_schema

REPO = Path(__file__).resolve().parents[1]
#: Each executable's parameter schema, by executable.
SCHEMAS = {'controller': CONTROLLER_SCHEMA, 'controller_lifecycle': CONTROLLER_SCHEMA,
           'sim_bridge': bridge_schema(), 'recorder': load_schema('recorder'),
           'gait_planner': load_schema('gait_planner')}


def console_scripts():
    """The console scripts setup.py declares, by name."""
    tree = ast.parse((REPO / 'setup.py').read_text(encoding='utf-8'))
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            for key, value in zip(node.keys, node.values):
                if isinstance(key, ast.Constant) and key.value == 'console_scripts':
                    return {s.split('=')[0].strip(): s.split('=')[1].strip()
                            for s in ast.literal_eval(value)}
    raise AssertionError('setup.py declares no console_scripts')
