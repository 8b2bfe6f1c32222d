"""Tests of the rosbag2-style ros2msg schemas."""

import pytest

from shape_compliance.recording.schema import (DEFINITION_DELIMITER, DefinitionNotFoundError,
                                               message_definition, msg_definition_text,
                                               normalize_type_name, package_share_directory,
                                               type_description_hash)

SEPARATOR = '\n' + DEFINITION_DELIMITER


def _msg_text(package: str, name: str) -> str:
    with open(package_share_directory(package) / 'msg' / f'{name}.msg', newline='') as stream:
        return stream.read()


def _msg_lines(text: str) -> list:
    return [line for line in text.splitlines() if line.startswith('MSG: ')]


def test_joint_state_is_exactly_what_rosbag2_writes():
    text = msg_definition_text('sensor_msgs/msg/JointState')
    expected = (_msg_text('sensor_msgs', 'JointState')
                + SEPARATOR + 'MSG: std_msgs/Header\n' + _msg_text('std_msgs', 'Header')
                + SEPARATOR + 'MSG: builtin_interfaces/Time\n'
                + _msg_text('builtin_interfaces', 'Time'))
    assert text == expected
    assert text.count('MSG: std_msgs/Header\n') == 1
    assert text.count('MSG: builtin_interfaces/Time\n') == 1
    # rosbag2 keeps the raw .msg text, comments included.
    assert text.startswith('# This is a message that holds data')
    assert text.count('=' * 80 + '\n') == 2
    assert '=' * 81 not in text


def test_short_and_full_type_names_agree():
    assert msg_definition_text('sensor_msgs/JointState') == \
        msg_definition_text('sensor_msgs/msg/JointState')
    assert normalize_type_name('std_msgs/Header') == 'std_msgs/msg/Header'
    with pytest.raises(ValueError):
        normalize_type_name('JointState')


def test_custom_gait_goal_status_includes_goal_and_header_once():
    definition = message_definition('shape_compliance_msgs/msg/GaitGoalStatus')
    assert definition.name == 'shape_compliance_msgs/msg/GaitGoalStatus'
    assert definition.encoding == 'ros2msg'
    # Dependencies in sorted order, depth first: GaitGoal brings Header (and Time) along, so
    # the root's own Header reference and ShapeGoal's find it already written.
    assert _msg_lines(definition.text) == [
        'MSG: shape_compliance_msgs/GaitGoal', 'MSG: std_msgs/Header',
        'MSG: builtin_interfaces/Time', 'MSG: shape_compliance_msgs/ShapeGoal']
    assert definition.text.startswith(_msg_text('shape_compliance_msgs', 'GaitGoalStatus'))
    assert 'float64[] window_amplitudes' in definition.text


def test_nested_arrays_and_sorted_dependency_order():
    text = msg_definition_text('geometry_msgs/msg/PoseWithCovarianceStamped')
    assert _msg_lines(text) == [
        'MSG: geometry_msgs/PoseWithCovariance', 'MSG: geometry_msgs/Pose',
        'MSG: geometry_msgs/Point', 'MSG: geometry_msgs/Quaternion', 'MSG: std_msgs/Header',
        'MSG: builtin_interfaces/Time']
    # Fixed-size arrays (float64[36] covariance) are parsed like unbounded ones.
    assert 'float64[36] covariance' in text


def test_field_forms(tmp_path, monkeypatch):
    # A throw-away package with every field form the .msg grammar allows.
    share = tmp_path / 'share' / 'fake_msgs' / 'msg'
    share.mkdir(parents=True)
    (share / 'Inner.msg').write_text('uint8 A=1\nstring<=10 bounded\nint32[<=3] small\n')
    (share / 'Outer.msg').write_text(
        '# comment naming std_msgs/Bool\n'
        'Header header\n'
        '  Inner[3] fixed\n'
        'Inner[] unbounded\n'
        'fake_msgs/Inner[<=2] bounded\n'
        'builtin_interfaces/Time stamp  # trailing comment\n'
        'wstring wide\n'
        'string<=5[2] names\n')
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(tmp_path))
    (tmp_path / 'share' / 'ament_index' / 'resource_index' / 'packages').mkdir(parents=True)
    (tmp_path / 'share' / 'ament_index' / 'resource_index' / 'packages' / 'fake_msgs').touch()
    package_share_directory.cache_clear()
    try:
        text = msg_definition_text('fake_msgs/msg/Outer')
    finally:
        package_share_directory.cache_clear()
    assert _msg_lines(text) == ['MSG: builtin_interfaces/Time', 'MSG: fake_msgs/Inner',
                                'MSG: std_msgs/Header']
    assert 'std_msgs/Bool' not in _msg_lines(text)


def test_unknown_type_is_reported():
    with pytest.raises(DefinitionNotFoundError):
        msg_definition_text('sensor_msgs/msg/NoSuchType')
    with pytest.raises(DefinitionNotFoundError):
        message_definition('no_such_pkg/msg/Thing')


def test_type_description_hash_from_rosidl():
    assert type_description_hash('sensor_msgs/msg/JointState').startswith('RIHS01_')
    assert type_description_hash('shape_compliance_msgs/msg/ShapeState').startswith('RIHS01_')
