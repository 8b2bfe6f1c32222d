"""The colcon workspace recipe of the README: both packages build, executables land where
`ros2 run` looks (install/shape_compliance/lib/shape_compliance/)."""

import os
from pathlib import Path
import shutil
import subprocess
import sys

import pytest

REPO = Path(__file__).resolve().parents[1]
VENV = Path(sys.prefix)


@pytest.mark.ros   # builds and imports the ROS interface package
@pytest.mark.slow
def test_colcon_builds_both_packages(tmp_path):
    colcon = shutil.which('colcon', path=str(VENV / 'bin'))
    if colcon is None:
        pytest.fail('colcon is not installed in the environment (tools/setup_env.sh installs it)')
    src = tmp_path / 'src' / 'shape_compliance'
    files = subprocess.run(['git', 'ls-files', '--cached', '--others', '--exclude-standard'],
                           cwd=REPO, check=True, capture_output=True, text=True).stdout.split()
    for rel in files:
        if (REPO / rel).is_file():
            (src / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / rel, src / rel)
    env = dict(os.environ, AMENT_PREFIX_PATH=str(VENV), CMAKE_PREFIX_PATH=str(VENV),
               PATH=f'{VENV / "bin"}:{os.environ["PATH"]}')
    result = subprocess.run(
        [colcon, 'build', '--base-paths', 'src/shape_compliance', 'src/shape_compliance/msg_defs',
         '--cmake-args', '-DBUILD_TESTING=OFF', f'-DPython3_EXECUTABLE={sys.executable}'],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    lib = tmp_path / 'install' / 'shape_compliance' / 'lib' / 'shape_compliance'
    for exe in ('controller', 'sim_bridge', 'recorder', 'demo', 'gait_planner'):
        assert os.access(lib / exe, os.X_OK), f'{exe} missing from {lib}'
    share = tmp_path / 'install' / 'shape_compliance' / 'share' / 'shape_compliance'
    assert (share / 'package.xml').is_file()
    assert list((share / 'config').glob('*.yaml')), 'config/*.yaml not installed'
    msgs = tmp_path / 'install' / 'shape_compliance_msgs'
    assert (msgs / 'share' / 'shape_compliance_msgs' / 'msg' / 'GaitGoal.msg').is_file()
    # The workspace's own message package imports, not the one in the environment.
    site = next(msgs.glob('lib/python3*/site-packages'))
    probe = subprocess.run(
        [sys.executable, '-c', 'import shape_compliance_msgs.msg as m; print(m.__file__)'],
        env=dict(env, PYTHONPATH=str(site)), capture_output=True, text=True, timeout=60)
    assert probe.returncode == 0, probe.stderr
    assert str(msgs) in probe.stdout
