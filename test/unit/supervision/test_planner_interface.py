"""Planner interface v2: keyed goals, reason codes, and the family names the messages document.

The rules (which names a shape takes, how a keyed goal merges onto the goal in force, the
envelope's codes) are tested in-process on controllers built from the paper's configs; one
test runs the controller node and answers SetGait and ShapeGoal over ROS.
"""

import math
from pathlib import Path
import re

import numpy as np
import pytest

from shape_compliance.params.configuration import SCHEMA
from shape_compliance.experiments.configs import controller_dict
from shape_compliance.control.factory import build_controller
from shape_compliance.control.families import CPG_FAMILIES, SHAPE_FAMILIES
from shape_compliance.gait import GaitParameters
from shape_compliance.supervision.goal_envelope import GoalCode, GoalEnvelope, Verdict
from shape_compliance.supervision.keyed_goal import GAIT_KEYS, GoalKeys

MSG_DEFS = Path(__file__).resolve().parent.parent.parent.parent / 'msg_defs'


def _keys_and_envelope(name, overrides=None):
    params = controller_dict(name, overrides)
    controller = build_controller(params)
    shape = controller.shape
    family = params['shape_family']
    keys = GoalKeys.for_shape(family, shape)
    limits = controller.limits
    envelope = GoalEnvelope.from_parameters(
        {'max_amplitude': 1.2, 'max_offset': 0.8, 'max_spatial_frequency': 4.0,
         'max_temporal_frequency': 3.0}, family, len(keys.amplitude_names),
        float(np.min(limits.position_upper)), float(limits.velocity), len(keys.twist_names))
    return controller, keys, envelope


@pytest.mark.parametrize('name, extra', [
    ('fig2_whole_body', ()),
    ('fig5_windows', ('A1', 'A2', 'A3')),
    ('fig6_torsional', ('A1', 'A2', 'A3', 'phi1', 'phi2', 'phi3')),
    ('fig9_hexapod', tuple(f'leg{i}' for i in range(1, 7))),
    ('fig10_cpg', tuple(f'r{i}' for i in range(1, 10))),
])
def test_each_family_takes_the_gait_and_its_shape_state_names(name, extra):
    controller, keys, _ = _keys_and_envelope(name)
    assert keys.names == GAIT_KEYS + extra
    # Keyed like ShapeState: the shape's own names are among them where they are set.
    if controller.shape.n_windows and name != 'fig2_whole_body':
        assert set(controller.shape.names) <= set(keys.names)


def test_the_keys_are_what_the_shape_function_declares():
    # A new family names its goal keys in its shape function, nowhere else: the envelope and
    # the keyed goals follow from them.
    from shape_compliance.shapes.serpenoid import Serpenoid

    class Bands(Serpenoid):
        family = 'bands'

        def goal_keys(self):
            return ('B1', 'B2'), ('t1', 't2')

    shape = Bands(np.linspace(0.0, 2.0 * math.pi, 8), 1.5)
    keys = GoalKeys.for_shape('bands', shape)
    assert keys.names == GAIT_KEYS + ('B1', 'B2', 't1', 't2')
    goal = keys.apply(GaitParameters(0.0, 0.5, 1.5, 1.0), ['B2', 't1'], [0.3, 0.2])
    assert goal.window_amplitudes == (0.5, 0.3) and goal.window_twists == (0.2, 0.0)
    envelope = GoalEnvelope('bands', 2, 1.2, 0.8, 4.0, 3.0, 1.57, 6.0, n_twists=2)
    assert envelope.evaluate(goal).accepted
    assert envelope.evaluate(goal.__class__(0.0, 0.5, 1.5, 1.0, (0.5, 0.3), (0.1,))).code \
        == GoalCode.WINDOW_COUNT


def test_a_keyed_goal_changes_what_it_names_and_keeps_the_rest():
    _, keys, envelope = _keys_and_envelope('fig5_windows')
    base = GaitParameters(0.1, 1.0, 1.5, 0.0)
    goal = keys.apply(base, ['A2'], [0.3])
    assert goal == GaitParameters(0.1, 1.0, 1.5, 0.0, (1.0, 0.3, 1.0))
    goal = keys.apply(goal, ['A1', 'temporal_frequency'], [0.5, 0.4])
    assert goal == GaitParameters(0.1, 1.0, 1.5, 0.4, (0.5, 0.3, 1.0))
    assert envelope.evaluate(goal).accepted
    # `amplitude` alone puts every window on it again, as a GaitGoal without windows does.
    assert keys.apply(goal, ['amplitude'], [0.7]).window_amplitudes == ()


@pytest.mark.parametrize('names, values, code, words', [
    (['A1'], [0.3, 0.4], GoalCode.MALFORMED, '1 names for 2 values'),
    (['A1', 'A1'], [0.3, 0.4], GoalCode.MALFORMED, "'A1' given twice"),
    (['phi1'], [0.3], GoalCode.UNKNOWN_NAME, "no goal parameter 'phi1'"),
    (['A2'], [math.nan], GoalCode.NON_FINITE, 'non-finite'),
    (['A2'], [1.5], GoalCode.AMPLITUDE, 'window amplitudes'),
    (['amplitude'], [-0.1], GoalCode.AMPLITUDE, 'amplitude -0.1'),
    (['offset'], [0.9], GoalCode.OFFSET, '|offset|'),
    (['offset', 'A1'], [0.7, 1.0], GoalCode.POSITION_LIMIT, 'joint limit'),
    (['spatial_frequency'], [0.0], GoalCode.SPATIAL_FREQUENCY, 'spatial_frequency'),
    (['temporal_frequency'], [3.5], GoalCode.TEMPORAL_FREQUENCY, 'temporal_frequency'),
    (['temporal_frequency', 'A3'], [2.9, 1.2], GoalCode.VELOCITY_LIMIT, 'velocity limit'),
])
def test_malformed_and_out_of_envelope_goals_get_their_code(names, values, code, words):
    _, keys, envelope = _keys_and_envelope('fig5_windows', {'joint_velocity_limit': 3.0})
    goal = keys.apply(GaitParameters(0.0, 1.0, 1.5, 0.0), names, values)
    verdict = goal if isinstance(goal, Verdict) else envelope.evaluate(goal)
    assert verdict.code == code and words in verdict.reason, verdict


def test_the_envelope_codes_other_families_and_twists():
    _, keys, envelope = _keys_and_envelope('fig6_torsional')
    base = GaitParameters(0.0, 1.0, 1.5, 0.0)
    assert envelope.evaluate(base, 'torsional').code == GoalCode.WRONG_FAMILY
    assert envelope.evaluate(keys.apply(base, ['phi2'], [3.5])).code == GoalCode.TWIST
    wrong = GaitParameters(0.0, 1.0, 1.5, 0.0, window_twists=(0.1, 0.2))
    assert envelope.evaluate(wrong).code == GoalCode.WINDOW_COUNT
    _, _, windows = _keys_and_envelope('fig5_windows')
    twisted = GaitParameters(0.0, 1.0, 1.5, 0.0, window_twists=(0.1, 0.2, 0.3))
    assert windows.evaluate(twisted).code == GoalCode.UNKNOWN_NAME


def test_a_twist_goal_ramps_the_torsional_nominal_shape():
    controller, keys, envelope = _keys_and_envelope('fig6_torsional')
    controller.start_from(controller.nominal_command())
    goal = keys.apply(controller.gait.target, ['phi1', 'phi3'], [-0.2, 0.3])
    assert envelope.evaluate(goal).accepted
    controller.set_goal(goal)
    rate = controller.gait.rates.amplitude
    dt = 0.005
    out = controller.step(dt, None)
    np.testing.assert_allclose(out.nominal, [-rate * dt, 0.0, rate * dt], atol=1e-12)
    for _ in range(int(1.0 / dt)):
        out = controller.step(dt, None)
    np.testing.assert_allclose(out.nominal, [-0.2, 0.0, 0.3], atol=1e-12)
    # With no force the desired shape follows the twists, and the command leaves the plane.
    np.testing.assert_allclose(out.desired, out.nominal, atol=0.05)
    assert np.max(np.abs(out.command[1::2])) > 0.1
    # A goal that names no twist keeps them; GaitParameters carries them along.
    again = keys.apply(controller.gait.target, ['amplitude'], [0.8])
    assert again.window_twists == (-0.2, 0.0, 0.3)
    assert keys.keyed(again)[0] == GAIT_KEYS + ('phi1', 'phi2', 'phi3')


def test_the_reason_codes_of_the_message_are_the_envelopes():
    text = (MSG_DEFS / 'msg' / 'GaitGoalStatus.msg').read_text()
    constants = dict(re.findall(r'^uint8 ([A-Z_]+) = (\d+)', text, re.MULTILINE))
    assert {k: int(v) for k, v in constants.items()} == {c.name: c.value for c in GoalCode}
    from shape_compliance_msgs.msg import GaitGoalStatus
    assert all(getattr(GaitGoalStatus, c.name) == c.value for c in GoalCode)


def _comment_blocks(text):
    """Runs of consecutive comment text (whole-line and trailing), one string each."""
    blocks, block = [], []
    for line in text.splitlines():
        _, hash_, comment = line.partition('#')
        if hash_:
            block.append(comment)
        elif block:
            blocks.append(' '.join(block))
            block = []
    if block:
        blocks.append(' '.join(block))
    return blocks


def documented_family_names(text):
    """Every single-quoted name in a comment block that speaks of shape families."""
    names = []
    for block in _comment_blocks(text):
        if re.search(r'famil(y|ies)', block):
            names += re.findall(r"'([A-Za-z_][A-Za-z0-9_]*)'", block)
    return names


def test_the_family_name_reader_catches_the_old_names():
    old = ("# Shape family the goal is meant for ('serpenoid', 'windows', 'torsional',\n"
           "# 'hexapod', 'cpg', 'learned').\nstring shape_family\n")
    assert documented_family_names(old) == ['serpenoid', 'windows', 'torsional', 'hexapod',
                                            'cpg', 'learned']


def test_every_family_name_a_message_documents_is_accepted_by_the_controller():
    accepted = set(SCHEMA.spec('shape_family').choices)
    assert accepted == set(SHAPE_FAMILIES) | set(CPG_FAMILIES)
    files = sorted(MSG_DEFS.glob('msg/*.msg')) + sorted(MSG_DEFS.glob('srv/*.srv'))
    assert any(f.suffix == '.srv' for f in files)
    documented = {f.name: documented_family_names(f.read_text()) for f in files}
    wrong = {f: sorted(set(n) - accepted) for f, n in documented.items() if set(n) - accepted}
    assert not wrong, f'family names the controller rejects: {wrong}'
    # GaitGoal and ShapeGoal each name every family.
    for name in ('GaitGoal.msg', 'ShapeGoal.msg'):
        assert set(documented[name]) == accepted, name
