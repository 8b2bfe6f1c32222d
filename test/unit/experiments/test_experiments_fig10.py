"""Fig. 10 protocol pieces: the cycles-per-metre metric, the hull rule, the peg array."""

import math

import numpy as np
import pytest
import yaml

from shape_compliance.experiments.figures import fig10
from shape_compliance.experiments.configs import controller_dict, experiment_config
from shape_compliance.experiments.run_spec import HullExit
from shape_compliance.control.factory import build_controller
from sim_bridge.metrics import convex_hull, front_half_outside
from sim_bridge.plant.scenarios import random_peg_array

OMEGA = 1.0
PERIOD = 2 * math.pi / OMEGA


def _samples(duration, rate=50.0):
    return np.arange(int(round(duration * rate)) + 1) / rate


@pytest.mark.parametrize('duration', [20.0, 60.0, 120.0])
def test_steady_travel_with_a_side_to_side_swing(duration):
    # The head swings 0.15 m either side once per period while progressing at 4 cm/s.
    t = _samples(duration)
    v = 0.04
    head = np.stack([v * t, 0.15 * np.sin(OMEGA * t)], axis=1)
    m = fig10.trial_metric(t, head, OMEGA, duration)
    assert m.cycles == pytest.approx(OMEGA * duration / (2 * math.pi))
    # D is the progress, whatever the trial's length; the raw arc length is much longer.
    assert m.distance == pytest.approx(v * duration, rel=0.02)
    assert m.head_arc > 2 * m.distance
    assert m.cycles_per_metre == pytest.approx(OMEGA / (2 * math.pi * v), rel=0.02)


def test_thrashing_in_place_scores_high_and_a_curved_route_counts_its_length():
    t = _samples(60.0)
    thrash = np.stack([0.02 * np.cos(3 * t), 0.2 * np.sin(OMEGA * t)], axis=1)
    m = fig10.trial_metric(t, thrash, OMEGA, 60.0)
    assert m.distance < 0.05
    assert m.cycles_per_metre > 150
    # Progress along a quarter circle of radius 1 m (length pi/2) with a swing on top.
    angle = (math.pi / 2) * t / t[-1]
    route = np.stack([np.sin(angle), 1 - np.cos(angle)], axis=1)
    normal = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    head = route + 0.1 * np.sin(OMEGA * t)[:, None] * normal
    m = fig10.trial_metric(t, head, OMEGA, 60.0)
    assert m.distance == pytest.approx(math.pi / 2, rel=0.03)
    assert m.displacement == pytest.approx(math.sqrt(2), rel=0.1)


def test_a_trial_shorter_than_one_and_a_half_periods_uses_the_displacement():
    t = _samples(5.0)
    head = np.stack([0.1 * t, 0.1 * np.sin(t)], axis=1)
    m = fig10.trial_metric(t, head, OMEGA, 5.0)
    assert m.distance == pytest.approx(np.hypot(0.5, 0.1 * math.sin(5.0)))


def test_front_half_rule():
    hull = convex_hull([[0, 0], [2, 0], [2, 1], [0, 1], [1, 0.5], [1, 0]])
    assert len(hull) == 4
    # A 19-body robot along x: its front half leaves once the centroid of bodies 0-8 does.
    body = np.stack([np.linspace(0, -1.152, 19), np.full(19, 0.5), np.zeros(19)], axis=1)
    assert not front_half_outside(body + [1.0, 0, 0], hull)
    assert not front_half_outside(body + [2.2, 0, 0], hull)   # head out, centroid in
    assert front_half_outside(body + [2.5, 0, 0], hull)


def test_peg_array_of_the_protocol_keeps_its_spacing_rules_and_density():
    cfg = experiment_config('fig10')
    pc = cfg['pegs']
    rng = np.random.default_rng(3)
    body = np.stack([np.linspace(0.4, -0.6, 19), 0.05 * np.sin(np.linspace(0, 9, 19)),
                     np.zeros(19)], axis=1)
    discs = fig10.body_discs(body, 0.025)
    box = (-1.0, 2.0, -0.6, 0.6)
    discs[:, 2] += pc['keep_out_gap']
    pegs = np.array([(p.x, p.y) for p in random_peg_array(
        rng, (box[0], box[2], box[1], box[3]), pc['density'], pc['radius'], pc['min_gap'],
        discs.tolist(), max_tries=pc['max_tries'])])
    gaps = np.hypot(*(pegs[:, None, :] - pegs[None, :, :]).transpose(2, 0, 1))
    np.fill_diagonal(gaps, np.inf)
    assert gaps.min() >= 2 * pc['radius'] + pc['min_gap'] - 1e-12
    to_body = np.hypot(*(pegs[:, None, :] - discs[None, :, :2]).transpose(2, 0, 1))
    assert to_body.min() >= 0.025 + pc['radius'] + pc['keep_out_gap'] - 1e-12
    # The density is reached (random sequential addition stops well short of jamming).
    assert len(pegs) == round(pc['density'] * 3.0 * 1.2)
    assert np.all((pegs[:, 0] >= -1.0) & (pegs[:, 0] <= 2.0) & (np.abs(pegs[:, 1]) <= 0.6))


def test_trial_specs_share_layouts_across_controllers_and_start_on_the_nominal_shape():
    cfg = experiment_config('fig10')
    entries = cfg['controllers'][:3]
    params = [controller_dict(e['config']) for e in entries]
    shapes = [build_controller(p).nominal_command().tolist() for p in params]
    a, b, c = [fig10.trial_spec(e, p, cfg, 7, 0, shapes) for e, p in zip(entries, params)]
    assert a.bridge['pegs'] != '[]'
    # Same seed: the same array for every controller, clear of every start shape.
    assert a.bridge['pegs'] == b.bridge['pegs'] == c.bridge['pegs']
    assert a.bridge['initial_joint_positions'] == pytest.approx(shapes[0])
    assert b.bridge['initial_joint_positions'] == pytest.approx(shapes[1])
    assert a.bridge['base_pose'] != b.bridge['base_pose']   # each shape centred
    assert isinstance(a.stop, HullExit) and len(a.stop.hull) >= 3
    assert a.bridge['snake']['friction_mode'] == 'isotropic'
    assert len(a.bridge['initial_joint_positions']) == 18


def _per(values_by_label):
    # cycles per metre = cycles / distance: a distance of 1 / v gives v (0: a stall, inf).
    return {label: {seed: fig10.TrialMetric(60.0, 1.0, (1.0 / v) if math.isfinite(v) else 0.0,
                                            1.0, 1.0, False)
                    for seed, v in enumerate(values)}
            for label, values in values_by_label.items()}


def test_claims_are_computed_supported_refuted_or_undecided():
    cfg = experiment_config('fig10')
    entries = cfg['controllers']
    rng = np.random.default_rng(0)
    layout = np.exp(rng.normal(1.5, 0.8, 30))       # how hard each layout is
    noise = np.exp(rng.normal(0.0, 0.05, (6, 30)))
    factor = {'Single Amplitude': 4.0, 'Three Windows': 2.0, 'Six Windows': 1.5,
              'Nine Windows': 1.0, 'CPG': 8.0, 'CPG with force': 6.0}
    values = {e['label']: layout * factor[e['label']] * noise[i] for i, e in enumerate(entries)}
    values['Nine Windows'][3] = math.inf          # one stall does not break the statistics
    verdicts = {v.name: v for v in fig10.claims(cfg, _per(values), entries)}
    assert [v.verdict for v in verdicts.values()] == ['supported'] * 3
    chain = verdicts['more windows help (nine < six < three < single)']
    assert [(c.a, c.b) for c in chain.links] == [
        ('Nine Windows', 'Six Windows'), ('Six Windows', 'Three Windows'),
        ('Three Windows', 'Single Amplitude')]
    assert chain.links[0].wins == 29 and chain.links[0].ratio == pytest.approx(1 / 1.5, rel=0.05)
    # The CPG's force made things worse: refuted; six and three windows alike: undecided.
    values['CPG with force'] = values['CPG'] * 1.5
    values['Six Windows'] = layout * 2.0 * noise[2]
    verdicts = {v.name: v for v in fig10.claims(cfg, _per(values), entries)}
    assert verdicts['the force improves the CPG (CPG with force < CPG)'].verdict == \
        'not supported'
    chain = verdicts['more windows help (nine < six < three < single)']
    assert chain.link_verdicts[1] == 'undecided' and chain.verdict == 'undecided'
    # Holm over the eight links: each adjusted p-value is at least its raw one.
    for v in verdicts.values():
        assert all(p >= c.test.p_two_sided for p, c in zip(v.adjusted, v.links))
    # Five layouts cannot decide anything at 0.05 two-sided (the smallest p is 1/16).
    few = {k: v[:5] for k, v in values.items()}
    assert {v.verdict for v in fig10.claims(cfg, _per(few), entries)} == {'undecided'}


def test_the_papers_protocol_puts_every_trial_on_one_board_clear_of_its_jittered_start():
    from sim_bridge.plant.snake import SnakeParams
    cfg = dict(experiment_config('fig10'), board={'seed': 5},
               start={'yaw_jitter': 0.05, 'shift': 0.02})
    entry = cfg['controllers'][3]
    params = controller_dict(entry['config'])
    specs = [fig10.trial_spec(entry, params, cfg, s, 0) for s in (11, 12, 13)]
    assert specs[0].bridge['pegs'] == specs[1].bridge['pegs'] == specs[2].bridge['pegs']
    assert specs[0].bridge['base_pose'] != specs[1].bridge['base_pose']
    # Without a board each seed has its own.
    own = [fig10.trial_spec(entry, params, experiment_config('fig10'), s, 0) for s in (11, 12)]
    assert own[0].bridge['pegs'] != own[1].bridge['pegs']
    snake = SnakeParams()
    pegs = np.asarray(yaml.safe_load(specs[0].bridge['pegs']), dtype=float)
    for seed in (11, 12, 13):
        _, _, body, _, _ = fig10.start_pose(params, np.random.default_rng(seed), cfg)
        discs = fig10.body_discs(body, snake.module_radius)
        gap = np.hypot(pegs[:, None, 0] - discs[None, :, 0], pegs[:, None, 1] -
                       discs[None, :, 1]) - pegs[:, None, 2] - discs[None, :, 2]
        assert gap.min() >= cfg['pegs']['keep_out_gap'] - 1e-9
