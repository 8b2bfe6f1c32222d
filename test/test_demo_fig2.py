"""The README's main job end to end: bridge, controller and recorder as processes (Fig. 2)."""

import subprocess

import numpy as np
import pytest

from shape_compliance.experiments import fig2
from shape_compliance.experiments.launch import executable
from shape_compliance.recording.bag_reader import read_bag


@pytest.mark.slow
def test_demo_reproduces_fig2_from_the_bag(ros_env, tmp_path):
    out = tmp_path / 'run'
    proc = subprocess.run([executable('demo'), '--output', str(out),
                           '--domain-id', ros_env['ROS_DOMAIN_ID']],
                          env=ros_env, capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert 'bag:' in proc.stdout and 'plot:' in proc.stdout
    assert (out / 'fig2_amplitude.png').stat().st_size > 10_000
    assert (out / 'bag' / 'metadata.yaml').is_file()

    # From the bag alone: A_d falls while the push is on and is back within 5 % of nominal
    # within 2.5 s of release; no NaN in any message.
    result = fig2.analyse(out / 'bag', 1.0, 3.5)
    a0 = float(np.median(result.nominal))
    assert result.min_during_push < 0.95 * a0
    after = result.time >= 3.5 + 2.5
    assert np.all(np.abs(result.amplitude[after] - a0) <= 0.05 * a0)
    assert not any(result.non_finite.values())
    push = result.force[(result.time > 1.5) & (result.time < 3.5)]
    assert push.mean() < 0.0, "the push must produce a negative amplitude force"
    topics = result.messages
    for topic in ('/joint_states', '/clock', '/shape_controller/joint_commands',
                  '/shape_controller/shape_state', '/sim/body_poses'):
        assert topics.get(topic, 0) > 0, topics
    # Lockstep at 200 Hz for 7 s, the bridge starting once controller and recorder listen:
    # every tick is in the bag, with one command for each joint state.
    assert topics['/shape_controller/joint_commands'] >= 7.0 * 200
    assert 0 <= topics['/joint_states'] - topics['/shape_controller/joint_commands'] <= 2
    first = next(msg for topic, msg, _ in read_bag(out / 'bag', ['/joint_states']))
    assert len(first.name) == 18 and len(first.effort) == 18
