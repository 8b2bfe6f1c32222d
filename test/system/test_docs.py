"""The README is short and in a user's order; every docs/ page is linked, every link lands.

The README has what a new user needs first (what it is, the Jazzy quick start, the venv's two
commands, the nodes and topics) and links the rest: each page of docs/ is linked from it, and
every relative link of the README and of the pages names a file that exists (and a heading of
it, where it names one).
"""

from pathlib import Path
import re

import pytest

REPO = Path(__file__).resolve().parents[2]
README = REPO / 'README.md'
#: The user documentation: docs/*.md and the README of each folder (docs/results/); the other
#: Markdown files under docs/ are generated results, reached from those pages.
PAGES = sorted((REPO / 'docs').glob('*.md')) + sorted((REPO / 'docs').glob('*/README.md'))
MARKDOWN = sorted((REPO / 'docs').rglob('*.md'))
MAX_README_LINES = 250
LINK = re.compile(r'\]\(([^)\s]+)\)')


def anchors(path):
    """The anchors of a Markdown file's headings, as GitHub makes them."""
    found, fenced = set(), False
    for line in path.read_text(encoding='utf-8').splitlines():
        if line.startswith('```'):
            fenced = not fenced
        elif not fenced and line.startswith('#'):
            title = line.lstrip('#').strip().lower()
            found.add(re.sub(r'[^\w\- ]', '', title).replace(' ', '-'))
    return found


def links(path):
    """The relative link targets of a Markdown file, outside code blocks."""
    text = re.sub(r'```.*?```', '', path.read_text(encoding='utf-8'), flags=re.S)
    return [t for t in LINK.findall(text) if not re.match(r'[a-z]+:', t)]


def test_the_readme_is_short_and_in_a_users_order():
    text = README.read_text(encoding='utf-8')
    assert len(text.splitlines()) <= MAX_README_LINES
    order = ['## Quick start on ROS 2 Jazzy', 'rosdep install', 'colcon build', 'ros2 launch',
             'ros2 bag info', 'ros2 bag play', '## Without ROS: two commands',
             '## Nodes and topics', '## Documentation']
    places = [text.find(part) for part in order]
    assert -1 not in places and places == sorted(places), dict(zip(order, places))


def test_every_docs_page_is_linked_from_the_readme():
    linked = {(README.parent / t.split('#')[0]).resolve() for t in links(README)}
    assert PAGES
    missing = [str(p.relative_to(REPO)) for p in PAGES if p.resolve() not in linked]
    assert not missing, f'docs pages not linked from README.md: {missing}'


@pytest.mark.parametrize('path', [README] + MARKDOWN, ids=lambda p: str(p.relative_to(REPO)))
def test_every_relative_link_resolves(path):
    for target in links(path):
        file, _, anchor = target.partition('#')
        where = (path.parent / file).resolve() if file else path
        assert where.exists(), f'{path.name}: {target} does not exist'
        if anchor and where.suffix == '.md':
            assert anchor in anchors(where), f'{path.name}: {target} names no heading'
