"""Smoke test of one set-up environment: imports, a controller, one short Fig. 2 run.

Run with the venv's Python (``tools/run.sh smoke --python 3.11`` builds that venv first). It
proves in well under a minute what the full suite would find first on another Python: the
wheels import, the rosidl message package built against this Python and numpy serializes,
the factory builds the Fig. 2 controller, and a shortened Fig. 2 run in fast mode (PyBullet,
the controller core, matplotlib) produces finite curves in which the push flattens the wave.
Exit 0 on success, 1 with one line naming the step that failed.
"""

import math
from pathlib import Path
import platform
import sys
import tempfile
import time

REPO = Path(__file__).resolve().parents[1]

#: Fig. 2 shortened: the pushes from 0.5 s to 1.5 s, the run ends 0.5 s after release.
FIG2_SHORT = {'duration': 2.0, 'push_start': 0.5, 'push_end': 1.5}


def check_imports() -> str:
    """Import what the package needs at run time; serialize one message of each type.

    :return: the versions, for the summary line.
    """
    import matplotlib
    import mcap  # noqa: F401
    import numpy
    import pybullet  # noqa: F401
    import rclpy  # noqa: F401
    from rclpy.serialization import deserialize_message, serialize_message
    import shape_compliance  # noqa: F401
    from shape_compliance_msgs.msg import GaitGoal, GaitGoalStatus, ShapeState
    import sim_bridge  # noqa: F401

    goal = GaitGoal(amplitude=0.8, window_amplitudes=[0.1, 0.2])
    back = deserialize_message(serialize_message(goal), GaitGoal)
    if list(back.window_amplitudes) != [0.1, 0.2]:
        raise RuntimeError('GaitGoal does not survive serialization')
    for cls in (GaitGoalStatus, ShapeState):
        deserialize_message(serialize_message(cls()), cls)
    return f'numpy {numpy.__version__}, matplotlib {matplotlib.__version__}'


def check_controller() -> None:
    """Build the Fig. 2 controller with the factory and step it once."""
    import numpy as np
    from shape_compliance.experiments.configs import controller_dict
    from shape_compliance.control.factory import build_controller

    # The factory's keys of the node's parameter file (node-only keys such as rate dropped).
    controller = build_controller(controller_dict(
        str(REPO / 'config' / 'controllers' / 'fig2_whole_body.yaml')))
    effort = np.zeros(len(controller.nominal_command()))
    out = controller.step(0.005, effort)
    if not np.all(np.isfinite(out.command)):
        raise RuntimeError('the first command is not finite')


def check_fig2(output: Path) -> str:
    """One shortened Fig. 2 run in fast mode.

    :param output: results directory (PNG, table).
    :return: what it measured, for the summary line.
    """
    import yaml
    from shape_compliance.experiments.figures.fig2 import analyse_trace
    from shape_compliance.experiments.runner import run_experiment
    from shape_compliance.experiments.trace import Trace
    from sim_bridge.plant.scenarios import resolve_scenario_path

    started = time.monotonic()
    source = resolve_scenario_path('fig2_push')
    world = yaml.safe_load(source.read_text())
    start = world['start']
    start['controller_config'] = str((source.parent / start['controller_config']).resolve())
    for push in world['pushes']:
        push.update(start=FIG2_SHORT['push_start'], end=FIG2_SHORT['push_end'])
    scenario = output / 'fig2_short.yaml'
    scenario.write_text(yaml.safe_dump(world))
    run_experiment('fig2', 'fast', output=output, jobs=1, log=lambda _: None,
                   overrides={'duration': FIG2_SHORT['duration'], 'scenario': str(scenario)})
    trace = Trace.load(output / 'runs' / 'fig2-fast' / 'fig2-v0' / 'trace.npz')
    result = analyse_trace(trace, FIG2_SHORT['push_start'], FIG2_SHORT['push_end'])
    if result.non_finite:
        raise RuntimeError(f'non-finite values in the trace: {result.non_finite}')
    if not (math.isfinite(result.drop) and result.drop > 0.05):
        raise RuntimeError(f'the push did not flatten the wave (A_d drop {result.drop:.3f})')
    if not (output / 'fig2_fast.png').stat().st_size:
        raise RuntimeError('fig2_fast.png is empty')
    return (f'Fig. 2 ({FIG2_SHORT["duration"]:.0f} s) A_d drop {100 * result.drop:.1f} %, '
            f'{time.monotonic() - started:.1f} s')


def main() -> int:
    """Run the three checks; one line per failure or one summary line.

    :return: 0 when all pass, 1 otherwise.
    """
    version = platform.python_version()
    step = 'imports'
    try:
        versions = check_imports()
        step = 'controller'
        check_controller()
        step = 'fig2'
        with tempfile.TemporaryDirectory(prefix='shape_compliance_smoke_') as tmp:
            fig2 = check_fig2(Path(tmp))
    except Exception as exc:  # whatever fails is the smoke's answer, in one line
        print(f'[smoke] Python {version}: {step} failed: {type(exc).__name__}: {exc}',
              file=sys.stderr)
        return 1
    print(f'[smoke] Python {version} ({sys.prefix}): ok; {versions}; {fig2}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
