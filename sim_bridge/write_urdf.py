"""Console script ``write_urdf``: the robot's URDF for a set of the bridge's parameters.

    ros2 run shape_compliance write_urdf --params-file my_sim.yaml -o my_robot.urdf
    ros2 run shape_compliance write_urdf -p scenario:=hexapod_stand \
        -p description.ros2_control:=true -o hexapod.urdf

The text is the bridge's own ``robot_description`` for the same parameters
(:func:`sim_bridge.plant_config.robot_description_urdf`), so robot_state_publisher can publish
it in the bridge's place (``-p description.publish:=false``). It writes a file, never stdout,
where the simulator's import prints its banner. The package installs
``urdf/snake.urdf`` and ``urdf/hexapod.urdf``, this script's output for :data:`INSTALLED`
(a test fails when they are stale); ``write_urdf --installed DIR`` writes them again.
"""

import argparse
from pathlib import Path
import sys
from typing import Any, Dict, List, Optional, Tuple

from shape_compliance.params.files import read_parameter_file
from shape_compliance.params.schema import flat_parameters
import yaml

from .plant_config import robot_description_urdf

#: The installed URDFs: file name -> (the bridge's parameter file in config/, parameters on top).
#: With the ``<ros2_control>`` block: robot.launch.py's ``ros2_control:=true`` needs it, and
#: the other readers (robot_state_publisher, RViz) pass it by.
INSTALLED: Dict[str, Tuple[str, Dict[str, Any]]] = {
    'snake.urdf': ('bridge/sim_snake.yaml', {'description.ros2_control': True}),
    'hexapod.urdf': ('bridge/sim_hexapod.yaml', {'description.ros2_control': True}),
}


def urdf_text(files: List[str], overrides: Dict[str, Any]) -> str:
    """The URDF for parameter files (in order) and parameters set on top.

    :param files: the bridge's parameter files (keyed ``/**:``).
    :param overrides: flat parameters that win over the files.
    :return: the URDF.
    :raises ValueError: on a bad file or parameter.
    """
    params: Dict[str, Any] = {}
    for path in files:
        params.update(flat_parameters(read_parameter_file(path)))
    params.update(overrides)
    return robot_description_urdf(params)


def installed_urdf(name: str, config_dir: Path) -> str:
    """The text one of the installed URDFs must have.

    :param name: a key of :data:`INSTALLED`.
    :param config_dir: the package's config directory.
    :return: the URDF.
    """
    file, overrides = INSTALLED[name]
    return urdf_text([str(Path(config_dir) / file)], overrides)


def _parameter(text: str) -> Tuple[str, Any]:
    name, sep, value = text.partition(':=')
    if not sep or not name:
        raise argparse.ArgumentTypeError(f'expected NAME:=VALUE, got {text!r}')
    # As ROS reads -p values: YAML.
    return name, yaml.safe_load(value) if value else ''


def main(argv: Optional[List[str]] = None) -> int:
    """Write the URDF; exit code 2 on a bad parameter or file."""
    parser = argparse.ArgumentParser(prog='write_urdf', description=__doc__.split('\n\n')[0])
    parser.add_argument('--params-file', action='append', default=[], metavar='FILE',
                        help="the bridge's parameter file (repeatable; later ones win)")
    parser.add_argument('-p', dest='parameters', action='append', default=[],
                        type=_parameter, metavar='NAME:=VALUE',
                        help='a bridge parameter on top of the files (repeatable)')
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument('-o', '--output', metavar='FILE', help='the URDF file to write')
    what.add_argument('--installed', metavar='DIR',
                      help=f"write the package's {', '.join(INSTALLED)} into DIR, from the "
                           'config directory next to it')
    args = parser.parse_args(argv)
    try:
        if args.installed:
            out = Path(args.installed)
            for name in INSTALLED:
                (out / name).write_text(installed_urdf(name, out.parent / 'config'),
                                        encoding='utf-8')
            return 0
        text = urdf_text(args.params_file, dict(args.parameters))
    except (OSError, ValueError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    Path(args.output).write_text(text, encoding='utf-8')
    return 0


if __name__ == '__main__':
    sys.exit(main())
