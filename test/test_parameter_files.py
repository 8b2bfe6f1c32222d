"""Every parameter file of config/ fits its node's schema; the README's tables are fresh."""

import importlib.util
from pathlib import Path

import pytest
import yaml

from shape_compliance.parameter_schema import flat_parameters, ParameterError

REPO = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location('parameter_tables',
                                               REPO / 'tools' / 'parameter_tables.py')
parameter_tables = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(parameter_tables)
SCHEMAS = {schema.namespace: schema for _, schema in parameter_tables.schema_files()}
FILES = sorted(p for p in (REPO / 'config').glob('*.yaml'))


def _sections(path):
    data = yaml.safe_load(path.read_text(encoding='utf-8'))
    # A file may nest (sea: {stiffness: 10}); ROS reads that as sea.stiffness.
    return {node.strip('/'): flat_parameters(body['ros__parameters'])
            for node, body in data.items()}


@pytest.mark.parametrize('path', FILES, ids=lambda p: p.name)
def test_every_parameter_exists_in_its_nodes_schema_with_a_legal_value(path):
    for node, params in _sections(path).items():
        assert node in SCHEMAS, f'{path.name}: no node /{node} has a schema'
        SCHEMAS[node].validate(params)


def test_the_check_finds_a_misspelt_or_illegal_parameter():
    schema = SCHEMAS['shape_controller']
    with pytest.raises(ParameterError, match="did you mean 'rate'"):
        schema.validate({'control_rate': 500.0})
    with pytest.raises(ParameterError, match="parameter 'dynamics'"):
        schema.validate({'dynamics': 'pid'})


def test_every_controller_config_is_checked():
    nodes = {node for path in FILES for node in _sections(path)}
    assert {'shape_controller', 'sim_bridge'} <= nodes and 'sim_bridge' in SCHEMAS


def test_the_readme_tables_are_generated_from_the_schemas():
    readme = (REPO / 'README.md').read_text(encoding='utf-8')
    assert parameter_tables.render(readme) == readme, \
        'README.md is stale: run python tools/parameter_tables.py'
    for schema in SCHEMAS.values():
        for name in schema.names():
            assert f'| `{name}` |' in readme, name
