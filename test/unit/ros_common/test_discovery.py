"""The localhost discovery profile: what it sets, and when the launchers give it."""

import xml.etree.ElementTree as ElementTree

from shape_compliance.experiments.launch import private_ros_env
from shape_compliance.ros_common.discovery import (discovery_environment, localhost_profile,
                                                   PROFILE_VARIABLES)

NS = {'f': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}


def test_the_profile_is_a_default_participant_profile_announcing_every_fifth_of_a_second():
    root = ElementTree.parse(localhost_profile()).getroot()
    participants = root.findall('f:participant', NS)
    assert [p.get('is_default_profile') for p in participants] == ['true']
    period = participants[0].find('f:rtps/f:builtin/f:discovery_config/f:leaseAnnouncement', NS)
    seconds = int(period.find('f:sec', NS).text) + 1e-9 * int(period.find('f:nanosec', NS).text)
    assert seconds == 0.2
    # Nothing else is changed: the lease, the transports and the QoS stay Fast DDS's.
    config = participants[0].find('f:rtps/f:builtin/f:discovery_config', NS)
    assert [child.tag.split('}')[1] for child in config] == ['leaseAnnouncement']


def test_given_unless_a_profile_or_another_middleware_is_named():
    assert discovery_environment({}) == {PROFILE_VARIABLES[0]: str(localhost_profile())}
    assert discovery_environment({'RMW_IMPLEMENTATION': 'rmw_fastrtps_cpp'})
    for named in PROFILE_VARIABLES:
        assert discovery_environment({named: '/their/profile.xml'}) == {}
    assert discovery_environment({'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'}) == {}


def test_private_environments_carry_it_and_keep_a_users_own():
    env = private_ros_env(7, base={})
    assert env[PROFILE_VARIABLES[0]] == str(localhost_profile())
    own = private_ros_env(7, base={PROFILE_VARIABLES[0]: '/their/profile.xml'})
    assert own[PROFILE_VARIABLES[0]] == '/their/profile.xml'
