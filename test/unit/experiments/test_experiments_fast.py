"""Fast-mode experiments (in process, no ROS): Fig. 2 and Fig. 5 behave as in the paper."""

import csv

import numpy as np
import pytest

from shape_compliance.experiments.figures import fig5
from shape_compliance.experiments.configs import experiment_config
from shape_compliance.experiments.lockstep import physics_steps_per_tick
from shape_compliance.experiments.trace import Trace
from shape_compliance.experiments.runner import main, run_experiment


@pytest.mark.slow
def test_fig2_fast_amplitude_falls_under_the_push_and_recovers(tmp_path):
    rows = run_experiment('fig2', 'fast', output=tmp_path, jobs=1, log=lambda _: None)
    assert rows[0]['check'] == 'PASS', rows
    trace = Trace.load(tmp_path / 'runs' / 'fig2-fast' / 'fig2-v0' / 'trace.npz')
    amplitude = np.hypot(trace.desired[:, 1], trace.desired[:, 2])
    a0 = np.hypot(trace.nominal[:, 1], trace.nominal[:, 2])
    before = trace.t < 1.0
    during = (trace.t > 2.0) & (trace.t < 3.5)
    late = trace.t > 6.0
    assert np.allclose(amplitude[before], a0[before], rtol=0.01)
    assert np.all(amplitude[during] < 0.9 * a0[during])
    assert np.allclose(amplitude[late], a0[late], rtol=0.05)
    assert (tmp_path / 'fig2_fast.png').stat().st_size > 10_000
    with open(tmp_path / 'results.csv', newline='') as handle:
        table = list(csv.DictReader(handle))
    assert [(r['experiment'], r['mode']) for r in table] == [('fig2', 'fast')]
    assert 'fig2' in (tmp_path / 'results.md').read_text()


@pytest.mark.slow
def test_fig5_fast_pushed_windows_fall_and_recover(tmp_path):
    rows = run_experiment('fig5', 'fast', output=tmp_path, jobs=1, log=lambda _: None)
    assert rows[0]['check'] == 'PASS', rows
    trace = Trace.load(tmp_path / 'runs' / 'fig5-fast' / 'fig5-v0' / 'trace.npz')
    cfg = experiment_config('fig5')
    result = fig5.analyse(trace, cfg, fig5.specs(cfg, 0, 1)[0])
    # 2-5 s: head and middle windows fall, the tail window does not; 6-8 s: middle and tail.
    assert result.drops[0, 0] > 0.1 and result.drops[0, 1] > 0.1
    assert abs(result.drops[0, 2]) < 0.03
    assert result.drops[1, 1] > 0.1 and result.drops[1, 2] > 0.1
    assert abs(result.drops[1, 0]) < 0.05
    # Recovered before the next push and at the end.
    assert np.all(result.recovered < 0.05)
    assert (tmp_path / 'fig5_fast.png').stat().st_size < 200_000


def test_rerun_replaces_its_row_and_cli_rejects_unknown_names(tmp_path, capsys):
    from shape_compliance.experiments import results
    results.update(tmp_path, [{'experiment': 'fig5', 'mode': 'fast', 'variant': 'v',
                               'value': '1'}])
    results.update(tmp_path, [{'experiment': 'fig2', 'mode': 'fast', 'variant': 'v',
                               'value': '2'},
                              {'experiment': 'fig5', 'mode': 'fast', 'variant': 'v',
                               'value': '3'}])
    with open(tmp_path / 'results.csv', newline='') as handle:
        table = list(csv.DictReader(handle))
    assert [(r['experiment'], r['value']) for r in table] == [('fig2', '2'), ('fig5', '3')]
    with pytest.raises(SystemExit):
        main(['fig3'])
    assert 'invalid choice' in capsys.readouterr().err


def test_a_control_rate_that_is_not_whole_physics_steps_is_refused(tmp_path, capsys):
    assert physics_steps_per_tick(1000.0, 200.0) == 5
    assert physics_steps_per_tick(500.0, 250.0) == 2
    # 500/200 Hz would have run the controller at 250 Hz, silently; refused before any run
    # (before Fig. 10's calibration, which used to fail each of its runs alone).
    assert main(['fig10', '--set', 'physics_rate=500', '--set', 'control_rate=200',
                 '--set', 'duration=0.5', '--output', str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert err.startswith('error: fig10: run ') and 'failed' not in err
    assert 'control_rate 200 Hz is not physics_rate 500 Hz divided by a whole number' in err
    # A scenario's physics rate is checked the same way.
    assert main(['fig2', '--set', 'control_rate=300', '--set', 'duration=0.5',
                 '--output', str(tmp_path)]) == 1
    assert 'control_rate 300 Hz is not physics_rate 1000 Hz' in capsys.readouterr().err
    with pytest.raises(ValueError):
        physics_steps_per_tick(200.0, 1000.0)


@pytest.mark.slow
def test_fig9_fast_anti_compliance_lowers_the_raised_side(tmp_path):
    overrides = {'duration': 4.0, 'settle_after': 3.0,
                 'variants': [{'label': 'anti-compliant'},
                              {'label': 'no compliance', 'open_loop': True}]}
    rows = run_experiment('fig9', 'fast', output=tmp_path, jobs=1, overrides=overrides,
                          log=lambda _: None)
    assert [r['variant'] for r in rows] == ['anti-compliant', 'no compliance']
    assert rows[0]['check'] in ('PASS', 'FAIL') and 'F_g calibrated' in rows[0]['details']
    assert 'change of J^T tau_ext per leg [' in rows[0]['details']
    runs = tmp_path / 'runs' / 'fig9-fast'
    comp = Trace.load(runs / 'fig9-v0' / 'trace.npz')
    rigid = Trace.load(runs / 'fig9-v1' / 'trace.npz')
    before, after = comp.t < 1.9, comp.t > 3.0
    # F_g cancels the stance load: no shape force before the platform moves.
    assert np.all(np.abs(comp.shape_force[before & (comp.t > 1.0)]) < 0.02)
    # Raised left feet (legs 1, 3, 5) unload the left legs: anti-compliance lowers the left
    # amplitudes and raises the right ones, the sense that levels the body.
    force = comp.shape_force[after].mean(axis=0)
    assert np.all(force[0::2] < 0) and np.all(force[1::2] > 0)
    sigma = comp.desired[after].mean(axis=0)
    assert np.all(sigma[0::2] < sigma[1::2])
    # The open-loop stance holds the nominal shape.
    assert np.allclose(rigid.desired, rigid.nominal)
    assert (tmp_path / 'fig9_fast.png').stat().st_size > 10_000


def test_fig9_takes_the_rise_from_its_scenario(tmp_path):
    """The platform's times are the scenario's: one file says them, the figure follows."""
    import yaml
    from shape_compliance.experiments.figures import fig9
    from sim_bridge.plant.scenarios import resolve_scenario_path
    cfg = experiment_config('fig9')
    assert fig9.rise(cfg) == (2.0, 2.3)
    source = resolve_scenario_path(cfg['scenario'])
    data = yaml.safe_load(source.read_text())
    data['terrain'][0].update(start=1.2, end=1.4)
    data['start']['controller_config'] = str(source.parent / data['start']['controller_config'])
    moved = tmp_path / 'moved.yaml'
    moved.write_text(yaml.safe_dump(data))
    cfg = dict(cfg, scenario=str(moved))
    assert fig9.rise(cfg) == (1.2, 1.4)
    assert fig9.calibration_spec(cfg, 0).duration == pytest.approx(1.15)
    data['terrain'] = []
    moved.write_text(yaml.safe_dump(data))
    with pytest.raises(ValueError, match='has no platform'):
        fig9.rise(cfg)


def test_an_experiment_reruns_on_another_plant():
    """The experiment key 'sea' reaches the simulator of every run, fast and nodes mode."""
    from shape_compliance.experiments.figures import fig10
    from shape_compliance.experiments.configs import controller_dict
    from shape_compliance.experiments.lockstep import make_simulator
    from shape_compliance.experiments.run_spec import scenario_specs
    from sim_bridge.plant_config import plant_from_parameters
    cfg = dict(experiment_config('fig6'), sea={'control_strategy': 'motor_servo',
                                               'stiffness': 7.0})
    spec = scenario_specs('fig6', cfg, seed=0)[0]
    assert spec.bridge['sea'] == cfg['sea']
    sim = make_simulator(spec)
    try:
        assert sim.sea.params.control_strategy == 'motor_servo'
        assert np.all(sim.sea.stiffness == 7.0)
    finally:
        sim.close()
    plain = make_simulator(scenario_specs('fig6', experiment_config('fig6'), seed=0)[0])
    try:
        assert plain.sea.params.control_strategy == 'strategy3'
    finally:
        plain.close()
    cfg10 = dict(experiment_config('fig10'), sea={'stiffness': 23.0})
    entry = cfg10['controllers'][0]
    trial = fig10.trial_spec(entry, controller_dict(entry['config']), cfg10, seed=0, index=0)
    assert plant_from_parameters(trial.bridge).config.sea.stiffness == 23.0
    calibration = fig10.calibration_spec(entry, controller_dict(entry['config']), cfg10)
    assert calibration.bridge['sea'] == {'stiffness': 23.0}
    with pytest.raises(ValueError, match='sea'):
        scenario_specs('fig6', dict(cfg, sea=7.0), seed=0)


def test_every_experiment_is_a_figure_module_and_specs_are_checked():
    import importlib

    from shape_compliance.experiments.figure import FigureModule
    from shape_compliance.experiments.run_spec import RunSpec
    from shape_compliance.experiments.runner import EXPERIMENTS
    for name in EXPERIMENTS:
        module = importlib.import_module(f'shape_compliance.experiments.figures.{name}')
        assert isinstance(module, FigureModule), name
        specs = module.specs(experiment_config(name), 0, 1)
        assert specs and all(isinstance(s, RunSpec) for s in specs), name
    with pytest.raises(ValueError, match='unknown simulator'):
        RunSpec('x', 'v', {}, 1.0, sim='hexapod_on_the_moon')
    with pytest.raises(ValueError, match='duration'):
        RunSpec('x', 'v', {}, 0.0)
