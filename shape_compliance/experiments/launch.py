"""Start the package's nodes as separate processes on a private ROS domain, and stop them.

There is no ros2 launch on PyPI; this is the small part of it the experiments need:
console scripts started with an isolated environment (own ROS_DOMAIN_ID, localhost-only
discovery), logs to files, and a stop that sends SIGINT, then SIGTERM, then SIGKILL to the
whole process group, so nothing is left behind. The nodes and their command lines come from
:mod:`shape_compliance.ros_common.graph`, the description the launch files use too.

Run a graph of the launch files without ROS's launch (the venv)::

    python -m shape_compliance.experiments.launch simulation robot:=hexapod record:=true
"""

import contextlib
import fcntl
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from typing import Dict, Iterator, List, Optional, Sequence

from shape_compliance.ros_common.discovery import discovery_environment
from shape_compliance.ros_common.resources import config_dir
from shape_compliance.ros_common.graph import (container_arguments, LaunchArgument, NodeEntry,
                                               parse_arguments, robot_graph, ROBOT_ARGUMENTS,
                                               ros_arguments, SIMULATION_ARGUMENTS,
                                               simulation_graph)

#: The graphs of the launch files, by the launch file's stem.
GRAPHS = {'simulation': (SIMULATION_ARGUMENTS, simulation_graph),
          'robot': (ROBOT_ARGUMENTS, robot_graph)}


def private_ros_env(domain_id: int, base: Optional[Dict[str, str]] = None) -> Dict[str, str]:
    """Environment for nodes that must not see or disturb any other ROS graph.

    :param domain_id: ROS_DOMAIN_ID to use (0-101 are safe with Fast DDS's port mapping).
    :param base: environment to start from (default os.environ).
    :return: a new environment dictionary (with the localhost discovery profile where
        :func:`..ros_common.discovery.discovery_environment` gives it).
    """
    env = dict(os.environ if base is None else base)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.pop('ROS_STATIC_PEERS', None)
    env['PYTHONUNBUFFERED'] = '1'
    env.update(discovery_environment(env))
    return env


#: The domain ids leased by :func:`lease_domain` (Fast DDS maps 0-101 to valid ports).
LEASED_DOMAINS = range(10, 100)


@contextlib.contextmanager
def lease_domain() -> Iterator[int]:
    """Hold a ROS domain id that no other lease on this machine holds, until the block ends.

    Test runs, experiments and benchmarks started side by side would otherwise meet on one
    domain and see each other's nodes. Each id is an exclusive lock on a file in the temporary
    directory: the kernel drops it when the holder exits, so a killed process leaks nothing.

    The search starts at an id chosen from the pid, so that processes started together mostly
    take different ids at the first try.

    :return: the domain id, held while the ``with`` block runs.
    :raises RuntimeError: when every id is held.
    """
    folder = Path(tempfile.gettempdir()) / 'shape_compliance-ros-domains'
    folder.mkdir(exist_ok=True)
    ids = list(LEASED_DOMAINS)
    start = (os.getpid() * 7) % len(ids)
    for domain in ids[start:] + ids[:start]:
        handle = open(folder / f'{domain}.lock', 'a')
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            continue
        try:
            yield domain
        finally:
            handle.close()
        return
    raise RuntimeError(f'every ROS domain in {ids[0]}-{ids[-1]} is leased ({folder})')


_PROCESS_LEASES = contextlib.ExitStack()


def process_domain() -> int:
    """A domain leased for the rest of this process's life (a benchmark's or a tool's main).

    :return: the domain id (see :func:`lease_domain`).
    """
    return _PROCESS_LEASES.enter_context(lease_domain())


def executable(name: str) -> str:
    """Path of one of this package's console scripts, next to the running interpreter first."""
    here = Path(sys.executable).parent / name
    if here.exists():
        return str(here)
    found = shutil.which(name)
    if found is None:
        raise FileNotFoundError(f'executable {name!r} not found (is shape_compliance installed?)')
    return found


def entry_command(entry: NodeEntry, config: Path) -> List[str]:
    """The command line of a graph entry: the executable and its arguments.

    :param entry: a node of :mod:`shape_compliance.ros_common.graph` (of this package).
    :param config: the package's config directory.
    :return: the command.
    :raises FileNotFoundError: when the executable is not installed.
    """
    if entry.composed:
        return [executable(entry.executable), *container_arguments(entry, config)]
    return [executable(entry.executable),
            *ros_arguments(entry, entry.parameter_paths(config))]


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

    def start_entry(self, entry: NodeEntry, config: Optional[Path] = None) -> subprocess.Popen:
        """Start one node of a graph as process ``entry.key``.

        :param entry: the node (see :mod:`shape_compliance.ros_common.graph`).
        :param config: the package's config directory (default :func:`config_dir`).
        :return: the process.
        """
        return self.start(entry.key, entry_command(entry, config or config_dir()))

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


USAGE = """usage: python -m shape_compliance.experiments.launch {simulation,robot} [NAME:=VALUE]

Runs the nodes of launch/<graph>.launch.py as processes, as ros2 launch would (where ROS's
launch is not installed), until Ctrl-C or until a node exits. Each node logs to
<name>.log in --logs DIR (default: a new temporary directory); the log of a node that ends
the run is printed. Nodes of other packages (robot_state_publisher, controller_manager) are
not started here."""


def _argument_help(arguments: Sequence[LaunchArgument]) -> str:
    lines = []
    for a in arguments:
        choices = f" ({'|'.join(a.choices)})" if a.choices else ''
        default = a.default or "''"
        lines.append(f'  {a.name}:={default}{choices}\n      {a.description}')
    return '\n'.join(lines)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run a graph of the launch files in this environment.

    :param argv: command line (default sys.argv[1:]).
    :return: exit code: 0 after Ctrl-C, a node's code when it ended the run, 2 on bad input.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ('-h', '--help'):
        print(USAGE)
        for name, (arguments, _) in GRAPHS.items():
            print(f'\n{name} arguments:\n{_argument_help(arguments)}')
        return 0 if argv else 2
    graph = argv[0].removesuffix('.launch.py')
    logs: Optional[str] = None
    values: Dict[str, str] = {}
    rest = argv[1:]
    while rest:
        item = rest.pop(0)
        if item == '--logs' and rest:
            logs = rest.pop(0)
        elif ':=' in item:
            key, value = item.split(':=', 1)
            values[key] = value
        else:
            print(f'error: expected NAME:=VALUE, got {item!r}\n{USAGE}', file=sys.stderr)
            return 2
    if graph not in GRAPHS:
        print(f"error: no graph {graph!r}; one of {', '.join(GRAPHS)}", file=sys.stderr)
        return 2
    arguments, build = GRAPHS[graph]
    try:
        entries = build(**parse_arguments(arguments, values))
    except (OSError, ValueError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    log_dir = Path(logs) if logs else Path(tempfile.mkdtemp(prefix=f'{graph}-'))
    stop = {'signal': False}

    def on_signal(_signum, _frame) -> None:
        stop['signal'] = True

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, on_signal)
    print(f'logs in {log_dir}', flush=True)
    code = 0
    env = os.environ.copy()
    env.update(discovery_environment(env))
    with ProcessGroup(env, log_dir) as group:
        for entry in entries:
            if entry.package != 'shape_compliance':
                print(f'not starting {entry.key}: {entry.package} is not run here', flush=True)
                continue
            group.start_entry(entry)
            print(f'started {entry.key}: {" ".join(group.procs[entry.key].args)}', flush=True)
        while not stop['signal']:
            ended = {k: p.poll() for k, p in group.procs.items() if p.poll() is not None}
            if ended:
                key, code = next(iter(ended.items()))
                print(f'{key} exited with {code}:\n{group.log(key)[-2000:]}', flush=True)
                break
            time.sleep(0.1)
        codes = group.stop()
    print(f'stopped: {codes}', flush=True)
    return int(code)


if __name__ == '__main__':
    sys.exit(main())
