"""Every parameter file of config/ fits its node's schema; the parameter tables are fresh."""

import importlib.util
from pathlib import Path

import pytest

from shape_compliance.params.files import read_parameter_file, write_parameter_file
from shape_compliance.params.schema import flat_parameters, ParameterError

REPO = Path(__file__).resolve().parents[3]
_spec = importlib.util.spec_from_file_location('parameter_tables',
                                               REPO / 'tools' / 'parameter_tables.py')
parameter_tables = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(parameter_tables)
SCHEMAS = {schema.namespace: schema for _, schema in parameter_tables.schema_files()}
FILES = sorted(p for folder in ('controllers', 'bridge')
               for p in (REPO / 'config' / folder).glob('*.yaml'))


def _node(path):
    # config/sim_*.yaml are the bridge's files, the others the controller's.
    return 'sim_bridge' if path.name.startswith('sim_') else 'shape_controller'


@pytest.mark.parametrize('path', FILES, ids=lambda p: p.name)
def test_every_parameter_exists_in_its_nodes_schema_with_a_legal_value(path):
    # A file may nest (sea: {stiffness: 10}); ROS reads that as sea.stiffness. Each file is
    # keyed /** (read_parameter_file refuses any other key), so it reaches a namespaced node.
    SCHEMAS[_node(path)].validate(flat_parameters(read_parameter_file(path)))


def test_a_parameter_file_keyed_by_node_name_is_refused_with_the_reason(tmp_path):
    old = tmp_path / 'old.yaml'
    old.write_text('/shape_controller:\n  ros__parameters:\n    rate: 100.0\n')
    with pytest.raises(ValueError, match=r"one section '/\*\*: .*under any namespace.*"
                                         r"\['/shape_controller'\]"):
        read_parameter_file(old)
    written = write_parameter_file(tmp_path / 'new.yaml', {'rate': 100.0, 'sea': {'k': 1}})
    assert read_parameter_file(written) == {'rate': 100.0, 'sea': {'k': 1}}


def test_the_check_finds_a_misspelt_or_illegal_parameter():
    schema = SCHEMAS['shape_controller']
    with pytest.raises(ParameterError, match="did you mean 'rate'"):
        schema.validate({'control_rate': 500.0})
    with pytest.raises(ParameterError, match="parameter 'dynamics'"):
        schema.validate({'dynamics': 'pid'})


def test_every_controller_config_is_checked():
    nodes = {_node(path) for path in FILES}
    assert {'shape_controller', 'sim_bridge'} <= nodes and 'sim_bridge' in SCHEMAS


def test_the_parameter_tables_are_generated_from_the_schemas():
    page = (REPO / parameter_tables.PAGE).read_text(encoding='utf-8')
    assert parameter_tables.render(page) == page, \
        f'{parameter_tables.PAGE} is stale: run python tools/parameter_tables.py'
    for schema in SCHEMAS.values():
        for name in schema.names():
            assert f'| `{name}` |' in page, name
