"""The colcon workspace recipe of the README: both packages build, executables land where
`ros2 run` looks (install/shape_compliance/lib/shape_compliance/), every file they read at run
time is installed, and `experiment fig2` runs from the install tree alone."""

import os
from pathlib import Path
import shutil
import subprocess
import sys

import pytest

REPO = Path(__file__).resolve().parents[2]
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
    for exe in ('controller', 'sim_bridge', 'recorder', 'demo', 'gait_planner', 'write_urdf'):
        assert os.access(lib / exe, os.X_OK), f'{exe} missing from {lib}'
    share = tmp_path / 'install' / 'shape_compliance' / 'share' / 'shape_compliance'
    for name in ('package.xml', 'LICENSE', 'CHANGELOG.rst'):
        assert (share / name).is_file(), f'{name} not installed'
    # Every file of config/, launch/ and urdf/, in the same place under share/.
    for folder in ('config', 'launch', 'urdf'):
        wanted = {p.relative_to(REPO) for p in (REPO / folder).rglob('*') if p.is_file()}
        got = {p.relative_to(share) for p in (share / folder).rglob('*') if p.is_file()}
        assert wanted <= got, f'not installed: {sorted(map(str, wanted - got))}'
    site = next((tmp_path / 'install' / 'shape_compliance').glob('lib/python3*/site-packages'))
    for schema in ('shape_compliance/params/schemas/controller.yaml',
                   'shape_compliance/params/schemas/recorder.yaml',
                   'sim_bridge/bridge_parameters.yaml'):
        assert (site / schema).is_file(), f'{schema} not installed'
    msgs = tmp_path / 'install' / 'shape_compliance_msgs'
    assert (msgs / 'share' / 'shape_compliance_msgs' / 'msg' / 'GaitGoal.msg').is_file()
    # The workspace's own message package imports, not the one in the environment.
    msgs_site = next(msgs.glob('lib/python3*/site-packages'))
    probe = subprocess.run(
        [sys.executable, '-c', 'import shape_compliance_msgs.msg as m; print(m.__file__)'],
        env=dict(env, PYTHONPATH=str(msgs_site)), capture_output=True, text=True, timeout=60)
    assert probe.returncode == 0, probe.stderr
    assert str(msgs) in probe.stdout

    # As `source install/setup.bash` would set it: the install tree first, the source nowhere.
    prefixes = [tmp_path / 'install' / 'shape_compliance', msgs]
    installed = dict(env, PYTHONPATH=os.pathsep.join([str(site), str(msgs_site)]),
                     AMENT_PREFIX_PATH=os.pathsep.join([*map(str, prefixes), str(VENV)]),
                     PATH=f'{lib}:{env["PATH"]}')
    shutil.rmtree(tmp_path / 'src')   # what colcon built from is gone
    where = subprocess.run(
        [sys.executable, '-c', 'import shape_compliance, sim_bridge.plant.scenarios as s; '
         'from shape_compliance.ros_common.resources import config_dir; '
         'from shape_compliance.ros_common.discovery import discovery_environment; '
         'print(shape_compliance.__file__); print(config_dir()); '
         "print(s.resolve_scenario_path('fig2_push')); "
         "print(*discovery_environment({}).values())"],
        env=installed, cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert where.returncode == 0, where.stderr
    lines = where.stdout.split()
    assert len(lines) == 4 and Path(lines[-1]).is_file(), where.stdout   # the Fast DDS profile
    for line in lines:
        assert line.startswith(str(tmp_path / 'install')), where.stdout
    out = tmp_path / 'fig2'
    run = subprocess.run([str(lib / 'experiment'), 'fig2', '--output', str(out)], env=installed,
                         cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert (out / 'results.csv').is_file() and list(out.glob('fig2*.png'))
    assert 'PASS' in (out / 'results.md').read_text()
