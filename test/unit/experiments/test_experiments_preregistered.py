"""The pre-registered Fig. 10 run: its order, resuming, and the verdicts it computes."""

import pytest

from shape_compliance.experiments import preregistered as pr
from shape_compliance.experiments.figures import fig10


def test_the_registration_names_only_controllers_the_experiment_runs():
    reg = pr.registration()
    names = {fig10.entry_name(e) for e in fig10.controller_entries(pr.experiment(reg))}
    ordered = [n for stage in reg['order'] for n in stage['controllers']]
    assert set(ordered) <= names and len(ordered) == len(set(ordered))
    for family in reg['hypotheses']:
        for claim in family['claims']:
            assert {n for link in claim['links'] for n in link} <= set(ordered)
    # Fresh layouts: none of the seeds of docs/results (0-29), the sweeps or the bench (2101-).
    assert len(reg['seeds']) == 30 and min(reg['seeds']) > 2105
    # Every compliant controller's twin runs on the same seed right after it.
    plan = pr.plan(reg)
    assert plan[:4] == [('fig10_nine_windows', 2201), ('fig10_nine_windows_rigid', 2201),
                        ('fig10_nine_windows', 2202), ('fig10_nine_windows_rigid', 2202)]


def _rows(values):
    """CSV rows with cycles per metre `v`: cycles 1 over a distance of 1 / v."""
    return [{'controller': name, 'label': name, 'seed': str(seed), 'duration_s': '60',
             'exited': '0', 'cycles': '1', 'distance_m': repr(1.0 / v), 'head_arc_m': '1',
             'displacement_m': '1', 'cycles_per_metre': repr(v), 'sign_flips': '0'}
            for name, by_seed in values.items() for seed, v in by_seed.items()]


def test_verdicts_decide_complete_links_and_leave_the_rest_incomplete():
    seeds = list(range(10))
    reg = {'seeds': seeds, 'level': 0.05, 'hypotheses': [
        {'family': 'H1', 'claims': [{'name': 'a helps', 'links': [['a', 'a_rigid']]},
                                    {'name': 'b helps', 'links': [['b', 'b_rigid']]},
                                    {'name': 'c helps', 'links': [['c', 'c_rigid']]}]}]}
    values = {'a': {s: 2.0 + 0.01 * s for s in seeds},
              'a_rigid': {s: 4.0 + 0.02 * s for s in seeds},
              'b': {s: 9.0 for s in seeds}, 'b_rigid': {s: 3.0 + 0.1 * s for s in seeds},
              'c': {s: 2.0 for s in seeds[:5]}, 'c_rigid': {s: 3.0 for s in seeds[:5]}}
    rows = _rows(values) + _rows({'a': {99: 1000.0}})      # an unregistered seed: ignored
    links = {h.a: h for h in pr.verdicts(reg, rows)}
    assert links['a'].verdict == 'supported' and links['a'].wins == 10
    assert links['b'].verdict == 'not supported'
    assert links['c'].verdict == 'incomplete' and links['c'].p == 1.0
    # Holm over all three: the exact p of 10 wins is 2 / 1024, times 3 for the first.
    assert links['a'].p == pytest.approx(2 / 1024)
    assert links['a'].adjusted == pytest.approx(3 * 2 / 1024)
    assert pr.claim_verdicts(list(links.values())) == [
        ('H1', 'a helps', 'supported'), ('H1', 'b helps', 'not supported'),
        ('H1', 'c helps', 'incomplete')]
    missing = pr.verdicts(dict(reg, hypotheses=[{'family': 'H2', 'claims': [
        {'name': 'd helps', 'links': [['d', 'd_rigid']]}]}]), rows)
    assert [h.verdict for h in missing] == ['not run']
    assert pr.claim_verdicts(missing) == [('H2', 'd helps', 'not run')]


def test_a_run_appends_each_trial_and_resumes_where_it_stopped(tmp_path):
    reg = {'experiment': 'fig10', 'seeds': [101, 102],
           'set': {'duration': 0.5, 'calibrate_offset': False},
           'order': [{'stage': 1, 'controllers': ['fig10_six_windows',
                                                  'fig10_six_windows_rigid']}],
           'hypotheses': [], 'run_root': str(tmp_path / 'runs')}
    assert pr.run(reg, tmp_path, jobs=1, limit=2, log=lambda _: None) == 2
    rows = pr.read_rows(tmp_path / pr.TRIALS)
    assert [(r['controller'], r['seed']) for r in rows] == [
        ('fig10_six_windows', '101'), ('fig10_six_windows_rigid', '101')]
    assert float(rows[0]['duration_s']) == pytest.approx(0.5, abs=0.02)
    assert pr.run(reg, tmp_path, jobs=1, log=lambda _: None) == 2
    assert pr.run(reg, tmp_path, jobs=1, log=lambda _: None) == 0
    seeds = [r['seed'] for r in pr.read_rows(tmp_path / pr.TRIALS)]
    assert seeds == ['101', '101', '102', '102']
    assert (tmp_path / pr.OFFSETS).exists()
    assert '| Six Windows (`fig10_six_windows`) | 2 |' in pr.report(reg, tmp_path)
    assert (tmp_path / 'fig10_chart.png').stat().st_size > 10_000


def test_classes_keep_the_class_of_a_trial_whose_trace_is_gone(tmp_path):
    reg = {'experiment': 'fig10', 'seeds': [101, 102],
           'set': {'duration': 0.5, 'calibrate_offset': False},
           'order': [{'stage': 1, 'controllers': ['fig10_six_windows']}],
           'hypotheses': [], 'run_root': str(tmp_path / 'runs')}
    pr.run(reg, tmp_path, jobs=1, log=lambda _: None)
    first = pr.classes(reg, tmp_path)
    (tmp_path / 'runs' / 'fig10_six_windows-seed101' / 'trace.npz').unlink()
    assert pr.classes(reg, tmp_path) == first
    text = (tmp_path / 'fig10_classes.csv').read_text().splitlines()
    assert [line.split(',')[:2] for line in text[1:]] == [['fig10_six_windows', '101'],
                                                          ['fig10_six_windows', '102']]
    (tmp_path / 'fig10_classes.csv').unlink()
    assert sum(pr.classes(reg, tmp_path)['fig10_six_windows'].values()) == 1


def test_the_sensitivity_registration_runs_valid_plants_on_fresh_layouts():
    from sim_bridge.plant.sea import SEAParams
    reg = pr.registration('fig10_sensitivity')
    assert reg['points']['default'] == {}
    for sea in reg['points'].values():
        SEAParams(**sea)
        cfg = pr.experiment(dict(reg, set=dict(reg['set'], sea=sea)))
        names = {fig10.entry_name(e) for e in fig10.controller_entries(cfg)}
        assert names == {n for stage in reg['order'] for n in stage['controllers']}
    used = set(pr.registration()['seeds']) | set(range(0, 200)) | set(range(2101, 2106))
    assert not used & set(reg['seeds'])
