"""The controller under load and restarts, across processes (wiring: the rules are unit-tested).

/diagnostics carries the achieved rates; a bridge restarted under a running controller (sim
time back to 0) is commanded again.
"""

import time

from ros_probe import diagnostic_values, SpunNode
from sensor_msgs.msg import JointState

from shape_compliance.experiments.launch import executable, ProcessGroup

CONTROLLER = 'config/controllers/fig10_nine_windows.yaml'
BRIDGE = 'config/bridge/sim_snake.yaml'
COMMANDS = '/shape_controller/joint_commands'


def _stamp(msg) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


class Listener(SpunNode):
    """Joint states, commands and diagnostics as they arrive, with their arrival times."""

    def __init__(self):
        super().__init__('load_listener')
        self.states, self.commands, self.diagnostics = [], [], []
        n = self.node
        n.create_subscription(JointState, '/joint_states',
                              lambda m: self.states.append((time.monotonic(), _stamp(m))), 100)
        n.create_subscription(JointState, COMMANDS,
                              lambda m: self.commands.append((time.monotonic(), _stamp(m))),
                              100)
        from diagnostic_msgs.msg import DiagnosticArray
        n.create_subscription(DiagnosticArray, '/diagnostics', self.diagnostics.append, 10)


def test_a_restarted_bridge_is_commanded_again_and_diagnostics_carry_rates(ros_env, tmp_path):
    listener = Listener()
    bridge = [executable('sim_bridge'), '--ros-args', '--params-file', BRIDGE]
    try:
        with ProcessGroup(ros_env, tmp_path) as group:
            group.start('bridge0', bridge)
            group.start('controller', [executable('controller'), '--ros-args',
                                       '--params-file', CONTROLLER, '-p', 'use_sim_time:=true',
                                       '-p', 'diagnostics_period:=0.5'])
            assert listener.wait_for(lambda: len(listener.commands) > 100, 60.0), \
                group.log('controller') + group.log('bridge0')

            def controller_reports():
                return [diagnostic_values(d) for d in listener.diagnostics
                        if d.status and d.status[0].name.startswith('shape_controller')]

            assert listener.wait_for(
                lambda: any('achieved_rate_hz' in v for v in controller_reports()), 60.0)
            values = [v for v in controller_reports() if 'achieved_rate_hz' in v][-1]
            assert float(values['achieved_rate_hz']) > 0.0
            assert 0.0 < float(values['real_time_factor']) < 2.0
            # The bridge dies and a new one starts from sim time 0. What is asked is that the
            # controller commands it: the listener's own view of the new bridge is not needed
            # for that (one discovery fewer to wait for), and only times the answer.
            last = listener.commands[-1][1]
            group.stop(['bridge0'])
            heard_before = len(listener.states)
            restarted = group.start('bridge1', bridge)
            # Generous: the figure that matters is the restart benchmark's.
            assert listener.wait_for(
                lambda: any(s < last for _, s in listener.commands), 60.0), (
                f'no command on the restarted bridge\'s clock in 60 s: the bridge is '
                f'{"running" if restarted.poll() is None else f"gone ({restarted.poll()})"}; '
                f'the listener heard {len(listener.states) - heard_before} joint states since '
                f'({sum(s < last for _, s in listener.states)} of the new bridge) and sees '
                f'{listener.node.count_publishers("/joint_states")} publisher(s) of them\n'
                + group.log('bridge1') + group.log('controller'))
            first_command = next(t for t, s in listener.commands if s < last)
            first_state = next((t for t, s in listener.states if s < last), None)
            if first_state is not None:
                print(f'first command {first_command - first_state:.3f} s after the restarted '
                      "bridge's first joint state (as this listener saw both)")
    finally:
        listener.close()
