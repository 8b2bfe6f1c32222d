"""Every executable answers -h and --help with its usage and parameters, and starts nothing.

Run as processes, as ``ros2 run`` would, in an empty directory: a node that started anyway
would leave something behind (the recorder a ``runs/`` bag) or outlive the timeout.
"""

import subprocess

import pytest
from repo_facts import console_scripts, SCHEMAS

from shape_compliance.experiments.launch import executable

SCRIPTS = sorted(console_scripts())


@pytest.mark.parametrize('flag', ['--help', '-h'])
@pytest.mark.parametrize('name', SCRIPTS)
def test_help_prints_usage_and_parameters_and_exits_0(name, flag, tmp_path):
    result = subprocess.run([executable(name), flag], cwd=tmp_path, capture_output=True,
                            text=True, timeout=120, stdin=subprocess.DEVNULL)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith('usage: '), result.stdout[:200]
    assert name in result.stdout.splitlines()[0]
    for parameter in (SCHEMAS[name].names() if name in SCHEMAS else ()):
        assert f'\n  {parameter} (' in result.stdout, f'{name} --help omits {parameter}'
    assert list(tmp_path.iterdir()) == [], 'it started: it left files behind'


@pytest.mark.parametrize('name', ['controller', 'controller_lifecycle', 'recorder',
                                  'sim_bridge'])
def test_an_argument_the_node_does_not_take_is_refused(name, tmp_path):
    result = subprocess.run([executable(name), '--ros-args', '-p', 'x:=1', '--', 'output'],
                            cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert 'unrecognized arguments: output' in result.stderr
    assert list(tmp_path.iterdir()) == []


def test_help_after_ros_arguments_is_still_ours(tmp_path):
    result = subprocess.run([executable('recorder'), '--ros-args', '-p', 'output:=x', '--',
                             '--help'], cwd=tmp_path, capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0 and 'min_free_space_mb' in result.stdout
    assert not (tmp_path / 'x').exists()
