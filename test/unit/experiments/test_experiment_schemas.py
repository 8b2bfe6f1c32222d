"""The experiment files against their schemas: every key known, a misspelt one named."""

import shutil

import pytest

from shape_compliance.experiments import configs
from shape_compliance.experiments.configs import experiment_config, experiment_schema
from shape_compliance.experiments.runner import EXPERIMENTS, main
from shape_compliance.params.schema import ParameterError, ParameterSchema, REQUIRED
from shape_compliance.ros_common.resources import config_dir


@pytest.mark.parametrize('name', EXPERIMENTS)
def test_every_experiment_file_is_complete_under_its_schema(name):
    cfg = experiment_config(name)
    schema = experiment_schema(name)
    for key in schema.names():
        node = cfg
        for part in key.split('.'):
            node = node[part]
    # Nothing of the file is lost on the way: every value in it is in the result as written.
    import yaml
    raw = yaml.safe_load((config_dir() / 'experiments' / f'{name}.yaml').read_text())
    for key, value in raw.items():
        if isinstance(value, dict) and key not in schema:
            assert {k: cfg[key][k] for k in value} == value
        else:
            assert cfg[key] == value


def test_a_misspelt_key_in_set_is_an_error_that_names_it(capsys):
    assert main(['fig2', '--set', 'contol_rate=100', '--output', '/nonexistent']) == 1
    err = capsys.readouterr().err
    assert "key 'contol_rate': unknown key; did you mean 'control_rate'?" in err
    with pytest.raises(ValueError, match=r"key 'pegs\.densty': unknown key; did you mean "
                                         r"'pegs\.density'\?"):
        experiment_config('fig10', {'pegs.densty': 20.0})


def test_a_misspelt_key_in_the_file_is_an_error_that_names_it(tmp_path, monkeypatch):
    shutil.copytree(config_dir() / 'experiments', tmp_path / 'experiments')
    path = tmp_path / 'experiments' / 'fig5.yaml'
    path.write_text(path.read_text().replace('control_rate:', 'contrl_rate:'))
    monkeypatch.setattr(configs, 'config_dir', lambda: tmp_path)
    with pytest.raises(ValueError, match=r"experiment fig5 \(fig5\.yaml\): key 'contrl_rate': "
                                         r"unknown key; did you mean 'control_rate'\?"):
        experiment_config('fig5')
    # A key left out takes its schema default; one that must be given is named.
    path.write_text(path.read_text().replace('contrl_rate:', '# contrl_rate:'))
    assert experiment_config('fig5')['pose_rate'] == 50.0
    path.write_text(path.read_text().replace('\nscenario:', '\n# scenario:'))
    with pytest.raises(ValueError, match=r"key 'scenario': must be given"):
        experiment_config('fig5')


def test_bad_values_and_dotted_overrides():
    with pytest.raises(ValueError, match=r"key 'trials': must be >= 1, got 0"):
        experiment_config('fig10', {'trials': 0})
    with pytest.raises(ValueError, match=r"key 'statistics': must be a mapping"):
        experiment_config('fig10', {'statistics': 3})
    with pytest.raises(ValueError, match=r"key 'engine': must be one of"):
        experiment_config('fig2', {'engine': 'bullet'})
    cfg = experiment_config('fig10', {'pegs.density': 20, 'sea': {'stiffness': 7.0}})
    assert cfg['pegs']['density'] == 20.0 and cfg['pegs']['radius'] == 0.02
    assert cfg['sea'] == {'stiffness': 7.0}   # a yaml value is taken whole


def test_complete_nests_defaults_and_requires():
    schema = ParameterSchema.from_mapping({'x': {
        'a': {'type': 'double', 'description': 'must be given'},
        'g': {'b': {'type': 'int', 'default_value': 2}, 'c': {'type': 'bool',
                                                              'default_value': True}},
        'y': {'type': 'yaml', 'default_value': None}}})
    assert schema.spec('a').default is REQUIRED and 'a' not in schema.defaults()
    assert schema.complete({'a': 1, 'g': None}) == {'a': 1.0, 'g': {'b': 2, 'c': True},
                                                    'y': None}
    assert schema.complete({'a': 1.5, 'g': {'b': 3}, 'y': [{'k': 1}]}) == {
        'a': 1.5, 'g': {'b': 3, 'c': True}, 'y': [{'k': 1}]}
    with pytest.raises(ParameterError, match="'a': must be given"):
        schema.complete({})
    with pytest.raises(ParameterError, match="'g.x': unknown parameter"):
        schema.complete({'a': 1.0, 'g': {'x': 1}})
