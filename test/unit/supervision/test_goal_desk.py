"""The goal desk alone: goals judged, set when accepted, counted and logged when refused."""

import threading

import pytest

from shape_compliance.params.configuration import SCHEMA
from shape_compliance.control.factory import build_controller
from shape_compliance.params.files import read_parameter_file
from shape_compliance.supervision.goal_desk import GoalDesk
from shape_compliance.supervision.goal_envelope import GoalCode, GoalEnvelope
from shape_compliance.supervision.keyed_goal import GoalKeys


@pytest.fixture
def desk():
    config = {**SCHEMA.defaults(), **read_parameter_file('config/controllers/fig5_windows.yaml')}
    controller = build_controller(config)
    family = config['shape_family']
    keys = GoalKeys.for_shape(family, controller.shape)
    lines = []
    desk = GoalDesk(controller, family, keys,
                    lambda: GoalEnvelope.from_parameters(config, family,
                                                         controller.shape.n_windows, 1.57, 6.0),
                    threading.Lock(), lambda level, line: lines.append((level, line)))
    return desk, controller, lines


def test_an_accepted_keyed_goal_becomes_the_target_and_is_in_force(desk):
    desk, controller, lines = desk
    verdict = desk.take_keyed('', ['A2'], [0.3])
    assert verdict.accepted and controller.gait.target.window_amplitudes[1] == 0.3
    names, values = desk.in_force()
    assert dict(zip(names, values))['A2'] == 0.3
    assert lines[-1][0] == 'info' and 'gait goal' in lines[-1][1]
    assert desk.rejected == 0


def test_refused_goals_are_counted_logged_and_leave_the_target(desk):
    desk, controller, lines = desk
    before = controller.gait.target
    unknown = desk.take_keyed('', ['phi1'], [0.1])
    assert unknown.code == GoalCode.UNKNOWN_NAME and 'A1' in unknown.reason
    assert desk.take_keyed('', ['A3'], [5.0]).code == GoalCode.AMPLITUDE
    assert not desk.take_keyed('serpenoid', ['A1'], [0.5]).accepted
    assert controller.gait.target == before
    assert desk.rejected == 3 and [level for level, _ in lines] == ['warning'] * 3
    # A check sets nothing and counts nothing.
    assert desk.check(desk.gait_goal(0.0, 9.0, 1.5, 0.5, ())) != ''
    assert desk.rejected == 3 and controller.gait.target == before


def test_a_version_one_goal_keeps_the_twists_in_force(desk):
    desk, controller, _ = desk
    goal = desk.gait_goal(0.1, 0.6, 1.5, 0.5, (0.5, 0.6, 0.7))
    assert goal.window_twists == controller.gait.target.window_twists
    assert desk.take(goal).accepted and controller.gait.target == goal
