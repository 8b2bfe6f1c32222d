"""The experiment runner through the real nodes in lockstep (so that the runner cannot rot).

Fig. 2 through the nodes must give what fast mode gives, tick for tick (same simulator,
same controller, same lockstep order); a shortened Fig. 10 trial must leave a bag with the
controller's shape state and the bodies' poses, and its metric in the results table.
"""

import csv

import numpy as np
import pytest

from shape_compliance.experiments.trace import Trace
from shape_compliance.experiments.node_runs import trace_from_bag
from shape_compliance.experiments.runner import run_experiment
from shape_compliance.recording.bag_reader import read_bag


def _quiet(_):
    pass


@pytest.mark.ros
@pytest.mark.slow
@pytest.mark.parametrize('composed', [False, True], ids=['processes', 'composed'])
def test_fig2_through_the_nodes_matches_fast_mode(ros_env, tmp_path, composed):
    # Composed (controller and bridge as nodes of one process) or not, the same ticks.
    rows = run_experiment('fig2', 'nodes', output=tmp_path, log=_quiet, composed=composed)
    assert rows[0]['check'] == 'PASS', rows
    run = tmp_path / 'runs' / 'fig2-nodes' / 'fig2-v0'
    assert (run / 'bag' / 'metadata.yaml').is_file()
    logs = {p.name for p in (run / 'logs').iterdir()}
    assert logs == ({'composed.log', 'recorder.log'} if composed else
                    {'controller.log', 'recorder.log', 'sim_bridge.log'})
    counts = {}
    for topic, _, _ in read_bag(run / 'bag'):
        counts[topic] = counts.get(topic, 0) + 1
    # Lockstep at 200 Hz for 7 s: every tick, one command per joint state.
    assert counts['/shape_controller/shape_state'] >= 7.0 * 200
    assert 0 <= counts['/joint_states'] - counts['/shape_controller/joint_commands'] <= 2
    assert counts['/sim/body_poses'] >= 7.0 * 50
    nodes = trace_from_bag(run / 'bag')

    run_experiment('fig2', 'fast', output=tmp_path, jobs=1, log=_quiet)
    fast = Trace.load(tmp_path / 'runs' / 'fig2-fast' / 'fig2-v0' / 'trace.npz')
    n = min(len(fast.t), len(nodes.t))
    assert n >= 1400
    assert np.allclose(nodes.t[:n], fast.t[:n], atol=1e-9)
    assert np.allclose(nodes.desired[:n], fast.desired[:n], atol=1e-6)
    assert np.allclose(nodes.external[:n], fast.external[:n], atol=1e-6)
    with open(tmp_path / 'results.csv', newline='') as handle:
        modes = [r['mode'] for r in csv.DictReader(handle) if r['experiment'] == 'fig2']
    assert sorted(modes) == ['fast', 'nodes']


@pytest.mark.ros
@pytest.mark.slow
def test_fig2_on_mujoco_through_the_nodes_matches_fast_mode(ros_env, tmp_path):
    # --set engine=mujoco reaches the bridge node, which then runs what fast mode runs.
    over = {'engine': 'mujoco'}
    rows = run_experiment('fig2', 'nodes', output=tmp_path, overrides=over, log=_quiet)
    assert rows[0]['check'] == 'PASS', rows
    run = tmp_path / 'runs' / 'fig2-nodes' / 'fig2-v0'
    assert 'engine: mujoco' in (run / 'sim_bridge.yaml').read_text()
    nodes = trace_from_bag(run / 'bag')
    run_experiment('fig2', 'fast', output=tmp_path, jobs=1, overrides=over, log=_quiet)
    fast = Trace.load(tmp_path / 'runs' / 'fig2-fast' / 'fig2-v0' / 'trace.npz')
    n = min(len(fast.t), len(nodes.t))
    assert n >= 1400
    assert np.allclose(nodes.desired[:n], fast.desired[:n], atol=1e-6)
    assert np.allclose(nodes.external[:n], fast.external[:n], atol=1e-6)


@pytest.mark.ros
@pytest.mark.slow
def test_short_fig10_trial_through_the_nodes(ros_env, tmp_path):
    overrides = {'duration': 5.0, 'only': 'fig10_three_windows', 'calibrate_offset': False,
                 'rigid_twins': False}
    rows = run_experiment('fig10', 'nodes', trials=1, output=tmp_path, overrides=overrides,
                          log=_quiet)
    assert [r['variant'] for r in rows] == ['Three Windows']
    run = tmp_path / 'runs' / 'fig10-nodes' / 'fig10_three_windows-trial0'
    trace = trace_from_bag(run / 'bag')
    assert trace.names == ['A1', 'A2', 'A3']
    assert trace.t.size >= 5.0 * 200 - 2
    assert trace.positions.shape[1:] == (19, 3)
    assert trace.pose_t.size >= 5.0 * 50 - 2
    assert np.all(np.isfinite(trace.desired)) and np.all(np.isfinite(trace.positions))
    # The snake moved: pegs are its only propulsion, and it is among them.
    assert np.hypot(*(trace.positions[-1, 0, :2] - trace.positions[0, 0, :2])) > 0.01
    with open(tmp_path / 'fig10_trials_nodes.csv', newline='') as handle:
        trial = list(csv.DictReader(handle))
    assert len(trial) == 1 and float(trial[0]['duration_s']) == pytest.approx(5.0, abs=0.05)
    assert np.isfinite(float(trial[0]['cycles_per_metre']))
    assert (tmp_path / 'fig10_nodes.png').stat().st_size > 5_000
