"""Shared fixtures: tests that start nodes get a private ROS domain and localhost discovery."""

import os

import pytest

from shape_compliance.experiments.launch import lease_domain, private_ros_env
from shape_compliance.ros_common.discovery import PROFILE_VARIABLES


def pytest_collection_modifyitems(config, items):
    """Mark every test that starts ROS (they all take a private domain from `ros_env`)."""
    for item in items:
        if 'ros_env' in getattr(item, 'fixturenames', ()):
            item.add_marker(pytest.mark.ros)


@pytest.fixture
def ros_env():
    """Environment (and this process's os.environ) on a ROS domain leased for this test alone.

    The lease also keeps out test runs in other checkouts and experiments on the same machine.
    """
    with lease_domain() as domain:
        env = private_ros_env(domain)
        # The test's own participants discover as the nodes do (the same discovery profile).
        keys = ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE') + PROFILE_VARIABLES
        saved = {k: os.environ.get(k) for k in keys}
        for key in keys:
            if key in env:
                os.environ[key] = env[key]
        yield env
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
