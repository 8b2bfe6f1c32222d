"""The ``recorder`` node: record ROS 2 topics into a rosbag2-compatible MCAP bag.

Usage::

    recorder --ros-args -p output:=runs/trial_3 -p topics:="['/joint_states', '/shape_state']"

Parameters: ``output`` (bag directory, default ``runs/<timestamp>``), ``topics`` (names to record;
empty records every topic that has a publisher, looking for new ones every second),
``compression`` (``none``, ``zstd``, ``lz4``), ``duration`` (seconds, 0 = until stopped), and
``chunk_size``, ``chunk_interval``, ``min_free_space_mb``, ``include_hidden``.

Messages are taken as raw CDR bytes and stored unchanged. The receive time on the node's clock
is the log time (so ``use_sim_time`` is honoured); the wall-clock receive time is the publish
time. On SIGINT or SIGTERM the bag is closed complete (summary, metadata.yaml) and the process
exits 0; if the output cannot be opened it exits 2 before subscribing to anything; if writing
fails later it closes what it has and exits 1. Killed outright, the bag loses at most the last
``chunk_interval`` and is completed by ``python -m shape_compliance.recording.recovery``.
"""

import datetime
import signal
import sys
import threading
import time
from typing import Callable, Dict, List, Optional, Set

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterUninitializedException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

from rcl_interfaces.msg import ParameterDescriptor

from shape_compliance.recording.bag_reader import get_message_type
from shape_compliance.recording.bag_writer import (BagWriter, DEFAULT_CHUNK_INTERVAL,
                                                   DEFAULT_CHUNK_SIZE)
from shape_compliance.recording.schema import DefinitionNotFoundError

__all__ = ['Recorder', 'main', 'subscription_qos']

SUBSCRIPTION_DEPTH = 1000
DISCOVERY_PERIOD = 0.25  # s; cheap (a local graph query), and bounds what a new topic loses
FLUSH_CHECK_PERIOD = 0.25
SPIN_SLICE = 0.05
# After a stop request, keep taking what DDS already delivered for this long.
DRAIN_TIME = 0.1


def subscription_qos(offered: List[QoSProfile]) -> QoSProfile:
    """Return a subscription QoS that matches every offering publisher, as rosbag2 does.

    Reliable only if all publishers are, transient-local only if all are; keep-last with a deep
    queue so bursts are not dropped while the writer is busy.

    :param offered: QoS profiles of the topic's publishers
    :return: the profile to subscribe with
    """
    reliable = bool(offered) and all(
        p.reliability == ReliabilityPolicy.RELIABLE for p in offered)
    latched = bool(offered) and all(
        p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=SUBSCRIPTION_DEPTH,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def _is_hidden(topic: str) -> bool:
    return any(part.startswith('_') for part in topic.split('/'))


def _absolute(topic: str) -> str:
    return topic if topic.startswith('/') else '/' + topic


class Recorder(Node):
    """Subscribes to topics as raw bytes and writes them to a :class:`BagWriter`.

    :param request_stop: called when the recording should end (duration reached, write error)
    :param kwargs: passed to ``rclpy.node.Node``
    :raises OSError: if the bag cannot be created at ``output``
    :raises ValueError: on invalid parameter values
    """

    def __init__(self, request_stop: Callable[[], None] = lambda: None, **kwargs) -> None:
        super().__init__('recorder', **kwargs)
        self._request_stop = request_stop
        self._declare_parameters()
        output = self.get_parameter('output').value or self._default_output()
        topics = [_absolute(t) for t in self._string_array('topics') if t]
        self._wanted: Optional[Set[str]] = set(topics) or None
        self._include_hidden = bool(self.get_parameter('include_hidden').value)
        duration = self._number('duration')
        if duration < 0.0:
            raise ValueError(f'duration must be >= 0, got {duration}')
        chunk_interval = self._number('chunk_interval')
        compression = str(self.get_parameter('compression').value).lower()
        self._bag = BagWriter(
            output, chunk_size=int(self.get_parameter('chunk_size').value),
            compression=None if compression == 'none' else compression,
            chunk_interval=chunk_interval if chunk_interval > 0.0 else None,
            min_free_space=int(self.get_parameter('min_free_space_mb').value) * 2**20)
        try:
            self._start(duration)
        except BaseException:
            self._bag.close()  # never leave an unfinished file behind a failed start
            raise

    def _start(self, duration: float) -> None:
        self._deadline = time.monotonic() + duration if duration > 0.0 else None
        self._failure: Optional[BaseException] = None
        # Asking the clock per message costs a lock; use_sim_time rarely changes, so the flag
        # is refreshed with the periodic flush check instead.
        self._sim_time = self.get_clock().ros_time_is_active
        self._subscribed: Dict[str, object] = {}
        self._ignored: Set[str] = set()
        print(f'recording to {self._bag.path}', flush=True)
        self.get_logger().info(
            f'recording {"all topics" if self._wanted is None else sorted(self._wanted)} '
            f'to {self._bag.path}')
        # Timers on the steady clock: with use_sim_time and no /clock yet, ROS-time timers
        # would never fire and no topic would ever be found.
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(DISCOVERY_PERIOD, self._discover, clock=steady)
        self.create_timer(FLUSH_CHECK_PERIOD, self._flush_if_due, clock=steady)
        self._discover()

    def _declare_parameters(self) -> None:
        self.declare_parameter('output', '', ParameterDescriptor(
            description='Bag directory to create; must not exist or be empty. '
                        'Default: runs/<YYYY_MM_DD-HH_MM_SS>.'))
        self.declare_parameter('topics', Parameter.Type.STRING_ARRAY, ParameterDescriptor(
            description='Topics to record. Empty: every topic with a publisher, '
                        'looked for again every second.'))
        self.declare_parameter('compression', 'none', ParameterDescriptor(
            description="MCAP chunk compression: 'none', 'zstd' or 'lz4'."))
        self.declare_parameter('duration', 0.0, ParameterDescriptor(
            description='Stop after this many seconds (wall clock); 0 records until stopped.',
            dynamic_typing=True))
        self.declare_parameter('chunk_size', DEFAULT_CHUNK_SIZE, ParameterDescriptor(
            description='Close an MCAP chunk once it holds this many bytes.'))
        self.declare_parameter('chunk_interval', DEFAULT_CHUNK_INTERVAL, ParameterDescriptor(
            description='Close an MCAP chunk once it is this many seconds old; bounds what a '
                        'crash can lose. 0 disables the bound.', dynamic_typing=True))
        self.declare_parameter('min_free_space_mb', 64, ParameterDescriptor(
            description='Refuse to start with less free disk space than this [MiB].'))
        self.declare_parameter('include_hidden', False, ParameterDescriptor(
            description='Also record hidden topics (a name part starting with _) when '
                        'recording all topics.'))

    def _string_array(self, name: str) -> List[str]:
        try:
            value = self.get_parameter(name).value
        except ParameterUninitializedException:
            return []
        return [str(v) for v in value or []]

    def _number(self, name: str) -> float:
        value = self.get_parameter(name).value
        try:
            return float(value or 0.0)
        except (TypeError, ValueError):
            raise ValueError(f'parameter {name} must be a number of seconds, got {value!r}') \
                from None

    @staticmethod
    def _default_output() -> str:
        return 'runs/' + datetime.datetime.now().strftime('%Y_%m_%d-%H_%M_%S')

    @property
    def bag(self) -> BagWriter:
        """Return the bag being written."""
        return self._bag

    @property
    def failure(self) -> Optional[BaseException]:
        """Return the error that ended the recording, if any."""
        return self._failure

    def should_stop(self) -> bool:
        """Tell whether the recording has ended on its own (duration reached or failure).

        :return: True if the spin loop should end
        """
        if self._failure is not None:
            return True
        return self._deadline is not None and time.monotonic() >= self._deadline

    def _discover(self) -> None:
        if self._bag.closed:
            return
        for name, types in self.get_topic_names_and_types():
            if name in self._subscribed or name in self._ignored:
                continue
            if self._wanted is not None:
                if name not in self._wanted:
                    continue
            elif _is_hidden(name) and not self._include_hidden:
                continue
            if len(types) != 1:
                self.get_logger().warning(f'not recording {name}: it has several types {types}')
                self._ignored.add(name)
                continue
            publishers = self.get_publishers_info_by_topic(name)
            if not publishers:
                continue  # wait for a publisher, so the subscription can match its QoS
            self._subscribe(name, types[0], publishers)

    def _subscribe(self, name: str, type_name: str, publishers: list) -> None:
        try:
            message_type = get_message_type(type_name)
        except ValueError as exc:
            self.get_logger().warning(f'not recording {name}: {exc}')
            self._ignored.add(name)
            return
        offered = [p.qos_profile for p in publishers]
        type_hash = str(publishers[0].topic_type_hash or '')
        try:
            self._bag.add_topic(name, type_name, offered, type_description_hash=type_hash)
        except DefinitionNotFoundError as exc:
            # rosbag2 too records a type it has no definition for, with an empty one.
            self.get_logger().warning(f'{name}: {exc}; recording it without a definition')
            self._bag.add_topic(name, type_name, offered, type_description_hash=type_hash,
                                schema_text='', schema_encoding='unknown')
        self._subscribed[name] = self.create_subscription(
            message_type, name, self._make_callback(name), subscription_qos(offered), raw=True)
        self.get_logger().info(f'subscribed to {name} [{type_name}]')

    def _make_callback(self, topic: str) -> Callable[[bytes], None]:
        write = self._bag.write
        clock = self.get_clock()
        wall_ns = time.time_ns

        def on_message(data: bytes) -> None:
            received = wall_ns()
            # Without sim time the node clock is the system clock: skip building a Time.
            log_time = clock.now().nanoseconds if self._sim_time else received
            try:
                write(topic, data, log_time, received)
            except (OSError, ValueError) as exc:
                self._fail(exc)

        return on_message

    def _flush_if_due(self) -> None:
        self._sim_time = self.get_clock().ros_time_is_active
        try:
            self._bag.flush_if_due()
        except OSError as exc:
            self._fail(exc)

    def _fail(self, exc: BaseException) -> None:
        if self._failure is None:
            self._failure = exc
            self.get_logger().error(f'writing {self._bag.path} failed: {exc}')
            self._request_stop()

    def close_bag(self) -> None:
        """Stop taking messages and close the bag complete; safe to call more than once."""
        for subscription in self._subscribed.values():
            self.destroy_subscription(subscription)
        self._subscribed.clear()
        if self._bag.closed:
            return
        try:
            self._bag.close()
        except OSError as exc:
            # E.g. the disk filled up: what reached it is still recoverable.
            if self._failure is None:
                self._failure = exc
            print(f'recorder: could not finish {self._bag.path}: {exc}; complete it with '
                  f'python -m shape_compliance.recording.recovery {self._bag.path}',
                  file=sys.stderr, flush=True)
            return
        print(f'bag complete: {self._bag.path} ({self._bag.message_count} messages)',
              flush=True)


def main(args: Optional[List[str]] = None) -> int:
    """Run the recorder until SIGINT/SIGTERM, the duration, or a write failure.

    :param args: command line, default ``sys.argv``
    :return: exit code: 0 on a clean stop, 1 if writing failed, 2 if recording could not start
    """
    stop = threading.Event()
    # Completed from callbacks (never from the signal handler, which may interrupt code holding
    # the future's lock) to end a spin slice early.
    wake = Future()

    def on_signal(signum: int, frame: object) -> None:
        stop.set()

    def request_stop() -> None:
        stop.set()
        if not wake.done():
            wake.set_result(None)

    # Our own handlers that only set a flag: rclpy's would raise inside the EventsExecutor,
    # which then hangs instead of returning.
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, on_signal)
    rclpy.init(args=sys.argv if args is None else args,
               signal_handler_options=SignalHandlerOptions.NO)
    node: Optional[Recorder] = None
    executor = None
    try:
        try:
            node = Recorder(request_stop)
        except Exception as exc:  # any failure to start is reported the same way
            print(f'recorder: cannot start recording: {exc}', file=sys.stderr, flush=True)
            return 2
        from rclpy.experimental import EventsExecutor
        executor = EventsExecutor()
        executor.add_node(node)
        try:
            # spin_until_future_complete handles all events of a slice in C++; a spin_once
            # loop would come back to Python after every single message.
            while not stop.is_set() and not node.should_stop() and rclpy.ok():
                executor.spin_until_future_complete(wake, timeout_sec=SPIN_SLICE)
            if node.failure is None and rclpy.ok():
                executor.spin_until_future_complete(Future(), timeout_sec=DRAIN_TIME)
        finally:
            node.close_bag()
        if node.failure is not None:
            print(f'recorder: recording stopped early: {node.failure}', file=sys.stderr,
                  flush=True)
            return 1
        return 0
    finally:
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
