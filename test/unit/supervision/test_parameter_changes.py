"""The rule for parameter changes while the controller runs, alone."""

from shape_compliance.params.configuration import SCHEMA
from shape_compliance.params.files import read_parameter_file
from shape_compliance.supervision.parameter_changes import ParameterChanges


def _changes(trigger='timer'):
    shipped = read_parameter_file('config/controllers/fig2_whole_body.yaml')
    return ParameterChanges({**SCHEMA.defaults(), **shipped}, trigger)


def test_bad_values_and_controllers_that_cannot_be_built_are_refused_naming_them():
    rule = _changes()
    assert 'stiffness' in rule.refusal({'stiffness': [-1.0]})
    assert 'mass' in rule.refusal({'mass': [1.0, 2.0, 3.0, 4.0]})
    assert rule.refusal({'stiffness': [40.0]}) is None
    assert rule.config['stiffness'] != [40.0]          # judged, not taken


def test_the_rate_is_fixed_under_a_timer_but_follows_the_joint_states():
    assert _changes('timer').refusal({'rate': 500.0}) == \
        "rate is fixed while the loop runs (trigger 'timer')"
    assert _changes('feedback').refusal({'rate': 500.0}) is None


def test_taken_changes_are_in_force_and_say_whether_a_ramp_follows():
    rule = _changes()
    assert rule.take({'stiffness': [40.0], 'watchdog_action': 'hold'}) == {
        'stiffness': [40.0], 'watchdog_action': 'hold'}
    assert rule.config['stiffness'] == [40.0] and rule.config['watchdog_action'] == 'hold'
    assert ParameterChanges.rebuilds({'stiffness': [40.0]})
    assert not ParameterChanges.rebuilds({'watchdog_action': 'hold', 'max_amplitude': 1.0})
    assert rule.take({}) == {}
