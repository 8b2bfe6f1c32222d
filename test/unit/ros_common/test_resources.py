"""One resolver for the package's files: the source tree's config/, else the installed share."""

from pathlib import Path

import pytest

from shape_compliance.ros_common import resources
from shape_compliance.ros_common.resources import (config_dir, package_share_directory,
                                                   ResourceNotFoundError)
from sim_bridge.plant.scenarios import resolve_scenario_path

ROOT = Path(__file__).resolve().parents[3]


def test_a_checkout_reads_its_own_config():
    assert config_dir() == ROOT / 'config'
    assert resolve_scenario_path('fig9_platform') == ROOT / 'config' / 'scenarios' / \
        'fig9_platform.yaml'


def test_an_install_without_the_source_tree_reads_the_share_directory(tmp_path, monkeypatch):
    # A pip install with no ament index: share/ under the interpreter's prefix.
    installed = tmp_path / 'share' / 'shape_compliance' / 'config' / 'scenarios'
    installed.mkdir(parents=True)
    (installed / 'mine.yaml').write_text('robot: snake\n')
    monkeypatch.setattr(resources, 'SOURCE_CONFIG', tmp_path / 'no_checkout')
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(tmp_path))
    package_share_directory.cache_clear()
    try:
        assert config_dir() == tmp_path / 'share' / 'shape_compliance' / 'config'
        assert resolve_scenario_path('mine') == installed / 'mine.yaml'
    finally:
        package_share_directory.cache_clear()


def test_a_package_that_is_not_installed_is_named():
    with pytest.raises(ResourceNotFoundError, match='no_such_package'):
        package_share_directory('no_such_package')
