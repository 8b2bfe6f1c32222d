"""The start of a node, phase by phase, on an injected clock; the process's own start."""

import time

import pytest

from shape_compliance.ros_common.startup import process_started, StartupTimeline


def test_phases_and_the_line_that_reports_them():
    now = iter([10.25, 10.3, 11.0]).__next__
    startup = StartupTimeline(origin=10.0, now=now)
    startup.mark('imports', 10.2)
    startup.mark('node')            # 10.25
    startup.mark('first joint state')   # 10.3
    startup.mark('first tick')      # 11.0
    names, seconds = zip(*startup.phases())
    assert names == ('imports', 'node', 'first joint state', 'first tick')
    assert seconds == pytest.approx((0.2, 0.05, 0.05, 0.7))
    assert startup.total == pytest.approx(1.0)
    assert startup.line('first command') == (
        'first command 1.000 s after the process started: imports 0.200 s, node 0.050 s, '
        'first joint state 0.050 s, first tick 0.700 s')


def test_without_an_origin_the_first_mark_is_the_start():
    startup = StartupTimeline(now=iter([5.0, 5.5]).__next__)
    startup.mark('a')
    startup.mark('b')
    assert startup.phases() == [('a', 0.0), ('b', 0.5)] and startup.total == 0.5


def test_this_process_started_before_now_and_a_missing_stat_file_is_none(tmp_path):
    started = process_started()
    assert started is not None and started <= time.monotonic()
    assert process_started(stat_path=str(tmp_path / 'missing')) is None


def test_the_controller_node_imports_nothing_a_start_does_not_need():
    import subprocess
    import sys
    unneeded = ('difflib', 'ctypes.util', 'subprocess', 'tempfile', 'matplotlib', 'pybullet',
                'mcap', 'shape_compliance.experiments', 'sim_bridge')
    code = ('import sys, shape_compliance.nodes.controller_node; '
            f'print([m for m in {unneeded!r} if m in sys.modules])')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == '[]'
