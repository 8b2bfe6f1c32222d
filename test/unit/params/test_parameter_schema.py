"""The parameter schema loader: generate_parameter_library's form, checks, messages."""

import math

import numpy as np
import pytest
import yaml

from shape_compliance.params.schema import load_schema, ParameterError, ParameterSchema

SCHEMA = ParameterSchema.from_mapping({'demo_node': {
    'rate': {'type': 'double', 'default_value': 200.0, 'description': 'Control rate [Hz]',
             'validation': {'bounds<>': [1.0, 2000.0]}},
    'mode': {'type': 'string', 'default_value': 'timer', 'read_only': True,
             'validation': {'one_of<>': [['timer', 'joint_states']]}},
    'depth': {'type': 'int', 'default_value': 10, 'validation': {'gt_eq<>': [1]}},
    'names': {'type': 'string_array', 'default_value': ['a', 'b'],
              'validation': {'size_gt<>': [1], 'unique<>': None}},
    'gains': {'type': 'double_array', 'default_value': [],
              'validation': {'lower_element_bounds<>': [0.0]}},
    'sea': {'stiffness': {'type': 'double', 'default_value': 10.0,
                          'validation': {'gt<>': [0.0]}},
            'model': {'friction': {'type': 'bool', 'default_value': False}}},
}})


def test_names_defaults_and_specs_are_read_with_dotted_names():
    assert SCHEMA.namespace == 'demo_node'
    assert SCHEMA.names() == ['rate', 'mode', 'depth', 'names', 'gains', 'sea.stiffness',
                              'sea.model.friction']
    defaults = SCHEMA.defaults()
    assert defaults['sea.stiffness'] == 10.0 and defaults['names'] == ['a', 'b']
    defaults['names'].append('c')                          # a fresh copy every time
    assert SCHEMA.defaults()['names'] == ['a', 'b']
    rate = SCHEMA.spec('rate')
    assert (rate.type, rate.default, rate.bounds, rate.read_only) == \
        ('double', 200.0, (1.0, 2000.0), False)
    assert rate.description == 'Control rate [Hz]'
    assert SCHEMA.spec('mode').choices == ('timer', 'joint_states')
    assert SCHEMA.spec('mode').read_only
    with pytest.raises(KeyError, match="did you mean 'rate'"):
        SCHEMA.spec('rates')


@pytest.mark.parametrize('values, name, words', [
    ({'rate': -5.0}, 'rate', 'must be in [1, 2000], got -5.0'),
    ({'rate': 'abc'}, 'rate', "must be a double, got 'abc'"),
    ({'rate': True}, 'rate', 'must be a double'),
    ({'rate': math.nan}, 'rate', 'must be finite'),
    ({'mode': 'fast'}, 'mode', "must be one of 'timer', 'joint_states', got 'fast'"),
    ({'depth': 0}, 'depth', 'must be >= 1'),
    ({'depth': 2.5}, 'depth', 'must be an integer'),
    ({'names': ['a']}, 'names', 'needs more than 1 values'),
    ({'names': ['a', 'a']}, 'names', 'values must be distinct'),
    ({'names': 'ab'}, 'names', 'must be a list of strings'),
    ({'gains': [1.0, -1.0]}, 'gains', 'every value must be >= 0'),
    ({'sea.stiffness': 0.0}, 'sea.stiffness', 'must be > 0'),
    ({'sea.model.friction': 1}, 'sea.model.friction', 'must be a bool'),
    ({'control_rate': 500.0}, 'control_rate', "unknown parameter; did you mean 'rate'?"),
])
def test_a_bad_value_names_the_parameter_and_the_rule_in_one_line(values, name, words):
    with pytest.raises(ParameterError) as info:
        SCHEMA.validate(values)
    assert info.value.name == name
    assert str(info.value).startswith(f"parameter '{name}': {words}")
    assert '\n' not in str(info.value)
    assert isinstance(info.value, ValueError)


def test_good_values_come_back_in_their_schema_types():
    checked = SCHEMA.validate({'rate': 500, 'gains': np.array([1, 2]), 'depth': np.int64(3)})
    assert checked == {'rate': 500.0, 'gains': [1.0, 2.0], 'depth': 3}
    assert type(checked['rate']) is float and type(checked['depth']) is int
    assert SCHEMA.validate({}) == {}


def test_nearest_suggests_a_name_for_a_misspelling_and_nothing_for_noise():
    assert SCHEMA.nearest('control_rate') == 'rate'
    assert SCHEMA.nearest('sea.stifness') == 'sea.stiffness'
    assert SCHEMA.nearest('qqqqqqqqqq') is None


@pytest.mark.parametrize('body, words', [
    ({'a': {'type': 'float', 'default_value': 1.0}}, "unknown type 'float'"),
    ({'a': {'type': 'double', 'default_value': 1.0, 'units': 'm'}}, "unknown key 'units'"),
    ({'a': {'type': 'double', 'default_value': 1.0, 'validation': {'positive<>': None}}},
     "unknown validation 'positive<>'"),
    ({'a': {'type': 'double', 'default_value': -1.0, 'validation': {'gt<>': [0.0]}}},
     'the default breaks its own rule'),
])
def test_a_malformed_schema_is_refused_naming_the_entry(body, words):
    with pytest.raises(ValueError, match=words):
        ParameterSchema.from_mapping({'node': body})
    with pytest.raises(ValueError, match='one top-level key'):
        ParameterSchema.from_mapping({'a': {}, 'b': {}})


def test_markdown_table_has_a_row_per_parameter_with_its_rules():
    table = SCHEMA.markdown_table().splitlines()
    assert table[0].startswith('| parameter | type | default |')
    assert len(table) == 2 + len(SCHEMA.names())
    mode = next(row for row in table if row.startswith('| `mode`'))
    assert "must be one of 'timer', 'joint_states'" in mode and 'read-only' in mode


@pytest.mark.parametrize('node', ['controller', 'gait_planner', 'recorder'])
def test_the_packaged_schemas_load(node):
    schema = load_schema(node)
    for name in schema.names():
        spec = schema.spec(name)
        assert spec.description, f'{node}: {name} has no description'
        schema.validate({name: spec.default})


@pytest.mark.parametrize('entry', [{'type': 'double'}, {'type': 'yaml', 'default_value': 1}])
def test_a_node_schema_needs_ros_types_and_defaults(tmp_path, monkeypatch, entry):
    # Experiment files may have keys that must be given and structured values; a node may not.
    import shape_compliance.params.schema as module
    (tmp_path / 'probe_node.yaml').write_text(yaml.safe_dump({'probe_node': {'a': entry}}))
    monkeypatch.setattr(module, 'SCHEMA_DIR', tmp_path)
    with pytest.raises(ValueError, match="'a': a node parameter needs a ROS type and a "
                                         'default_value'):
        module.load_schema('probe_node')
