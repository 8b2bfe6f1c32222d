"""Controller outputs for a fixed input sequence equal those recorded before a refactoring.

``test/data/controller_golden.npz`` holds, for each case below, every array a tick returns
over a scripted sequence (start from a measured pose, efforts, missing feedback, a goal
change, a non-finite effort, a reset, a live gain ramp). It was written by this file's
``--write`` from the code before the controllers shared their command limiter and declared
their interface. The test asks for the same computation (:mod:`same_computation`): floats
within a few units in the last place, since another CPU's numpy rounds differently, and
everything discrete exact: the guards' counts, which ticks held their command, the shapes.

    # only when a change of results is meant:
    PYTHONPATH=test python test/unit/control/test_controller_golden.py --write
"""

import os
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest
from same_computation import assert_same_computation

from shape_compliance.control.factory import build_controller
from shape_compliance.gait import GaitParameters
from shape_compliance.params.files import read_parameter_file
from shape_compliance.control.tuning import TuningRamp

CONFIG = Path(__file__).resolve().parents[3] / 'config' / 'controllers'
FIXTURE = Path(__file__).resolve().parents[2] / 'data' / 'controller_golden.npz'
STEPS = 400
DT = 0.005
RETUNED_VELOCITY_LIMIT = 4.0


def _file(name: str, **changes) -> dict:
    params = read_parameter_file(CONFIG / f'{name}.yaml')
    params.pop('rate', None)
    params.update(changes)
    return params


#: name -> controller parameters: the shipped configurations and the variants that take the
#: other branches of a tick (eq. 9 on a moving basis, slow adaptation, sigma bounds).
CASES = {
    'serpenoid': _file('fig2_whole_body', temporal_frequency=1.0),
    'nine_windows': _file('fig10_nine_windows'),
    'torsional': _file('fig7_torsional_rocks'),
    'hexapod': _file('fig9_hexapod'),
    'cpg': _file('fig10_cpg'),
    'cpg_force': _file('fig10_cpg_force', friction_offset=[0.05]),
    'windows_admittance': _file('fig10_three_windows_pulses', dynamics='admittance'),
    'serpenoid_adaptation': _file('fig2_whole_body', temporal_frequency=1.0,
                                  adaptation_time_constant=10.0, sigma_lower=[-2.0],
                                  sigma_upper=[0.9]),
}


def _outputs(params: dict) -> dict:
    """Every array of every tick of the scripted sequence."""
    # The slow adaptation integrates a non-finite force and never recovers (every later
    # command is held), which would leave nothing to compare: that case skips the NaN.
    nan_effort = not params.get('adaptation_time_constant')
    ctl = build_controller(params)
    retuned = dict(params, joint_velocity_limit=RETUNED_VELOCITY_LIMIT)
    if 'damping' in params:
        retuned['damping'] = [2.0 * d for d in params['damping']]
    else:
        retuned['cpg_amplitude_rate'] = 1.5 * params['cpg_amplitude_rate']
    target = build_controller(retuned)
    n = ctl.n_joints
    rng = np.random.default_rng(11)
    efforts = rng.normal(scale=1.5, size=(STEPS, n))
    start = rng.normal(scale=0.4, size=n)
    g = ctl.gait.current
    goal = GaitParameters(g.offset + 0.1, g.amplitude * 0.8, g.spatial_frequency * 1.1,
                          g.temporal_frequency + 0.5, ())
    records = {k: [] for k in ('command', 'nominal', 'desired', 'desired_velocity',
                               'external_force', 'shape_force', 'phase')}
    ramp = None
    ctl.start_from(start)
    for k in range(STEPS):
        effort = efforts[k]
        if 40 <= k < 60:
            effort = None
        elif k == 80 and nan_effort:
            effort = efforts[k].copy()
            effort[ctl.active[0]] = np.nan
        if k == 100:
            ctl.set_goal(goal)
        if k == 250:
            ctl.reset()
            ctl.start_from(start)
        if k == 300:
            ramp = TuningRamp(ctl, target, 0.2)
        if ramp is not None and not ramp.done:
            ramp.step(DT)
        out = ctl.step(DT, effort)
        for key in records:
            records[key].append(np.array(getattr(out, key), dtype=float))
    result = {key: np.array(values) for key, values in records.items()}
    result['nominal_command'] = np.asarray(ctl.nominal_command(), dtype=float)
    result['rejected'] = np.array(ctl.rejected_commands)
    return result


@pytest.mark.parametrize('name', sorted(CASES))
def test_outputs_equal_the_recorded_ones(name):
    with np.load(FIXTURE) as data:
        expected = {k.split('/', 1)[1]: data[k] for k in data.files if k.startswith(name + '/')}
    assert expected, f'no recorded outputs for {name}'
    got = _outputs(CASES[name])
    assert sorted(got) == sorted(expected)
    for key, values in expected.items():
        assert_same_computation(got[key], values, f'{name}: {key}')
    # The ticks whose command was held (equal to the one before) are the same ticks.
    assert np.array_equal(_held(got['command']), _held(expected['command'])), name


def _held(command: np.ndarray) -> np.ndarray:
    """Per tick after the first, whether the whole command equals the tick before's."""
    return np.all(np.diff(command, axis=0) == 0.0, axis=1)


def test_the_recorded_outputs_hold_with_another_cpus_kernels():
    # numpy picks its SIMD kernels at run time by CPU; with the best ones switched off this
    # machine rounds as an older or another vendor's CPU does (bit for bit, it differed).
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    dispatched = [name for name in __cpu_dispatch__ if __cpu_features__.get(name)]
    if not dispatched:
        pytest.skip('numpy dispatches no SIMD kernels beyond its baseline on this CPU')
    env = dict(os.environ, NPY_DISABLE_CPU_FEATURES=' '.join(dispatched))
    result = subprocess.run([sys.executable, '-m', 'pytest', '-q', '-p', 'no:cacheprovider',
                             __file__, '-k', 'test_outputs_equal_the_recorded_ones'],
                            cwd=Path(__file__).parent, env=env, capture_output=True,
                            text=True, timeout=600)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-2000:]
    assert f'{len(CASES)} passed' in result.stdout, result.stdout[-2000:]


def test_a_change_of_one_part_in_a_billion_fails_the_comparison():
    with np.load(FIXTURE) as data:
        command = data['nine_windows/command']
        rejected = data['nine_windows/rejected']
    changed = command.copy()
    changed[123, 4] += 1e-9
    with pytest.raises(AssertionError, match='differs by 1e-09'):
        assert_same_computation(changed, command, 'command')
    near_zero = np.zeros(3)
    with pytest.raises(AssertionError):
        assert_same_computation(near_zero + 1e-9, near_zero, 'near zero')
    with pytest.raises(AssertionError):
        assert_same_computation(rejected + 1, rejected, 'rejected')
    # One ulp, as another CPU's kernels give, passes.
    assert_same_computation(np.nextafter(command, np.inf), command, 'command')


def test_fixture_covers_the_guards():
    with np.load(FIXTURE) as data:
        rejected = {name: int(data[f'{name}/rejected']) for name in CASES}
        commands = {name: data[f'{name}/command'] for name in CASES}
    # The non-finite effort was caught once where it reaches the command (the plain CPG
    # integrates no force, the adaptation case has none).
    assert rejected == dict.fromkeys(CASES, 1) | {'cpg': 0, 'serpenoid_adaptation': 0}
    for name, command in commands.items():
        steps = np.abs(np.diff(command, axis=0)).max(axis=1)
        # Velocity-limited everywhere but across the reset to the measured pose, and the
        # limit was reached (the limiter is exercised, not idle).
        rate = np.full(steps.size, CASES[name]['joint_velocity_limit'] * DT)
        rate[299:] = np.maximum(rate[299:], RETUNED_VELOCITY_LIMIT * DT)   # during the ramp
        assert np.all(np.delete(steps - rate, 249) <= 1e-12), name
        assert np.any(steps[:249] >= rate[:249] - 1e-12), name
        assert np.all(np.abs(command) <= CASES[name]['joint_position_limit']), name


def _write() -> None:
    arrays = {}
    for name, params in CASES.items():
        for key, values in _outputs(params).items():
            arrays[f'{name}/{key}'] = values
    FIXTURE.parent.mkdir(exist_ok=True)
    np.savez_compressed(FIXTURE, **arrays)
    print(f'wrote {FIXTURE} ({len(arrays)} arrays)')


if __name__ == '__main__':
    if sys.argv[1:] != ['--write']:
        sys.exit('usage: test_controller_golden.py --write')
    _write()
