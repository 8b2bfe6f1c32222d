"""thread_priority: the control thread under SCHED_FIFO when allowed, a warning otherwise."""

import subprocess
import sys

SCRIPT = """
import os, sys
from shape_compliance.ros_common.spin import set_realtime_priority

class Log:
    def info(self, text): print('info', text)
    def warning(self, text): print('warning', text)

assert set_realtime_priority(0, Log()) is False
assert os.sched_getscheduler(0) == os.SCHED_OTHER
ok = set_realtime_priority(int(sys.argv[1]), Log())
policy = os.sched_getscheduler(0)
print('result', ok, policy == os.SCHED_FIFO, os.sched_getparam(0).sched_priority)
"""


def _run(priority: int) -> str:
    proc = subprocess.run([sys.executable, '-c', SCRIPT, str(priority)], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_priority_is_set_or_refused_with_a_warning():
    out = _run(10)
    if 'result True' in out:
        assert 'result True True 10' in out and 'SCHED_FIFO priority 10' in out
    else:
        # Not permitted here (no CAP_SYS_NICE): the thread keeps the normal scheduler.
        assert 'result False False 0' in out and 'warning could not set SCHED_FIFO' in out


def test_priority_beyond_the_range_is_refused():
    out = _run(150)
    assert 'result False False 0' in out and 'warning' in out
