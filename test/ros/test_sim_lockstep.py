"""Lockstep determinism over ROS: bridge and controller as separate processes, run twice."""

from pathlib import Path
import time

import numpy as np
import pytest
from ros_probe import stamp_ns
from same_computation import assert_same_computation

rclpy = pytest.importorskip('rclpy')
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from shape_compliance.experiments.launch import executable, ProcessGroup  # noqa: E402

pytestmark = pytest.mark.ros

CONFIG = Path(__file__).resolve().parents[2] / 'config'


def record_run(env, log_dir: Path, bridge_params, controller_config: Path,
               timeout: float = 120.0):
    """Start controller and bridge (lockstep), collect /joint_states until the bridge exits.

    :return: (stamps [ns], positions, efforts, the bridge's log, the controller's log).
    """
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(env['ROS_DOMAIN_ID']))
    node = rclpy.create_node('lockstep_probe', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    states = []
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    node.create_subscription(JointState, '/joint_states', states.append, qos)
    try:
        with ProcessGroup(env, log_dir) as group:
            group.start('controller', [executable('controller'), '--ros-args',
                                       '--params-file', str(controller_config),
                                       '-p', 'use_sim_time:=true',
                                       '-p', 'trigger:=feedback',
                                       '-p', 'joint_states_qos:=reliable'])
            args = [executable('sim_bridge'), '--ros-args', '-p', 'mode:=lockstep',
                    '-r', 'joint_commands:=shape_controller/joint_commands',
                    '-p', 'lockstep_timeout:=10.0', '-p', 'wait_for_subscribers:=2']
            for p in bridge_params:
                args += ['-p', p]
            group.start('sim_bridge', args)
            end = time.monotonic() + timeout
            while time.monotonic() < end and group.procs['sim_bridge'].poll() is None:
                executor.spin_once(timeout_sec=0.01)
            # The last messages may still be in flight: wait for the final tick's state.
            duration = next(float(p.split(':=')[1]) for p in bridge_params
                            if p.startswith('duration:='))
            last = round(duration * 1e9)
            end = time.monotonic() + timeout
            while time.monotonic() < end and not any(
                    stamp_ns(s.header.stamp) >= last for s in states[-5:]):
                executor.spin_once(timeout_sec=0.01)
            code = group.procs['sim_bridge'].poll()
            group.stop(['controller', 'sim_bridge'])
            logs = group.log('sim_bridge'), group.log('controller')
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    assert code == 0, logs[0] + logs[1]
    # Tick 0 is said again until the controller answers, always the very same state.
    first = {}
    for s in states:
        stamp = stamp_ns(s.header.stamp)
        if stamp in first:
            assert list(first[stamp].effort) == list(s.effort)
        first.setdefault(stamp, s)
    unique = [first[k] for k in sorted(first)]
    return (np.array(sorted(first)), np.array([s.position for s in unique]),
            np.array([s.effort for s in unique]), *logs)


def test_two_lockstep_runs_of_a_seeded_scenario_are_identical(ros_env, tmp_path):
    params = ['scenario:=fig3b_random_pegs', 'seed:=3', 'duration:=0.6',
              'publish_rate:=100.0', 'sea.effort_noise_std:=0.02']
    ctl = CONFIG / 'controllers/fig10_three_windows.yaml'
    a = record_run(ros_env, tmp_path / 'a', params, ctl)
    b = record_run(ros_env, tmp_path / 'b', params, ctl)
    for run in (a, b):
        # Every tick once, in order, none missed: 0 .. 0.6 s at 10 ms.
        assert run[0].tolist() == [k * 10_000_000 for k in range(61)], run[0]
        assert '0 lockstep misses' in run[3], run[3]
        assert "scenario 'fig3b_random_pegs'" in run[3] and 'seed 3' in run[3]
    # Two processes: the same computation, up to rounding.
    assert_same_computation(a[1], b[1], 'positions')
    assert_same_computation(a[2], b[2], 'efforts')
    # The run did something: the wave moved the joints and the noise is in the efforts.
    assert np.ptp(a[1][:, 0]) > 0.05
