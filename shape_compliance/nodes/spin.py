"""Run rclpy nodes with the fast EventsExecutor and a clean exit on SIGINT and SIGTERM.

rclpy's EventsExecutor is 2-4x faster than the default executors here but hangs when rclpy's
own signal handlers fire, so rclpy is initialised without them, our handlers only set a
flag, and the executor is spun in short slices until the flag or the node says stop.
"""

import os
import signal
import sys
import threading
from typing import Callable, List, Optional

import rclpy
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions


class StopFlag:
    """Set by SIGINT/SIGTERM or by a node that is done."""

    def __init__(self) -> None:
        self.event = threading.Event()
        self.signal: Optional[int] = None

    def install(self) -> None:
        """Route SIGINT and SIGTERM to this flag."""
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._handle)

    def _handle(self, signum, _frame) -> None:
        self.signal = signum
        self.event.set()

    def set(self) -> None:
        """Ask the spin loop to stop."""
        self.event.set()

    def __bool__(self) -> bool:
        return self.event.is_set()


def set_realtime_priority(priority: int, logger) -> bool:
    """Run the calling thread (the executor's) under SCHED_FIFO, as ros2_control does.

    Only this thread: the middleware's threads keep their scheduling.

    :param priority: 1-99; 0 leaves the normal scheduler.
    :param logger: where success or the reason of a failure goes.
    :return: True when the priority was set.
    """
    if priority <= 0:
        return False
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(int(priority)))
    except (PermissionError, OSError, AttributeError) as exc:
        logger.warning(f'could not set SCHED_FIFO priority {priority} ({exc}); running with '
                       'the normal scheduler (grant CAP_SYS_NICE or an rtprio limit in '
                       '/etc/security/limits.conf)')
        return False
    logger.info(f'control thread runs under SCHED_FIFO priority {priority}')
    return True


def make_executor():
    """The fastest executor available: EventsExecutor, else SingleThreadedExecutor."""
    try:
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    except ImportError:  # pragma: no cover - older rclpy
        from rclpy.executors import SingleThreadedExecutor
        return SingleThreadedExecutor()


def run(build: Callable[[StopFlag], Node], args: Optional[List[str]] = None,
        on_stop: Optional[Callable[[Node], None]] = None, slice_s: float = 0.05) -> int:
    """Initialise rclpy, build a node, spin it until stopped, and shut down cleanly.

    :param build: makes the node; receives the stop flag so the node can end the run.
    :param args: command line (default sys.argv).
    :param on_stop: called with the node after spinning ends, before it is destroyed.
    :param slice_s: longest wait of one spin slice [s]; bounds the reaction to a signal.
    :return: process exit code (0 on a clean stop, 2 if the node could not be built).
    """
    stop = StopFlag()
    stop.install()
    rclpy.init(args=args if args is not None else sys.argv,
               signal_handler_options=SignalHandlerOptions.NO)
    node = None
    try:
        try:
            node = build(stop)
        except (ValueError, OSError) as exc:
            print(f'error: {exc}', file=sys.stderr)
            return 2
        executor = make_executor()
        executor.add_node(node)
        while not stop and rclpy.ok():
            executor.spin_once(timeout_sec=slice_s)
        if on_stop is not None:
            on_stop(node)
        executor.remove_node(node)
        return 0
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
