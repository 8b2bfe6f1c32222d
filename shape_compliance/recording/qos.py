"""QoS profiles in the form rosbag2 (metadata version 9, ROS 2 Jazzy) stores them.

rosbag2 records, per topic, the QoS profiles its publishers offered: in ``metadata.yaml`` as a
YAML list, in the MCAP channel's ``offered_qos_profiles`` entry as the same list dumped to a YAML
string. Since version 9 the policies are names (``reliable``, ``keep_last``...), older versions
used the rmw enum integers; both are read here, names are written.
"""

from typing import Any, Dict, List, Mapping, Sequence, Union

import yaml

__all__ = ['QosProfiles', 'normalize_qos_profiles', 'qos_profile_to_dict',
           'serialize_qos_profiles']

# rmw enum values, for profiles written by metadata versions up to 8.
_POLICY_NAMES = {
    'history': {0: 'system_default', 1: 'keep_last', 2: 'keep_all', 3: 'unknown'},
    'reliability': {0: 'system_default', 1: 'reliable', 2: 'best_effort', 3: 'unknown',
                    4: 'best_available'},
    'durability': {0: 'system_default', 1: 'transient_local', 2: 'volatile', 3: 'unknown',
                   4: 'best_available'},
    'liveliness': {0: 'system_default', 1: 'automatic', 2: 'manual_by_node',
                   3: 'manual_by_topic', 4: 'unknown', 5: 'best_available'},
}
_INFINITE_NS = 0x7FFFFFFFFFFFFFFF
_DURATION_KEYS = ('deadline', 'lifespan', 'liveliness_lease_duration')

QosProfiles = Union[None, str, Sequence[Any]]


def _duration(value: Any) -> Dict[str, int]:
    if isinstance(value, Mapping):
        return {'sec': int(value.get('sec', 0)), 'nsec': int(value.get('nsec', 0))}
    nanoseconds = getattr(value, 'nanoseconds', value)
    nanoseconds = _INFINITE_NS if nanoseconds is None else int(nanoseconds)
    return {'sec': nanoseconds // 1_000_000_000, 'nsec': nanoseconds % 1_000_000_000}


def _policy(kind: str, value: Any) -> str:
    if isinstance(value, str):
        return value.lower()
    name = getattr(value, 'name', None)  # an rclpy policy enum
    if isinstance(name, str):
        return name.lower()
    return _POLICY_NAMES[kind].get(int(value), 'unknown')


def qos_profile_to_dict(profile: Any) -> Dict[str, Any]:
    """Return one QoS profile as rosbag2's version-9 mapping.

    :param profile: an ``rclpy.qos.QoSProfile`` (e.g. from ``get_publishers_info_by_topic``) or a
        mapping with rosbag2's keys, with policy names or rmw enum integers
    :return: mapping with history, depth, reliability, durability, deadline, lifespan,
        liveliness, liveliness_lease_duration and avoid_ros_namespace_conventions
    """
    if isinstance(profile, Mapping):
        def get(key: str, default: Any) -> Any:
            return profile.get(key, default)
    else:
        def get(key: str, default: Any) -> Any:
            return getattr(profile, key, default)
    return {
        'history': _policy('history', get('history', 3)),
        'depth': int(get('depth', 0)),
        'reliability': _policy('reliability', get('reliability', 3)),
        'durability': _policy('durability', get('durability', 3)),
        'deadline': _duration(get('deadline', None)),
        'lifespan': _duration(get('lifespan', None)),
        'liveliness': _policy('liveliness', get('liveliness', 3)),
        'liveliness_lease_duration': _duration(get('liveliness_lease_duration', None)),
        'avoid_ros_namespace_conventions': bool(get('avoid_ros_namespace_conventions', False)),
    }


def normalize_qos_profiles(profiles: QosProfiles) -> List[Dict[str, Any]]:
    """Return offered QoS profiles as a list of rosbag2 version-9 mappings.

    :param profiles: None or ``''`` (none known); a YAML string as found in ``metadata.yaml`` or
        an MCAP channel (any metadata version); or a sequence of ``QoSProfile`` objects or
        mappings
    :return: list of mappings, see :func:`qos_profile_to_dict`
    :raises ValueError: if a string is not a YAML list of profiles
    """
    if profiles is None:
        return []
    if isinstance(profiles, str):
        if not profiles.strip():
            return []
        try:
            profiles = yaml.safe_load(profiles)
        except yaml.YAMLError as exc:
            raise ValueError(f'offered_qos_profiles is not YAML: {exc}') from None
        if profiles is None:
            return []
        if not isinstance(profiles, list):
            raise ValueError('offered_qos_profiles must be a YAML list of QoS profiles')
    return [qos_profile_to_dict(profile) for profile in profiles]


def serialize_qos_profiles(profiles: Sequence[Mapping[str, Any]]) -> str:
    """Return profiles as the YAML string rosbag2 puts in an MCAP channel's metadata.

    :param profiles: normalized profiles, see :func:`normalize_qos_profiles`
    :return: YAML text of the list, ``''`` for no profiles
    """
    if not profiles:
        return ''
    return yaml.safe_dump([dict(p) for p in profiles], sort_keys=False,
                          default_flow_style=False)
