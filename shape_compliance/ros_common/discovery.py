"""The Fast DDS participant profile of a graph on one machine, and when to give it.

``config/fastdds/localhost.xml`` makes every participant announce itself every 0.2 s, so a
node started (or restarted) beside running ones matches them within a fraction of a second
instead of waiting for Fast DDS's next periodic announcement (docs/start_and_load.md). The
package's launchers give it to the processes they start unless the environment already
names a profile, or the middleware is not Fast DDS.
"""

from pathlib import Path
from typing import Dict, Mapping

from shape_compliance.ros_common.resources import config_dir

#: The variables Fast DDS (2.x, Jazzy's) reads its XML profiles from.
PROFILE_VARIABLES = ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE')

#: The middleware implementations that read them.
FAST_DDS = ('rmw_fastrtps_cpp', 'rmw_fastrtps_dynamic_cpp')


def localhost_profile() -> Path:
    """The profile file.

    :return: its path (installed under share/shape_compliance/config/fastdds/).
    """
    return config_dir() / 'fastdds' / 'localhost.xml'


def discovery_environment(env: Mapping[str, str]) -> Dict[str, str]:
    """The variables to add to ``env`` so that the graph's processes use the profile.

    :param env: the environment the processes would get.
    :return: ``{FASTRTPS_DEFAULT_PROFILES_FILE: path}``, or nothing where ``env`` names a
        profile already or another middleware (``RMW_IMPLEMENTATION``).
    """
    if any(name in env for name in PROFILE_VARIABLES):
        return {}
    if env.get('RMW_IMPLEMENTATION', FAST_DDS[0]) not in FAST_DDS:
        return {}
    return {PROFILE_VARIABLES[0]: str(localhost_profile())}
