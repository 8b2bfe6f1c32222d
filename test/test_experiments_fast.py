"""Fast-mode experiments (in process, no ROS): Fig. 2 and Fig. 5 behave as in the paper."""

import csv

import numpy as np
import pytest

from shape_compliance.experiments import fig5
from shape_compliance.experiments.common import experiment_config, Trace
from shape_compliance.experiments.runner import main, run_experiment


@pytest.mark.slow
def test_fig2_fast_amplitude_falls_under_the_push_and_recovers(tmp_path):
    rows = run_experiment('fig2', 'fast', output=tmp_path, jobs=1, log=lambda _: None)
    assert rows[0]['check'] == 'PASS', rows
    trace = Trace.load(tmp_path / 'runs' / 'fig2-fast' / 'fig2-00' / 'trace.npz')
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
    trace = Trace.load(tmp_path / 'runs' / 'fig5-fast' / 'fig5-00' / 'trace.npz')
    result = fig5.analyse(trace, experiment_config('fig5'))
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
