"""Short and broken recordings: every analysis says in one line what is missing, and from where.

Bags with none, one or two messages of a topic, and bags cut off at any byte, go through the
bag reader, the nodes-mode trace reader, the executor, fig10's metric and every figure's
report (with its plot); nothing raises anything but :class:`ShortRecording` (a line naming the
bag), and two samples are enough for a result.
"""

from dataclasses import replace
import math

from mcap.exceptions import McapError
import numpy as np
import pytest

from shape_compliance.experiments import demo
from shape_compliance.experiments.figures import fig10, fig2, fig5, fig6, fig7, fig9
from shape_compliance.experiments.configs import experiment_config
from shape_compliance.experiments.executor import Executor
from shape_compliance.experiments.lockstep import run_fast
from shape_compliance.experiments.node_runs import BODY_POSES, SHAPE_STATE, trace_from_bag
from shape_compliance.experiments.trace import ShortRecording, Trace
from shape_compliance.recording.bag_reader import read_raw_messages
from shape_compliance.recording.bag_writer import BagWriter

# ------------------------------------------------------------------------------ bags


def _shape_state(t: float, names=('A1', 'A2')):
    from shape_compliance_msgs.msg import ShapeState
    msg = ShapeState()
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int(round((t % 1) * 1e9))
    msg.names = list(names)
    msg.nominal = [1.0, 1.0]
    msg.desired = [0.9, 1.0]
    msg.external_force = [0.1, 0.0]
    msg.shape_force = [0.1, 0.0]
    msg.phase = t
    return msg


def _poses(t: float, bodies: int = 3):
    from geometry_msgs.msg import Pose, PoseArray
    msg = PoseArray()
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int(round((t % 1) * 1e9))
    for i in range(bodies):
        pose = Pose()
        pose.position.x = 0.1 * t - 0.1 * i
        pose.orientation.w = 1.0
        msg.poses.append(pose)
    return msg


def write_bag(path, states: int, poses: int, bodies=None):
    """A bag of `states` ShapeState and `poses` body-pose messages, 20 ms apart."""
    from rclpy.serialization import serialize_message
    with BagWriter(path) as bag:
        bag.add_topic(SHAPE_STATE, 'shape_compliance_msgs/msg/ShapeState')
        bag.add_topic(BODY_POSES, 'geometry_msgs/msg/PoseArray')
        for i in range(max(states, poses)):
            t = 0.02 * i
            if i < states:
                bag.write(SHAPE_STATE, serialize_message(_shape_state(t)), int(t * 1e9))
            if i < poses:
                count = 3 if bodies is None else bodies[i]
                bag.write(BODY_POSES, serialize_message(_poses(t, count)), int(t * 1e9))
    return path


@pytest.mark.parametrize('states,poses', [(0, 0), (0, 2), (1, 0), (1, 1), (2, 2)])
def test_trace_from_a_bag_with_few_messages(tmp_path, states, poses):
    bag = write_bag(tmp_path / 'bag', states, poses)
    if not states:
        with pytest.raises(ShortRecording) as caught:
            trace_from_bag(bag)
        assert str(caught.value) == f'{bag}: no {SHAPE_STATE} messages'
        return
    trace = trace_from_bag(bag)
    assert trace.t.size == states and trace.pose_t.size == poses
    assert trace.positions.shape == (poses, 3 if poses else 0, 3)
    assert trace.source == str(bag)


def test_trace_from_a_bag_with_a_malformed_pose_sample_keeps_the_others(tmp_path):
    bag = write_bag(tmp_path / 'bag', 3, 3, bodies=[3, 2, 3])
    trace = trace_from_bag(bag)
    assert trace.pose_t.size == 2 and trace.positions.shape == (2, 3, 3)


def test_a_bag_cut_off_anywhere_reads_what_reached_the_disk(tmp_path):
    bag = write_bag(tmp_path / 'bag', 40, 40)
    whole = bag / f'{bag.name}_0.mcap'
    data = whole.read_bytes()
    complete = [(m.topic, m.data) for m in read_raw_messages(bag)]
    assert len(complete) == 80
    for cut in sorted({0, 3, 8, 40, len(data) // 3, len(data) // 2, len(data) - 30,
                       len(data) - 1}):
        cut_bag = tmp_path / f'cut{cut}'
        cut_bag.mkdir()
        (cut_bag / 'cut.mcap').write_bytes(data[:cut])
        if cut < 8:
            with pytest.raises(McapError, match='cut.mcap is (empty|cut off inside)'):
                list(read_raw_messages(cut_bag))
            with pytest.raises(ShortRecording, match=f'^{cut_bag}: unreadable bag'):
                trace_from_bag(cut_bag)
            continue
        got = [(m.topic, m.data) for m in read_raw_messages(cut_bag)]
        assert got == complete[:len(got)]
        try:
            trace = trace_from_bag(cut_bag)
        except ShortRecording as exc:
            assert str(exc) == f'{cut_bag}: no {SHAPE_STATE} messages'
        else:
            assert 1 <= trace.t.size <= 40


def test_fig2_analysis_of_a_bag_names_what_is_missing(tmp_path):
    bag = write_bag(tmp_path / 'bag', 1, 0)
    with pytest.raises(ShortRecording, match=f'^{bag}: fig2 analysis: 1 {SHAPE_STATE}'):
        fig2.analyse(bag, 1.0, 2.0)


# ------------------------------------------------------------------------------ fig10's metric
def test_fig10_metric_of_no_one_or_two_pose_samples():
    with pytest.raises(ShortRecording, match='no pose samples'):
        fig10.trial_metric(np.zeros(0), np.zeros((0, 2)), 1.0, 10.0)
    one = fig10.trial_metric(np.zeros(1), np.zeros((1, 2)), 1.0, 10.0)
    assert one.distance == 0.0 and math.isinf(one.cycles_per_metre)
    two = fig10.trial_metric(np.array([0.0, 0.02]), np.array([[0.0, 0.0], [0.01, 0.0]]),
                             1.0, 0.02)
    assert two.distance == pytest.approx(0.01)


def test_fig10_metric_of_repeated_stamps_is_no_division_by_zero():
    # Two samples of one tick (the ZeroDivisionError of the issue), then a whole run of them.
    t = np.array([0.0, 0.0])
    head = np.array([[0.0, 0.0], [0.02, 0.0]])
    assert fig10.trial_metric(t, head, 1.0, 0.0).distance == pytest.approx(0.02)
    t = np.repeat(np.arange(200) * 0.02, 3)
    head = np.stack([0.01 * t, np.zeros_like(t)], axis=1)
    m = fig10.trial_metric(t, head, 1.0, float(t[-1]))
    assert m.distance == pytest.approx(0.01 * t[-1], rel=0.05)


# ------------------------------------------------------------------------------ reports
def _cut(trace: Trace, n: int, bag: str) -> Trace:
    """The first `n` controller and pose samples of a real run, as if read from `bag`."""
    return Trace(names=list(trace.names), t=trace.t[:n], nominal=trace.nominal[:n],
                 desired=trace.desired[:n], external=trace.external[:n],
                 shape_force=trace.shape_force[:n], phase=trace.phase[:n],
                 pose_t=trace.pose_t[:n], positions=trace.positions[:n],
                 orientations=trace.orientations[:n],
                 meta=dict(trace.meta, bag=bag, duration=float(trace.t[:n][-1]) if n else 0.0))


def _short_runs(name: str, specs):
    """Each spec run for a tenth of a second in fast mode (every spec of Figs. 6 and 9)."""
    return [(spec, run_fast(replace(spec, duration=0.1))) for spec in specs]


REPORTS = {
    'fig2': lambda cfg: fig2.specs(cfg, 0, 1),
    'fig5': lambda cfg: fig5.specs(cfg, 0, 1),
    'fig6': lambda cfg: fig6.specs(cfg, 0, 1),
    'fig7': lambda cfg: fig7.specs(cfg, 0, 1)[:2],
    'fig9': lambda cfg: fig9.specs(cfg, 0, 1),
    'fig10': lambda cfg: fig10.specs(dict(cfg, only=['fig10_nine_windows']), 0, 1),
}


@pytest.fixture(scope='module', params=sorted(REPORTS))
def short_runs(request):
    cfg = experiment_config(request.param)
    return request.param, cfg, _short_runs(request.param, REPORTS[request.param](cfg))


@pytest.mark.slow
@pytest.mark.parametrize('samples', [0, 1, 2])
def test_every_report_of_a_short_run(short_runs, samples, tmp_path):
    name, cfg, runs = short_runs
    module = {'fig2': fig2, 'fig5': fig5, 'fig6': fig6, 'fig7': fig7, 'fig9': fig9,
              'fig10': fig10}[name]
    bag = str(tmp_path / 'bag')
    cut = [(spec, _cut(trace, samples, bag)) for spec, trace in runs]
    if name == 'fig10':
        cfg = experiment_config('fig10', {'only': ['fig10_nine_windows'],
                                          'statistics.resamples': 200})
    # Fig. 10's metric takes a single pose (no progress); every other analysis needs two.
    if samples == 0 or samples == 1 and name != 'fig10':
        with pytest.raises(ShortRecording) as caught:
            module.report(cfg, cut, tmp_path, 'fast')
        message = str(caught.value)
        assert '\n' not in message and message.startswith(f'{bag}: {name} ')
        assert f'only {samples} ' in message
        return
    rows = module.report(cfg, cut, tmp_path, 'fast')
    assert rows and all(row['variant'] for row in rows)
    assert (tmp_path / f'{name}_fast.png').stat().st_size > 0


@pytest.mark.slow
def test_demo_metric_and_plot_of_a_short_run(tmp_path):
    cfg = experiment_config('fig10')
    spec = fig10.specs(dict(cfg, only=['fig10_nine_windows']), 0, 1)[0]
    trace = run_fast(replace(spec, duration=0.1))
    with pytest.raises(ShortRecording, match='^here: demo metric: only 1 controller sample'):
        demo._metric(_cut(trace, 1, 'here'), spec.controller)
    two = _cut(trace, 2, 'here')
    metric = demo._metric(two, spec.controller)
    assert demo.plot(two, spec, tmp_path / 'demo.png', (two, metric), metric).is_file()


# ------------------------------------------------------------------------------ executor
@pytest.mark.slow
def test_the_executor_fails_a_run_too_short_to_analyse_in_one_line(tmp_path, capsys):
    cfg = experiment_config('fig10')
    spec = fig10.specs(dict(cfg, only=['fig10_nine_windows']), 0, 1)[0]
    # One tick at 200 Hz: a single controller sample (and the poses at its start and end).
    execute = Executor('fast', 1, tmp_path, 'fig10')
    assert execute([replace(spec, duration=0.005)]) == []
    assert execute.failures == [f'{spec.label}: {spec.label}: fig10 analysis: only 1 '
                                'controller sample (needs 2)']
    assert f'run {spec.label} failed: {spec.label}: fig10 analysis' in capsys.readouterr().err
