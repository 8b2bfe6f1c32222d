"""A controller killed and started again resumes from the pose the robot holds, not a jump."""

import signal

import numpy as np
from ros_probe import NAMES, Probe, stamp_ns
from sensor_msgs.msg import JointState

from shape_compliance.experiments.launch import executable, ProcessGroup
from shape_compliance.control.factory import build_controller
from shape_compliance.params.files import read_parameter_file

CONFIG = 'config/controllers/fig10_nine_windows.yaml'
RATE = 200.0
VELOCITY_LIMIT = 6.0   # rad/s, joint_velocity_limit of CONFIG


def _nominal() -> np.ndarray:
    return np.asarray(build_controller(read_parameter_file(CONFIG)).nominal_command())


def test_a_restarted_controller_starts_from_the_measured_pose(ros_env, tmp_path):
    # A pose the nominal shape is far from: the first command must not jump to it.
    held = 0.4 * np.cos(np.arange(18))
    assert np.max(np.abs(_nominal() - held)) > 0.3
    step = VELOCITY_LIMIT / RATE + 1e-6
    command = [executable('controller'), '--ros-args', '--params-file', CONFIG,
               '-p', f'rate:={RATE}']
    probe = Probe()
    try:
        with ProcessGroup(ros_env, tmp_path) as group:
            for start in range(2):
                name = f'controller{start}'
                # Its commands are those stamped after it started: the killed one's last
                # commands may still be on their way on a loaded machine.
                started = probe.node.get_clock().now().nanoseconds

                def new_commands():
                    return [c for c in probe.commands if stamp_ns(c.header.stamp) > started]

                matched = dict(probe.matched)
                proc = group.start(name, command)
                # Commands published before the probe's reader is matched are lost (volatile
                # QoS), so the first one heard would not be the first one sent.
                assert probe.wait_for(lambda: all(
                    probe.matched[k] > matched[k] for k in matched), 60.0), group.log(name)
                state = JointState(name=NAMES, position=list(held), velocity=[0.0] * 18,
                                   effort=[0.0] * 18)
                assert probe.wait_for(lambda: len(new_commands()) > 5, 60.0,
                                      lambda: probe.joints.publish(state)), group.log(name)
                first = np.asarray(new_commands()[0].position)
                # Within one velocity-limited step of where the robot is, not at the shape.
                assert np.max(np.abs(first - held)) <= step, (start, first - held)
                assert probe.wait_for(
                    lambda: 'first command' in group.log(name), 60.0), group.log(name)
                # Killed outright, as an operator might; the robot holds the last command.
                held = np.asarray(new_commands()[-1].position)
                proc.send_signal(signal.SIGKILL)
                proc.wait(timeout=60)
    finally:
        probe.close()
