"""package.xml declares what the code imports; the README's rosdep step resolves it; LICENSE.

The rosdep step is checked the way rosdep runs it: its package finder
(``catkin_pkg.packages.find_packages``) over the recipe's ``--from-paths``, then every
dependency of the packages found is either one of them (``--ignore-src``) or a key of the
rosdep database, here the snapshot in test/data/rosdep_keys.yaml (the keys we use, from
rosdistro at a named commit).
"""

import ast
from pathlib import Path
import re
import shlex
import xml.etree.ElementTree as ElementTree

from catkin_pkg.packages import find_packages
import yaml

from shape_compliance.ros_common.graph import config_path
from house import GRAPH, ROS

REPO = Path(__file__).resolve().parents[2]
#: Where the README's recipe clones the repository, relative to the workspace.
CLONE = Path('src/shape_compliance')
ROSDEP = yaml.safe_load((REPO / 'test' / 'data' / 'rosdep_keys.yaml').read_text())
ROSDEP_KEYS = set(ROSDEP['ros_packages']) | set(ROSDEP['system_keys'])
DEPEND_KINDS = ('build_depends', 'buildtool_depends', 'build_export_depends',
                'buildtool_export_depends', 'exec_depends', 'test_depends', 'doc_depends')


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


def recipe_command(tool):
    """The README's ``rosdep install`` or ``colcon build`` line, as words."""
    readme = (REPO / 'README.md').read_text(encoding='utf-8')
    lines = [line for line in readme.splitlines() if line.startswith(f'{tool} ')]
    assert len(lines) == 1, f'the README has {len(lines)} {tool} lines, not one'
    return shlex.split(lines[0], comments=True)


def recipe_paths(words, option):
    """The paths after `option` in the recipe's command."""
    paths = words[words.index(option) + 1:]
    return paths[:next((i for i, w in enumerate(paths) if w.startswith('-')), len(paths))]


def workspace_packages(tmp_path, paths):
    """What rosdep's package finder sees at `paths` of the recipe's workspace (this checkout)."""
    clone = tmp_path / 'ws' / CLONE
    clone.parent.mkdir(parents=True)
    clone.symlink_to(REPO, target_is_directory=True)
    found = {}
    for path in paths:
        for package in find_packages(str(tmp_path / 'ws' / path)).values():
            found[package.name] = package
    return found


def test_the_rosdep_step_resolves_every_dependency_of_both_packages(tmp_path):
    words = recipe_command('rosdep')
    assert words[:2] == ['rosdep', 'install'] and '--ignore-src' in words
    paths = recipe_paths(words, '--from-paths')
    found = workspace_packages(tmp_path, paths)
    assert set(found) == {'shape_compliance', 'shape_compliance_msgs'}, sorted(found)
    for package in found.values():
        for kind in DEPEND_KINDS:
            for dep in getattr(package, kind):
                assert dep.name in found or dep.name in ROSDEP_KEYS, \
                    f'{package.name}: {kind} {dep.name} is neither a package of the recipe\'s ' \
                    f'paths nor a rosdep key (test/data/rosdep_keys.yaml)'
    # colcon builds the very packages rosdep resolved.
    assert recipe_paths(recipe_command('colcon'), '--base-paths') == paths


def test_rosdep_from_src_alone_would_not_see_the_messages(tmp_path):
    # Why the recipe names msg_defs/: the finder stops at the repository's package.xml.
    assert set(workspace_packages(tmp_path, ['src'])) == {'shape_compliance'}


def test_the_rosdep_snapshot_names_its_source_and_what_each_key_installs():
    assert re.fullmatch(r'ros/rosdistro@[0-9a-f]{40}', ROSDEP['rosdistro'])
    for key, entry in ROSDEP['ros_packages'].items():
        assert set(entry) == {'repository', 'version'}, key
    for key, entry in ROSDEP['system_keys'].items():
        assert set(entry['ubuntu']) <= {'apt', 'pip'} and entry['ubuntu'], key
    # mcap-ros2-support brings mcap, which the recorder imports.
    assert ROSDEP['system_keys']['mcap-ros2-support']['ubuntu'] == {'pip': ['mcap-ros2-support']}
    assert 'mcap-ros2-support' in depends('exec_depend')


def test_license_is_the_apache_2_text_package_xml_names():
    root = ElementTree.parse(REPO / 'package.xml').getroot()
    assert root.find('license').text == 'Apache-2.0'
    text = (REPO / 'LICENSE').read_text(encoding='utf-8')
    assert 'Apache License' in text and 'Version 2.0, January 2004' in text
    assert 'END OF TERMS AND CONDITIONS' in text and len(text.splitlines()) > 190
    changelog = (REPO / 'CHANGELOG.rst').read_text(encoding='utf-8')
    version = root.find('version').text
    assert 'Changelog for package shape_compliance' in changelog and f'\n{version} (' in changelog


def ros2_lines(text):
    """(verb, executable or launch file, [argument words]) of every ``ros2 run|launch`` of ours."""
    pattern = re.compile(r'ros2 (run|launch) shape_compliance ([\w.<>-]+)((?:[ \t]*\n?[ \t]*'
                         r'(?!ros2 )[^\s`#]+)*)')
    for match in pattern.finditer(text):
        yield match.group(1), match.group(2), match.group(3).split()


def installed(path):
    """The file of this checkout that the install tree's `path` is (setup.py installs it)."""
    share = 'install/shape_compliance/share/shape_compliance/'
    assert path.startswith(share), f'{path}: not a file the install tree has'
    return REPO / path[len(share):]


def test_the_docs_ros2_lines_name_only_what_the_install_tree_has():
    from shape_compliance.experiments.launch import GRAPHS
    from repo_facts import console_scripts, SCHEMAS
    lines = [line for path in [REPO / 'README.md', *sorted((REPO / 'docs').glob('*.md'))]
             for line in ros2_lines(path.read_text(encoding='utf-8'))]
    assert {verb for verb, _, _ in lines} == {'run', 'launch'}
    scripts = console_scripts()
    for verb, name, words in lines:
        if name == '<exe>' or name == '<file>':
            continue
        if verb == 'run':
            assert name in scripts, f'ros2 run shape_compliance {name}: no such executable'
            schema = SCHEMAS.get('sim_bridge' if name == 'write_urdf' else name)
            for flag, word in zip(words, words[1:]):
                if flag == '-p' and schema is not None:
                    assert word.split(':=')[0] in schema.names(), f'{name}: {word}'
            continue
        # setup.py installs launch/*.launch.py (test_colcon_build finds them installed).
        assert (REPO / 'launch' / name).is_file(), f'no launch file {name}'
        known = {a.name for a in GRAPHS[name.split('.')[0]][0]}
        for word in words:
            if ':=' in word:
                arg, value = word.split(':=', 1)
                assert arg in known, f'{name} has no argument {arg!r} ({sorted(known)})'
                if arg in ('controller_config', 'bridge_config'):
                    assert config_path(value, REPO / 'config').is_file(), word
                if arg == 'description':
                    assert installed(value).is_file(), word
