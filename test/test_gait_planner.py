"""The example planner sends a timed plan; the controller answers each goal."""

import pytest
from ros_probe import CONFIG, good_state, Probe

from shape_compliance.experiments.launch import executable, ProcessGroup
from shape_compliance.nodes.gait_planner import complete_plan, load_plan


def test_plan_fills_missing_fields_and_sorts(tmp_path):
    plan_file = tmp_path / 'plan.yaml'
    plan_file.write_text('- {at: 1.0, amplitude: 0.5}\n- {at: 0.0, temporal_frequency: 1.0}\n')
    plan = load_plan(str(plan_file))
    assert [g['at'] for g in plan] == [0.0, 1.0]
    assert plan[1]['temporal_frequency'] == 1.0 and plan[1]['amplitude'] == 0.5
    with pytest.raises(ValueError, match='unknown goal fields'):
        complete_plan([{'at': 0, 'amplitud': 1.0}])
    bad = tmp_path / 'bad.yaml'
    bad.write_text('amplitude: 1\n')
    with pytest.raises(ValueError):
        load_plan(str(bad))


def test_planner_sends_goals_and_reports_answers(ros_env, tmp_path):
    plan_file = tmp_path / 'plan.yaml'
    plan_file.write_text('- {at: 0.0, amplitude: 0.6, temporal_frequency: 0.5}\n'
                         '- {at: 0.3, amplitude: 3.0}\n'
                         '- {at: 0.6, amplitude: 0.7}\n')
    with ProcessGroup(ros_env, tmp_path) as group:
        group.start('controller', [executable('controller'), '--ros-args',
                                   '--params-file', CONFIG])
        probe = Probe()
        try:
            assert probe.wait_for(lambda: len(probe.states) > 5, 20.0,
                                  lambda: probe.joints.publish(good_state()))
            group.start('planner', [executable('gait_planner'), '--plan', str(plan_file)])
            done = probe.wait_for(lambda: group.procs['planner'].poll() is not None, 30.0,
                                  lambda: probe.joints.publish(good_state()))
            assert done and group.procs['planner'].returncode == 0, group.log('planner')
            assert [s.accepted for s in probe.status] == [True, False, True]
            log = group.log('planner')
            assert log.count('goal accepted') == 2 and 'goal rejected: amplitude 3.0' in log
        finally:
            probe.close()
