"""Start the package's nodes as separate processes on a private ROS domain, and stop them.

There is no ros2 launch on PyPI; this is the small part of it the experiments need:
console scripts started with an isolated environment (own ROS_DOMAIN_ID, localhost-only
discovery), logs to files, and a stop that sends SIGINT, then SIGTERM, then SIGKILL to the
whole process group, so nothing is left behind.
"""

import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import time
from typing import Dict, List, Optional, Sequence


def private_ros_env(domain_id: int, base: Optional[Dict[str, str]] = None) -> Dict[str, str]:
    """Environment for nodes that must not see or disturb any other ROS graph.

    :param domain_id: ROS_DOMAIN_ID to use (0-101 are safe with Fast DDS's port mapping).
    :param base: environment to start from (default os.environ).
    :return: a new environment dictionary.
    """
    env = dict(os.environ if base is None else base)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.pop('ROS_STATIC_PEERS', None)
    env['PYTHONUNBUFFERED'] = '1'
    return env


def executable(name: str) -> str:
    """Path of one of this package's console scripts, next to the running interpreter first."""
    here = Path(sys.executable).parent / name
    if here.exists():
        return str(here)
    found = shutil.which(name)
    if found is None:
        raise FileNotFoundError(f'executable {name!r} not found (is shape_compliance installed?)')
    return found


class ProcessGroup:
    """A set of node processes started together and always stopped together."""

    def __init__(self, env: Dict[str, str], log_dir: Path) -> None:
        """Prepare a group.

        :param env: environment for every process (see :func:`private_ros_env`).
        :param log_dir: directory for one `<name>.log` per process.
        """
        self.env = env
        self.log_dir = Path(log_dir)
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.procs: Dict[str, subprocess.Popen] = {}

    def start(self, name: str, command: Sequence[str]) -> subprocess.Popen:
        """Start `command` as process `name`, its output going to `<log_dir>/<name>.log`."""
        log = open(self.log_dir / f'{name}.log', 'wb')
        proc = subprocess.Popen(list(command), env=self.env, stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True)
        log.close()
        self.procs[name] = proc
        return proc

    def log(self, name: str) -> str:
        """What process `name` has printed so far."""
        path = self.log_dir / f'{name}.log'
        return path.read_text(errors='replace') if path.exists() else ''

    def wait(self, name: str, timeout: float) -> Optional[int]:
        """Wait for process `name` to exit; its exit code, or None on timeout."""
        try:
            return self.procs[name].wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            return None

    def stop(self, names: Optional[List[str]] = None, grace: float = 5.0) -> Dict[str, int]:
        """Stop processes (all by default): SIGINT, then SIGTERM, then SIGKILL.

        :param names: which processes, in order.
        :param grace: seconds to wait after each signal.
        :return: exit code of each stopped process.
        """
        codes = {}
        for name in names or list(self.procs):
            proc = self.procs[name]
            for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
                if proc.poll() is not None:
                    break
                try:
                    os.killpg(proc.pid, sig)
                except ProcessLookupError:
                    break
                try:
                    proc.wait(timeout=grace)
                except subprocess.TimeoutExpired:
                    continue
            codes[name] = proc.wait()
        return codes

    def __enter__(self) -> 'ProcessGroup':
        return self

    def __exit__(self, *exc) -> None:
        self.stop(grace=2.0)


def wait_for(predicate, timeout: float, interval: float = 0.05) -> bool:
    """Poll `predicate` until it is true or `timeout` seconds pass."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(interval)
    return bool(predicate())
