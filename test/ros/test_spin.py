"""run(): a node that has fallen behind still stops on SIGINT and SIGTERM, drained or not."""

import signal
import subprocess
import sys
import time

import pytest

pytestmark = pytest.mark.ros

# A node whose 200 Hz timer takes longer than its period: on a loaded machine every node of
# ours can be in this state, and EventsExecutor then never ends a spin slice on its own.
SCRIPT = """
import sys, time
from rclpy.node import Node
from shape_compliance.ros_common.spin import run

class Behind(Node):
    def __init__(self, stop):
        super().__init__('behind')
        self.ticks = 0
        self.create_timer(0.005, self.on_timer)

    def on_timer(self):
        self.ticks += 1
        if self.ticks == 20:
            print('behind', flush=True)
        end = time.perf_counter() + 0.008
        while time.perf_counter() < end:
            pass

sys.exit(run(Behind, ['behind'], on_stop=lambda node: print('stopped', flush=True),
             drain_s=float(sys.argv[1])))
"""


@pytest.mark.parametrize('drain_s', [0.0, 0.5], ids=['no drain', 'drain'])
@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_a_node_behind_its_timer_stops_on_a_signal(ros_env, tmp_path, signum, drain_s):
    log = tmp_path / 'out.txt'
    with open(log, 'w') as out:
        proc = subprocess.Popen([sys.executable, '-c', SCRIPT, str(drain_s)], env=ros_env,
                                stdout=out, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 60.0
        while 'behind' not in log.read_text() and proc.poll() is None:
            assert time.monotonic() < deadline, log.read_text()
            time.sleep(0.05)
        proc.send_signal(signum)
        # A bound on a hang, not a timing claim: before the fix it never exited.
        assert proc.wait(timeout=60) == 0, log.read_text()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert 'stopped' in log.read_text()
