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
            assert probe.wait_for(lambda: len(probe.states) > 5, 60.0,
                                  lambda: probe.joints.publish(good_state()))
            group.start('planner', [executable('gait_planner'), '--plan', str(plan_file)])
            done = probe.wait_for(lambda: group.procs['planner'].poll() is not None, 60.0,
                                  lambda: probe.joints.publish(good_state()))
            assert done and group.procs['planner'].returncode == 0, group.log('planner')
            assert [s.accepted for s in probe.status] == [True, False, True]
            log = group.log('planner')
            assert log.count('goal accepted') == 2
            assert 'goal rejected (AMPLITUDE): amplitude 3.0' in log
        finally:
            probe.close()


def test_set_gait_service_and_keyed_goals_end_to_end(ros_env, tmp_path):
    from shape_compliance_msgs.msg import GaitGoalStatus, ShapeGoal
    from shape_compliance_msgs.srv import SetGait

    with ProcessGroup(ros_env, tmp_path) as group:
        group.start('controller', [executable('controller'), '--ros-args',
                                   '--params-file', 'config/controllers/fig5_windows.yaml'])
        probe = Probe()
        try:
            client = probe.node.create_client(SetGait, '/shape_controller/set_gait')
            keyed = probe.node.create_publisher(ShapeGoal, '/shape_controller/shape_goal', 10)
            assert probe.wait_for(client.service_is_ready, 60.0), group.log('controller')

            def call(names, values):
                # Each goal, accepted or not, may be sent twice: a repeat answers the same.
                return probe.call(client, SetGait.Request(goal=ShapeGoal(
                    names=names, values=values)), repeatable=True)

            answer = call(['A2'], [0.3])
            assert answer.accepted and answer.code == GaitGoalStatus.ACCEPTED
            in_force = dict(zip(answer.in_force.names, answer.in_force.values))
            assert in_force['A1'] == 1.0 and in_force['A2'] == 0.3 and in_force['A3'] == 1.0
            answer = call(['phi1'], [0.1])
            assert not answer.accepted and answer.code == GaitGoalStatus.UNKNOWN_NAME
            assert 'phi1' in answer.reason and 'A1' in answer.reason
            answer = call(['A1', 'A1'], [0.2, 0.3])
            assert answer.code == GaitGoalStatus.MALFORMED
            # The rejected goals left the accepted one in force.
            answer = call(['A3'], [5.0])
            assert answer.code == GaitGoalStatus.AMPLITUDE
            assert dict(zip(answer.in_force.names, answer.in_force.values))['A2'] == 0.3
            # The topic takes the same goals and answers on ~/gait_goal_status.
            seen = len(probe.status)
            keyed.publish(ShapeGoal(names=['A1'], values=[0.6]))
            assert probe.wait_for(lambda: len(probe.status) > seen, 60.0,
                                  lambda: None)
            status = probe.status[-1]
            assert status.accepted and list(status.shape_goal.names) == ['A1']
            # The planner sends a keyed goal through the service and reports the answers.
            group.start('planner', [executable('gait_planner'), '--service',
                                    '--set', 'A3=0.4', '--set', 'temporal_frequency=0.5'])
            done = probe.wait_for(lambda: group.procs['planner'].poll() is not None, 60.0)
            assert done and group.procs['planner'].returncode == 0, group.log('planner')
            assert 'goal accepted' in group.log('planner')
            group.start('planner2', [executable('gait_planner'), '--service', '--set', 'A3=9'])
            done = probe.wait_for(lambda: group.procs['planner2'].poll() is not None, 60.0)
            assert done, group.log('planner2')
            assert 'goal rejected (AMPLITUDE)' in group.log('planner2')
            answer = call([], [])
            in_force = dict(zip(answer.in_force.names, answer.in_force.values))
            assert in_force == {'offset': 0.0, 'amplitude': 1.0, 'spatial_frequency': 1.5,
                                'temporal_frequency': 0.5, 'A1': 0.6, 'A2': 0.3, 'A3': 0.4}
        finally:
            probe.close()
