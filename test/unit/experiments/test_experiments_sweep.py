"""Sweeps: the grid, resuming, and the same rows in-process and on a Dask cluster."""

import csv
import io
import os
import signal

import pytest
from same_computation import assert_same_rows

from shape_compliance.experiments import sweep
from shape_compliance.experiments.cluster import client, DaskExecutor
from shape_compliance.experiments.configs import apply_overrides
from shape_compliance.experiments.executor import Executor

# A Fig. 10 point that costs a few seconds: one controller, no calibration, short trials.
BASE = {'duration': 1.5, 'calibrate_offset': False, 'only': 'fig10_nine_windows',
        'rigid_twins': False}
GRID = {'compliance_scale': [0.5, 2.0]}
TRIALS = 3


def test_grid_forms_points_and_dotted_keys():
    grid = sweep.parse_grid(["compliance_scale=[0.5, 1]", "sea={stiffness: [7, 23]}",
                             "pegs.density=[20]"])
    assert grid == {'compliance_scale': [0.5, 1], 'sea.stiffness': [7, 23],
                    'pegs.density': [20]}
    pts = sweep.points(grid)
    assert len(pts) == 4 and pts[1] == {'compliance_scale': 0.5, 'sea.stiffness': 23,
                                        'pegs.density': 20}
    cfg = {'pegs': {'density': 30.0, 'radius': 0.02}, 'compliance_scale': 1.0}
    out = apply_overrides(cfg, pts[1])
    assert out['pegs'] == {'density': 20, 'radius': 0.02} and out['sea'] == {'stiffness': 23}
    assert cfg['pegs']['density'] == 30.0     # the config itself is left alone
    for bad in ('compliance_scale', 'compliance_scale=0.5', 'sea={stiffness: 7}'):
        with pytest.raises(ValueError):
            sweep.parse_grid([bad])
    with pytest.raises(ValueError):
        apply_overrides({'pegs': 3}, {'pegs.density': 1})


def _in_process(mode, run_root, label):
    return Executor(mode, 1, run_root, label)


@pytest.fixture(scope='module')
def reference(tmp_path_factory):
    """The sweep run in this process, once: its rows and the results file's text."""
    out = tmp_path_factory.mktemp('sweep_inprocess')
    rows = sweep.run_sweep('fig10', GRID, TRIALS, 0, out, BASE, _in_process, log=lambda _: None)
    return rows, (out / 'sweep_fig10.csv').read_text()


def test_in_process_sweep_rows_resume_and_plot(reference, tmp_path):
    rows, text = reference
    assert [r['compliance_scale'] for r in rows] == ['0.5', '2.0']
    assert all(r['variant'] == 'Nine Windows' and r['layouts'] == str(TRIALS) for r in rows)
    for r in rows:
        assert float(r['median_low']) <= float(r['median']) <= float(r['median_high'])
        assert 0.0 <= float(r['event_low']) <= float(r['event_high']) <= 1.0
    # Resume: a file holding the first point makes the sweep run only the second.
    first = text.splitlines()[:2]
    (tmp_path / 'sweep_fig10.csv').write_text('\n'.join(first) + '\n')
    ran = []

    def counting(mode, run_root, label):
        ran.append(label)
        return Executor(mode, 1, run_root, label)

    again = sweep.run_sweep('fig10', GRID, TRIALS, 0, tmp_path, BASE, counting,
                            log=lambda _: None)
    assert len(ran) == 1
    assert again == rows
    assert (tmp_path / 'sweep_fig10.csv').read_text() == text
    assert (tmp_path / 'sweep_fig10.png').stat().st_size > 10_000


def test_two_worker_dask_cluster_gives_the_in_process_rows(reference, tmp_path):
    rows, text = reference
    with client(workers=2) as c:
        assert len(c.scheduler_info()['workers']) == 2

        def on_cluster(mode, run_root, label):
            return DaskExecutor(c, mode, run_root, label, timeout=600)

        got = sweep.run_sweep('fig10', GRID, TRIALS, 0, tmp_path, BASE, on_cluster,
                              log=lambda _: None)
    # Computed in other processes: the same rows up to rounding.
    assert_same_rows(got, rows)
    assert_same_rows(_csv_rows(tmp_path / 'sweep_fig10.csv'), _csv_rows(text))
    # The traces were written here, by the client.
    assert len(list((tmp_path / 'runs').rglob('trace.npz'))) == len(GRID['compliance_scale']) \
        * TRIALS


class _KillAfterFirstResult(DaskExecutor):
    """Kills a busy worker once the first trial's result has arrived (once per test)."""

    killed = []

    def _done(self, i, spec, trace, error, out, bar):
        super()._done(i, spec, trace, error, out, bar)
        if self.killed:
            return
        pids = self.client.run(os.getpid)
        busy = [addr for addr, keys in self.client.processing().items() if keys]
        assert busy, 'no worker holds a trial after the first result'
        self.killed.append(pids[busy[0]])
        os.kill(pids[busy[0]], signal.SIGKILL)


def test_a_worker_killed_mid_run_has_its_trials_rerun(reference, tmp_path):
    rows, text = reference
    with client(workers=2) as c:
        def killing(mode, run_root, label):
            return _KillAfterFirstResult(c, mode, run_root, label, timeout=600)

        got = sweep.run_sweep('fig10', GRID, TRIALS, 0, tmp_path, BASE, killing,
                              log=lambda _: None)
        # The nanny replaced the killed worker process.
        c.wait_for_workers(2, timeout=120)
        assert _KillAfterFirstResult.killed[0] not in c.run(os.getpid).values()
    assert len(_KillAfterFirstResult.killed) == 1
    assert_same_rows(got, rows)
    assert_same_rows(_csv_rows(tmp_path / 'sweep_fig10.csv'), _csv_rows(text))


def _csv_rows(source):
    """The rows of a results file, from its path or its text."""
    text = source.read_text() if hasattr(source, 'read_text') else source
    return list(csv.DictReader(io.StringIO(text)))
