"""package.xml declares what the code imports, with rosdep keys that exist; LICENSE is there.

The rosdep keys were looked up in rosdistro's rosdep/python.yaml (2026-08): python3-numpy,
python3-yaml, python3-matplotlib, python3-pytest, python3-hypothesis and python3-pybullet-pip
exist; mcap and distributed have no key (neither python3-mcap nor python3-mcap-pip), so the
README names pip for them.
"""

import ast
from pathlib import Path
import xml.etree.ElementTree as ElementTree

from test_architecture import GRAPH, ROS

REPO = Path(__file__).resolve().parents[1]
ROSDEP_KEYS = {'python3-numpy', 'python3-yaml', 'python3-matplotlib', 'python3-pytest',
               'python3-hypothesis', 'python3-pybullet-pip'}
#: ROS packages named by the launch files and the graph (ROS packages, not rosdep keys).
ROS_PACKAGES = ROS | {'robot_state_publisher', 'ament_flake8', 'ament_pep257'}


def depends(kind):
    root = ElementTree.parse(REPO / 'package.xml').getroot()
    return [element.text.strip() for element in root.iter(kind)]


def test_every_ros_package_the_code_imports_is_an_exec_depend():
    imported = {target for edges in GRAPH.values() for target in edges if target in ROS}
    for path in (REPO / 'launch').glob('*.py'):
        tree = ast.parse(path.read_text(encoding='utf-8'))
        imported |= {node.module.split('.')[0] for node in ast.walk(tree)
                     if isinstance(node, ast.ImportFrom) and node.module} & ROS
    # The launch actions import launch and launch_ros inside functions: counted above.
    assert {'rclpy', 'launch', 'launch_ros'} <= imported
    missing = imported - set(depends('exec_depend'))
    assert not missing, f'package.xml lacks <exec_depend> for {sorted(missing)}'


def test_every_key_is_a_ros_package_or_an_existing_rosdep_key():
    for kind in ('exec_depend', 'test_depend', 'build_depend', 'depend'):
        for key in depends(kind):
            assert key in ROS_PACKAGES or key in ROSDEP_KEYS, \
                f'<{kind}>{key}</{kind}> is neither a ROS package nor a rosdep key'


def test_license_is_the_apache_2_text_package_xml_names():
    root = ElementTree.parse(REPO / 'package.xml').getroot()
    assert root.find('license').text == 'Apache-2.0'
    text = (REPO / 'LICENSE').read_text(encoding='utf-8')
    assert 'Apache License' in text and 'Version 2.0, January 2004' in text
    assert 'END OF TERMS AND CONDITIONS' in text and len(text.splitlines()) > 190
    changelog = (REPO / 'CHANGELOG.rst').read_text(encoding='utf-8')
    version = root.find('version').text
    assert 'Changelog for package shape_compliance' in changelog and f'\n{version} (' in changelog
