"""Where the package's installed files are: one resolver for share directories and config/.

A colcon install finds a package's ``share/<package>`` through the ament index; the venv's pip
install has no index, and puts ``share/`` under the interpreter's prefix (or next to
``lib/pythonX.Y/`` for wheel-based ROS packages). A source checkout (the editable install)
keeps ``config/`` at the repository's top. Everything that reads the package's files (config,
scenarios, message definitions) asks here.
"""

import functools
import importlib.util
import os
from pathlib import Path
import sys
from typing import List

PACKAGE = 'shape_compliance'

#: config/ of the source tree (present in a checkout and its editable install only).
SOURCE_CONFIG = Path(__file__).resolve().parents[2] / 'config'


class ResourceNotFoundError(LookupError):
    """An installed package or file that is not there."""


def _prefix_candidates(package: str) -> List[Path]:
    prefixes = [Path(p) for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    prefixes.append(Path(sys.prefix))
    # Wheel-based installs (no sourced setup script) put share/ next to lib/pythonX.Y/: walk up
    # from the package's Python module to find it.
    try:
        spec = importlib.util.find_spec(package)
    except (ImportError, ValueError):
        spec = None
    if spec is not None and spec.origin:
        prefixes.extend(Path(spec.origin).resolve().parents)
    return prefixes


@functools.lru_cache(maxsize=None)
def package_share_directory(package: str) -> Path:
    """Return the ``share/<package>`` directory of an installed ROS package.

    Uses the ament index when ``AMENT_PREFIX_PATH`` is set, and otherwise looks next to the
    Python interpreter's prefix and the package's Python module (pip-installed ROS wheels).

    :param package: the ROS package name
    :return: the package's share directory
    :raises ResourceNotFoundError: if the package is not installed
    """
    try:
        from ament_index_python.packages import get_package_share_directory
        return Path(get_package_share_directory(package))
    except Exception:
        # An unset AMENT_PREFIX_PATH raises OSError, an unknown package a LookupError.
        pass
    for prefix in _prefix_candidates(package):
        candidate = prefix / 'share' / package
        if candidate.is_dir():
            return candidate
    raise ResourceNotFoundError(f'package {package!r} is not installed (no share/{package})')


def config_dir() -> Path:
    """The package's config directory: the source tree's, else the installed share's.

    :return: the directory.
    :raises ResourceNotFoundError: if neither exists.
    """
    if SOURCE_CONFIG.is_dir():
        return SOURCE_CONFIG
    return package_share_directory(PACKAGE) / 'config'
