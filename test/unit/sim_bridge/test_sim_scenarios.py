"""Scenario files, seeded terrain generation and the ground-truth metrics (no ROS)."""

import itertools
import math
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from sim_bridge.faults import BridgeFaults
from sim_bridge.plant.hexapod import HexapodSimulator
from sim_bridge.metrics import (arc_length_travelled, convex_hull, cycles_per_metre,
                                front_half_outside, points_in_hull, wave_cycles)
from sim_bridge.plant.scenarios import (list_scenarios, load_scenario, peg_grid, random_peg_array,
                                        resolve_scenario_path, rock_pile)
from sim_bridge.plant.simulator import SnakeSimulator
from sim_bridge.plant.terrain import Box, Peg, Sphere

SCENARIOS = Path(__file__).resolve().parents[3] / 'config' / 'scenarios'
FILES = sorted(SCENARIOS.glob('*.yaml'))


def test_the_paper_scenarios_are_there():
    names = {f.stem for f in FILES}
    assert {'fig2_push', 'fig3a_peg_grid', 'fig3b_random_pegs', 'fig5_windows_push',
            'fig6_rock', 'fig7_rock_pile', 'fig9_platform', 'peg_channel'} <= names
    assert list_scenarios() == FILES


@pytest.mark.parametrize('path', FILES, ids=[f.stem for f in FILES])
def test_each_scenario_loads_and_builds_a_simulator(path):
    sc = load_scenario(path)
    assert sc.name == path.stem and sc.robot in ('snake', 'hexapod') and sc.duration > 0
    assert sc.source == path and isinstance(sc.faults, BridgeFaults) and not sc.faults.any
    with sc.make_simulator() as sim:
        assert isinstance(sim, HexapodSimulator if sc.robot == 'hexapod' else SnakeSimulator)
        q0 = np.asarray(sc.config.initial_joint_positions)
        assert np.allclose(sim.joint_state()[0], q0, atol=1e-9)
        sim.set_command(q0)
        sim.step(100)
        pos = sim.link_positions()
        assert np.all(np.isfinite(pos)) and np.all(pos[:, 2] > 0.0)
        # PyBullet's bodies: the ground, the pegs, the obstacles, the platform, the robot.
        platform = getattr(sc.config, 'platform', None) is not None
        assert sim.client.getNumBodies() == \
            2 + len(sc.pegs) + len(sc.config.obstacles) + platform
    if sc.pegs:
        # The snake starts among its pegs and touches none of them.
        assert not front_half_outside(pos, sc.peg_hull())
        centres = np.array([[p.x, p.y] for p in sc.pegs])
        gaps = np.linalg.norm(pos[:, None, :2] - centres[None], axis=2)
        assert gaps.min() > sc.pegs[0].radius + 0.025 - 1e-3


def test_scenario_by_name_and_seed_override():
    assert resolve_scenario_path('fig3b_random_pegs') == SCENARIOS / 'fig3b_random_pegs.yaml'
    with pytest.raises(FileNotFoundError):
        resolve_scenario_path('no_such_scenario')
    a = load_scenario('fig3b_random_pegs')
    b = load_scenario('fig3b_random_pegs', seed=0)
    c = load_scenario('fig3b_random_pegs', seed=5)
    assert a.pegs == b.pegs and a.seed == 0 and c.seed == 5 and c.config.seed == 5
    assert a.pegs != c.pegs
    assert a.stop_when_out_of_pegs and a.duration == 120.0


def _check_gaps(pegs, min_gap):
    for p, q in itertools.combinations(pegs, 2):
        assert math.hypot(p.x - q.x, p.y - q.y) >= p.radius + q.radius + min_gap - 1e-12


def test_random_peg_array_is_seeded_respects_the_gap_keep_out_and_density():
    region, keep = (-1.0, -0.8, 2.0, 0.8), [(0.0, 0.0, 0.4)]
    a = random_peg_array(np.random.default_rng(1), region, 6.0, 0.02, 0.08, keep)
    b = random_peg_array(np.random.default_rng(1), region, 6.0, 0.02, 0.08, keep)
    c = random_peg_array(np.random.default_rng(2), region, 6.0, 0.02, 0.08, keep)
    assert a == b and a != c
    assert len(a) == round(6.0 * 3.0 * 1.6)  # room enough for the full density
    _check_gaps(a, 0.08)
    for p in a:
        assert region[0] <= p.x <= region[2] and region[1] <= p.y <= region[3]
        assert math.hypot(p.x, p.y) >= 0.4 + p.radius
    # Asking for more than the gap rule allows stops short instead of breaking the rule.
    dense = random_peg_array(np.random.default_rng(3), (0, 0, 1, 1), 200.0, 0.02, 0.1)
    assert 0 < len(dense) < 200
    _check_gaps(dense, 0.1)
    with pytest.raises(ValueError):
        random_peg_array(np.random.default_rng(0), (1, 0, 0, 1), 1.0, 0.02, 0.1)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2 ** 31), min_gap=st.floats(0.05, 0.3),
       density=st.floats(1.0, 40.0))
def test_random_pegs_never_closer_than_the_gap(seed, min_gap, density):
    pegs = random_peg_array(np.random.default_rng(seed), (0, 0, 1.5, 1.0), density, 0.02,
                            min_gap, [(0.5, 0.5, 0.2)], max_tries=50)
    _check_gaps(pegs, min_gap)
    assert all(math.hypot(p.x - 0.5, p.y - 0.5) >= 0.22 for p in pegs)


def test_scenario_random_pegs_keep_clear_of_the_start_body():
    sc = load_scenario('fig3b_random_pegs', seed=11)
    _check_gaps(sc.pegs, 0.08)
    assert all(math.hypot(p.x, p.y) >= 0.32 for p in sc.pegs)


def test_peg_grid_and_rock_pile():
    grid = peg_grid((0.0, 1.0), (0.2, 0.3), (4, 3), 0.02, stagger=0.5)
    assert len(grid) == 12 and grid[0] == Peg(0.0, 1.0, 0.02)
    assert grid[5].x == pytest.approx(0.3) and grid[5].y == pytest.approx(1.3)
    a = rock_pile(np.random.default_rng(4), (1.0, 0.0), 0.5, 0.1, 30)
    b = rock_pile(np.random.default_rng(4), (1.0, 0.0), 0.5, 0.1, 30)
    assert a == b and len(a) == 30
    assert {type(r) for r in a} == {Box, Sphere}
    for r in a:
        assert math.hypot(r.position[0] - 1.0, r.position[1]) <= 0.5 + 1e-12
        assert 0.0 <= r.position[2] <= 0.1
    sc1, sc2 = load_scenario('fig7_rock_pile'), load_scenario('fig7_rock_pile', seed=1)
    assert sc1.config.obstacles != sc2.config.obstacles
    assert sc1.config.obstacles == load_scenario('fig7_rock_pile').config.obstacles


def test_fig6_rests_on_the_rock_with_head_and_tail_cantilevered():
    sc = load_scenario('fig6_rock')
    rock = sc.config.obstacles[0]
    assert sc.config.base_position[2] == pytest.approx(rock.top + 0.026 + 5e-4)
    with sc.make_simulator() as sim:
        pos = sim.link_positions()
    over = [abs(x - rock.position[0]) < rock.size[0] / 2 for x in pos[:, 0]]
    assert over[9] and not over[0] and not over[-1] and 4 <= sum(over) <= 12


def test_fig9_platform_under_the_left_feet():
    sc = load_scenario('fig9_platform')
    plat = sc.config.platform
    assert sc.robot == 'hexapod' and plat.start == 2.0 and plat.height == 0.05
    with sc.make_simulator() as sim:
        feet = sim.foot_positions()
    assert all(plat.covers(x, y) for x, y in feet[0::2, :2])
    assert not any(plat.covers(x, y) for x, y in feet[1::2, :2])


@pytest.mark.parametrize('bad', [
    {'robot': 'crab'}, {'robot': 'snake', 'nope': 1},
    {'robot': 'snake', 'terrain': [{'type': 'lava'}]},
    {'robot': 'snake', 'terrain': [{'type': 'pegs', 'pegs': [[0, 0, -1]]}]},
    {'robot': 'snake', 'terrain': [{'type': 'platform'}]},
    {'robot': 'snake', 'start': {'joint_positions': [0.0] * 3}},
    {'robot': 'snake', 'start': {'serpenoid': {}, 'joint_positions': [0.0] * 18}},
    {'robot': 'snake', 'stalls': [{'joint': 'leg1_yaw', 'start': 0}]},
    {'robot': 'hexapod', 'pushes': [{'links': [1], 'start': 0, 'end': 1, 'force': 1}]},
    {'robot': 'hexapod', 'snake': {'friction': 0.1}},
    {'robot': 'snake', 'faults': {'drop_probability': 2.0}},
    {'robot': 'snake', 'sea': {'stiff': 1.0}},
])
def test_bad_scenarios_name_the_problem(bad):
    with pytest.raises(ValueError):
        load_scenario(bad)


def test_convex_hull_and_inside():
    square = [(0, 0), (1, 0), (1, 1), (0, 1), (0.5, 0.5), (0.5, 0.0)]
    hull = convex_hull(square)
    assert len(hull) == 4
    assert np.allclose(hull, [(0, 0), (1, 0), (1, 1), (0, 1)])
    x, y = hull[:, 0], hull[:, 1]
    area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert area == pytest.approx(1.0)  # counter-clockwise
    inside = points_in_hull(np.array([[0.5, 0.5], [1.0, 0.5], [1.1, 0.5], [-0.01, 0.0]]), hull)
    assert inside.tolist() == [True, True, False, False]
    assert len(convex_hull([(0, 0), (1, 1), (2, 2)])) == 2
    assert points_in_hull(np.array([[0.5, 0.5], [0.5, 0.6]]),
                          convex_hull([(0, 0), (1, 1)])).tolist() == [True, False]


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(-5, 5), st.floats(-5, 5)), min_size=3, max_size=40))
def test_hull_contains_its_points(points):
    hull = convex_hull(points)
    assert np.all(points_in_hull(np.array(points), hull, tol=1e-7))


def test_front_half_rule_and_arc_length():
    hull = convex_hull([(0, -1), (2, -1), (2, 1), (0, 1)])
    body = np.zeros((19, 3))
    body[:, 0] = 2.2 - 0.06 * np.arange(19)  # head out, centroid of bodies 0-8 at 1.96
    assert not front_half_outside(body, hull)
    body[:, 0] += 0.1  # centroid at 2.06
    assert front_half_outside(body, hull)
    t = np.linspace(0.0, 2 * np.pi, 2001)
    circle = np.column_stack([np.cos(t), np.sin(t), np.zeros_like(t)])
    assert arc_length_travelled(circle) == pytest.approx(2 * np.pi, rel=1e-5)
    assert arc_length_travelled(circle[:1]) == 0.0
    assert wave_cycles(1.0, 4 * np.pi) == pytest.approx(2.0)
    assert cycles_per_metre(2.0, 0.5) == 4.0 and cycles_per_metre(1.0, 0.0) == math.inf
