"""Set-up failures end with one clear line and a non-zero exit, never a later traceback.

These run tools/setup_env.sh (and tools/run.sh) against a fake interpreter, a missing one,
and an index that refuses connections, each into a temporary venv directory: seconds each,
no network. The successful set-up is the rest of the suite (and .ci/run's smoke runs).
"""

import os
from pathlib import Path
import subprocess
import sys

import pytest

REPO = Path(__file__).resolve().parents[2]
SETUP = REPO / 'tools' / 'setup_env.sh'
RUN = REPO / 'tools' / 'run.sh'


def _run(args, env=None, timeout=120):
    """Run a set-up command; return (exit code, stderr lines)."""
    proc = subprocess.run([str(a) for a in args], capture_output=True, text=True,
                          env=env, timeout=timeout, cwd=REPO)
    return proc.returncode, proc.stderr.strip().splitlines()


def _clean_env(**extra):
    """This environment without the variables that would pick a Python or venv."""
    env = {k: v for k, v in os.environ.items()
           if k not in ('SHAPE_COMPLIANCE_PYTHON', 'SHAPE_COMPLIANCE_VENV')}
    env.update(extra)
    return env


def _assert_one_clear_line(lines, *words):
    assert lines, 'no message at all'
    assert lines[-1].startswith('[setup] error: '), lines
    for word in words:
        assert word in lines[-1], lines[-1]
    assert not any('Traceback' in line for line in lines), lines


@pytest.fixture
def python39(tmp_path):
    """A stand-in for a Python outside the supported range (it answers version 3.9)."""
    fake = tmp_path / 'bin' / 'python3.9'
    fake.parent.mkdir()
    fake.write_text('#!/bin/sh\necho 3.9\n')
    fake.chmod(0o755)
    return fake


def test_python_outside_the_range_is_refused(tmp_path, python39):
    venv = tmp_path / 'venv'
    code, lines = _run([SETUP, '--python', python39, '--venv', venv], _clean_env())
    assert code == 1
    _assert_one_clear_line(lines, '3.9', 'outside 3.10-3.13', '--python')
    assert not venv.exists()


def test_missing_python_is_refused_with_its_own_exit_code(tmp_path):
    code, lines = _run([SETUP, '--python', tmp_path / 'nowhere' / 'python3.12',
                        '--venv', tmp_path / 'venv'], _clean_env())
    assert code == 3
    _assert_one_clear_line(lines, 'was not found', '--python')


def test_python_without_venv_module_is_named(tmp_path):
    # Not a Debian package, so apt cannot help: the message says what the Python lacks.
    fake = tmp_path / 'python3.11'
    fake.write_text('#!/bin/sh\ncase "$2" in *ensurepip*) exit 1 ;; esac\necho 3.11\n')
    fake.chmod(0o755)
    code, lines = _run([SETUP, '--python', fake, '--venv', tmp_path / 'venv'], _clean_env())
    assert code == 1
    _assert_one_clear_line(lines, 'venv module (ensurepip)', '--python')


def test_run_sh_stops_after_a_failed_set_up(tmp_path, python39):
    code, lines = _run([RUN, 'test', '-k', 'nothing'],
                       _clean_env(SHAPE_COMPLIANCE_PYTHON=str(python39),
                                  SHAPE_COMPLIANCE_VENV=str(tmp_path / 'venv')))
    assert code == 1
    _assert_one_clear_line(lines, 'outside 3.10-3.13')
    assert not any('flake8' in line or 'passed' in line for line in lines)


def test_bad_option_prints_usage(tmp_path):
    code, lines = _run([SETUP, '--pyhton', '3.11'], _clean_env())
    assert code == 64
    assert any('--python PYTHON' in line for line in lines)


@pytest.mark.slow
def test_unreachable_index_ends_with_one_line(tmp_path):
    # Nothing listens on port 9 here: pip is refused at once; one retry (not pip's five, which
    # take 8 s) is enough for pip to log why.
    env = _clean_env(PIP_INDEX_URL='http://127.0.0.1:9/simple', PIP_RETRIES='1',
                     PIP_CONFIG_FILE=os.devnull, PIP_NO_CACHE_DIR='1')
    for key in ('PIP_EXTRA_INDEX_URL', 'PIP_FIND_LINKS'):
        env.pop(key, None)
    venv = tmp_path / 'venv'
    code, lines = _run([SETUP, '--python', sys.executable, '--venv', venv], env)
    assert code == 1
    _assert_one_clear_line(lines, 'cannot reach the package index', 'setup-pip.log')
    assert any('127.0.0.1' in line or 'Could not' in line for line in lines[:-1]), lines
