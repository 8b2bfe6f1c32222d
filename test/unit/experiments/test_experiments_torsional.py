"""Fast-mode Figs. 6 and 7 (torsional windows, eqs. 17-18) on the rock scenarios, shortened."""

import numpy as np
import pytest

from shape_compliance.experiments.figures import fig6, fig7
from shape_compliance.experiments.configs import controller_dict, experiment_config
from shape_compliance.experiments.trace import Trace
from shape_compliance.experiments.runner import run_experiment


def test_twists_of_the_paper_signs_command_a_body_arched_over_a_rock():
    params = controller_dict('fig6_torsional')
    assert abs(fig6.commanded_arch(params, [0.0, 0.0, 0.0])) < 1e-6
    # phi_1, phi_3 < 0 < phi_2 (the paper's Fig. 6) bends head and tail down ...
    assert fig6.commanded_arch(params, [-0.1, 0.2, -0.1]) > 0.02
    # ... the opposite twists bend them up.
    assert fig6.commanded_arch(params, [0.1, -0.2, 0.1]) < -0.02


def test_heading_points_from_the_centre_to_the_head():
    line = np.stack([np.linspace(0.5, -0.5, 19), np.full(19, 0.2), np.zeros(19)], axis=1)
    assert np.allclose(fig7.heading(line), [1.0, 0.0])
    assert np.allclose(fig7.heading(line[::-1]), [-1.0, 0.0])


@pytest.mark.slow
def test_fig6_fast_compliant_twists_bend_the_cantilevered_ends_down(tmp_path):
    rows = run_experiment('fig6', 'fast', output=tmp_path, jobs=1,
                          overrides={'duration': 2.0}, log=lambda _: None)
    labels = [v['label'] for v in experiment_config('fig6')['variants']]
    assert [r['variant'] for r in rows] == labels
    assert rows[0]['check'] in ('PASS', 'FAIL') and 'check' not in rows[-1]
    assert 3_000 < (tmp_path / 'fig6_fast.png').stat().st_size < 200_000
    folder = tmp_path / 'runs' / 'fig6-fast'
    comp = Trace.load(folder / 'fig6-v0' / 'trace.npz')
    rigid = Trace.load(folder / 'fig6-v1' / 'trace.npz')
    late = comp.t > 1.5
    phi = comp.desired[late].mean(axis=0)
    # The twists leave 0 in the paper's directions (phi_1, phi_3 down, phi_2 up) ...
    assert phi[0] < -0.02 and phi[2] < -0.02 and phi[1] > 0.04, phi
    # ... which command the ends down over the rock; the rigid shape stays planar.
    assert fig6.commanded_arch(controller_dict('fig6_torsional'), phi) > 0.01
    assert np.all(rigid.desired == 0.0)
    # Under the same gravity load the compliant shape carries less of it in its springs.
    assert np.abs(comp.external[late]).mean(axis=0).sum() < \
        0.9 * np.abs(rigid.external[rigid.t > 1.5]).mean(axis=0).sum()
    # Both start on the rock top (12.7 cm). The real modules' position loop holds the rigid
    # body's cantilevered ends up (its integral term lifts them back within seconds); the
    # compliant body lowers them toward the ground.
    for trace in (comp, rigid):
        assert trace.positions[0, [0, -1], 2] == pytest.approx(0.127, abs=0.002)
    assert np.all(rigid.positions[-1, [0, -1], 2] > 0.127 - 0.03)
    assert np.all(comp.positions[-1, [0, -1], 2] < rigid.positions[-1, [0, -1], 2] - 0.03)


@pytest.mark.slow
def test_fig7_fast_twists_travel_down_the_body_and_progress_is_measured(tmp_path):
    rows = run_experiment('fig7', 'fast', output=tmp_path, jobs=1,
                          overrides={'duration': 4.0, 'trials': 1}, log=lambda _: None)
    assert [r['variant'] for r in rows] == ['torsional compliance', 'no compliance']
    assert all(r['trials'] == 1 and r['value'].endswith('cm') for r in rows)
    assert 3_000 < (tmp_path / 'fig7_fast.png').stat().st_size < 200_000
    folder = tmp_path / 'runs' / 'fig7-fast'
    comp = Trace.load(folder / 'fig7-t0-v0' / 'trace.npz')
    rigid = Trace.load(folder / 'fig7-t0-v1' / 'trace.npz')
    assert np.sqrt(np.mean(comp.desired ** 2)) > 0.01 and np.all(rigid.desired == 0.0)
    # Windows one spacing (2 pi / 3) apart move at omega / eta: they recirculate at t = pi,
    # where eq. (16) hands phi_1 to window 2 and phi_2 to window 3.
    jump = int(np.argmax(np.abs(np.diff(comp.desired, axis=0)).max(axis=1)))
    assert comp.t[jump + 1] == pytest.approx(np.pi, abs=0.01)
    before, after = comp.desired[jump], comp.desired[jump + 1]
    assert after[1:] == pytest.approx(before[:2], abs=0.005)
    assert after[0] == pytest.approx(before[0], abs=0.005)
    for trace in (comp, rigid):
        moved = fig7.progress(trace)
        assert np.isfinite(moved['com']) and abs(moved['com']) < 0.3
        assert moved['z_max'] > 0.05    # the body is on the pile, not beside it
        assert moved['on_pile_until'] > 2.0
