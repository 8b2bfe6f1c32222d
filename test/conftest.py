"""Shared fixtures: tests that start nodes get a private ROS domain and localhost discovery."""

import itertools
import os

import pytest

from shape_compliance.experiments.launch import private_ros_env

# Domains 0-101 map to valid Fast DDS ports; each test takes its own, offset by the pid so
# that two test runs on one machine do not share one either.
_DOMAINS = itertools.count(1 + (os.getpid() % 10) * 9)


def pytest_collection_modifyitems(config, items):
    """Mark every test that starts ROS (they all take a private domain from `ros_env`)."""
    for item in items:
        if 'ros_env' in getattr(item, 'fixturenames', ()):
            item.add_marker(pytest.mark.ros)


@pytest.fixture
def ros_env():
    """Environment (and this process's os.environ) on a fresh private ROS domain."""
    domain = 10 + next(_DOMAINS) % 80
    env = private_ros_env(domain)
    saved = {k: os.environ.get(k) for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')}
    os.environ['ROS_DOMAIN_ID'] = env['ROS_DOMAIN_ID']
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    yield env
    for key, value in saved.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value
