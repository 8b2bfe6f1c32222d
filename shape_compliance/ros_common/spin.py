"""Run rclpy nodes with the fast EventsExecutor and a clean exit on SIGINT and SIGTERM.

rclpy's EventsExecutor is 2-4x faster than the default executors here but hangs when rclpy's
own signal handlers fire, so rclpy is initialised without them, our handlers only set a
flag, and the executor is spun in short slices until the flag or the node says stop.

A slice's timeout alone does not end it: while a timer is overdue on every event (a node
that has fallen behind on a loaded machine), EventsExecutor never returns from
``spin_until_future_complete``. So a steady-clock timer of our own turns the flag into the
completed future that ends the slice, and the drain after a stop ends on such a timer too.

Exit codes of every node: 0 on a clean stop, 2 when the node cannot start (a bad parameter:
one line on stderr naming it, no traceback), or what the node's ``on_stop`` returns.
"""

import os
import signal
import sys
import threading
from typing import Callable, List, Optional, Sequence

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future


class StopFlag:
    """Set by SIGINT/SIGTERM or by a node that is done."""

    def __init__(self) -> None:
        self.event = threading.Event()
        self.signal: Optional[int] = None
        self.drain = True
        # Completed by set() to end a spin slice at once; never from the signal handler,
        # which may interrupt code that holds the future's lock.
        self.wake = Future()

    def install(self) -> None:
        """Route SIGINT and SIGTERM to this flag."""
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._handle)

    def _handle(self, signum, _frame) -> None:
        self.signal = signum
        self.event.set()

    def set(self, drain: bool = True) -> None:
        """Ask the spin loop to stop (from a callback or another thread, not a signal).

        :param drain: still take what the middleware has delivered (see :func:`run`);
            False stops at once, e.g. after a write error.
        """
        self.drain = self.drain and drain
        self.event.set()
        if not self.wake.done():
            self.wake.set_result(None)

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


def spin_in_background(executor, slice_s: float = 0.05) -> Callable[[], None]:
    """Spin `executor` on a thread of its own (a benchmark's or a probe's listener).

    :param executor: the executor, its nodes added.
    :param slice_s: longest wait of one spin_once [s]; bounds the stop's delay.
    :return: a function that stops the thread and waits for it.
    """
    stop = threading.Event()

    def spin() -> None:
        while not stop.is_set():
            executor.spin_once(timeout_sec=slice_s)

    thread = threading.Thread(target=spin)
    thread.start()

    def stop_spinning() -> None:
        stop.set()
        thread.join()

    return stop_spinning


def make_executor():
    """The fastest executor available: EventsExecutor, else SingleThreadedExecutor."""
    try:
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    except ImportError:  # pragma: no cover - older rclpy
        from rclpy.executors import SingleThreadedExecutor
        return SingleThreadedExecutor()


def run(build: Callable[[StopFlag], Node], args: Optional[List[str]] = None,
        on_stop: Optional[Callable[[Node], Optional[int]]] = None, slice_s: float = 0.05,
        drain_s: float = 0.0) -> int:
    """Initialise rclpy, build a node, spin it until stopped, and shut down cleanly.

    :param build: makes the node; receives the stop flag so the node can end the run.
    :param args: command line (default sys.argv).
    :param on_stop: called with the node after spinning ends, before it is destroyed; a
        number it returns is the exit code.
    :param slice_s: longest wait of one spin slice [s]; bounds the reaction to a signal.
    :param drain_s: after a stop, keep taking what was already delivered for this long [s]
        (unless the stop asked not to drain).
    :return: process exit code (0 on a clean stop, 2 if the node could not be built).
    """
    def stopped(nodes: List[Node]) -> Optional[int]:
        return on_stop(nodes[0]) if on_stop is not None else None

    return run_nodes([build], args, stopped, slice_s, drain_s)


def run_nodes(builds: Sequence[Callable[[StopFlag], Node]], args: Optional[List[str]] = None,
              on_stop: Optional[Callable[[List[Node]], Optional[int]]] = None,
              slice_s: float = 0.05, drain_s: float = 0.0) -> int:
    """:func:`run` for several nodes in one process: one context, one executor, one stop.

    The nodes are built in order and share the stop flag, so any of them ends the run for
    all (as a component container holds them); they are destroyed in reverse order.

    :param builds: one maker per node; each receives the stop flag.
    :param args: command line of the process (default sys.argv): its ROS arguments apply to
        every node, as global arguments do.
    :param on_stop: called with the nodes after spinning ends, before they are destroyed; a
        number it returns is the exit code.
    :param slice_s: longest wait of one spin slice [s].
    :param drain_s: after a stop, keep taking what was already delivered for this long [s].
    :return: process exit code (0 on a clean stop, 2 if a node could not be built).
    """
    stop = StopFlag()
    stop.install()
    rclpy.init(args=args if args is not None else sys.argv,
               signal_handler_options=SignalHandlerOptions.NO)
    nodes: List[Node] = []
    executor = None
    try:
        try:
            for build in builds:
                nodes.append(build(stop))
        except (ValueError, OSError) as exc:
            # One line, no traceback: a ParameterError or ConfigError names the parameter.
            print(f'error: {exc}', file=sys.stderr, flush=True)
            return 2
        executor = make_executor()
        for node in nodes:
            executor.add_node(node)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        # A signal only sets the flag (see StopFlag.wake); this completes the future.
        nodes[0].create_timer(slice_s, lambda: stop.set() if stop and not stop.wake.done()
                              else None, clock=steady)
        # spin_until_future_complete handles every event of a slice in C++; a spin_once loop
        # would come back to Python after every single message.
        while not stop and rclpy.ok():
            executor.spin_until_future_complete(stop.wake, timeout_sec=slice_s)
        if drain_s > 0.0 and stop.drain and rclpy.ok():
            drained = Future()
            nodes[0].create_timer(drain_s, lambda: drained.done() or drained.set_result(None),
                                  clock=steady)
            executor.spin_until_future_complete(drained, timeout_sec=drain_s)
        code = on_stop(nodes) if on_stop is not None else None
        return 0 if code is None else int(code)
    finally:
        # The executor first: it runs in this thread, so no callback runs after this.
        if executor is not None:
            executor.shutdown()
        for node in reversed(nodes):
            node.destroy_node()
        rclpy.try_shutdown()
