"""The ``recorder`` node: record ROS 2 topics into a rosbag2-compatible MCAP bag.

Usage::

    recorder --ros-args -p output:=runs/trial_3 -p topics:="['/joint_states', '/shape_state']"

Parameters: ``output`` (bag directory, default ``runs/<timestamp>``), ``topics`` (names to record;
empty records every topic that has a publisher, looking for new ones every 0.25 s),
``compression`` (``none``, ``zstd``, ``lz4``), ``duration`` (seconds, 0 = until stopped), and
``chunk_size``, ``chunk_interval``, ``min_free_space_mb``, ``queue_seconds``, ``include_hidden``.

Messages are taken as raw CDR bytes and stored unchanged. The receive time on the node's clock
is the log time (so ``use_sim_time`` is honoured); the wall-clock receive time is the publish
time. A callback only stamps the message and queues it; a writer thread
(:class:`~shape_compliance.recording.writer_thread.BagWriterThread`) writes the queue in
batches every ``WRITE_PERIOD``. On SIGINT or SIGTERM the queue is written and the bag closed
complete (summary, metadata.yaml), and the process exits 0; if the output cannot be opened it
exits 2 before subscribing to anything; if writing fails later it closes what it has and exits
1. Killed outright, the bag loses at most the last ``chunk_interval`` plus ``WRITE_PERIOD`` and
is completed by ``python -m shape_compliance.recording.recovery``.

The writer queue is bounded (``queue_seconds`` of the highest rate seen): what a full queue
drops is counted per topic and reported on ``/diagnostics`` (every ``DIAGNOSTICS_PERIOD``), in
one line at stop and in the bag (an MCAP metadata record); never silently.
"""

import datetime
import sys
import time
from typing import Any, Callable, Dict, List, Optional, Set

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from shape_compliance.params.schema import load_schema
from shape_compliance.recording.bag_reader import get_message_type
from shape_compliance.recording.bag_writer import BagWriter
from shape_compliance.recording.schema import DefinitionNotFoundError
from shape_compliance.recording.writer_thread import BagWriterThread
from shape_compliance.ros_common.parameters import declare_parameters
from shape_compliance.ros_common.spin import run, StopFlag
from shape_compliance.ros_common.topics import subscription_qos, topics_to_take
from shape_compliance.ros_common.usage import answer_command_line

__all__ = ['Recorder', 'main', 'subscription_qos']

DISCOVERY_PERIOD = 0.25  # s; cheap (a local graph query), and bounds what a new topic loses
SIM_TIME_CHECK_PERIOD = 0.25
# s; the writer thread's batches. Short against chunk_interval (what a kill may lose), long
# enough that a batch at 3 kHz is a few hundred messages.
WRITE_PERIOD = 0.05
SPIN_SLICE = 0.05
DIAGNOSTICS_PERIOD = 1.0  # s; a handful of integers, read without a lock
#: The recorder's parameters (params/schemas/recorder.yaml).
SCHEMA = load_schema('recorder')
HELP_SUMMARY = ('Record ROS 2 topics into a rosbag2 MCAP bag (metadata.yaml and one .mcap) '
                'until Ctrl-C,\nSIGTERM or the duration; the bag is closed complete and the '
                'exit code is 0.')
HELP_EXAMPLE = ('example:\n  recorder --ros-args -p output:=runs/trial_3 '
                '-p topics:="[\'/joint_states\', \'/shape_controller/shape_state\']"')
# After a stop request, keep taking what DDS already delivered for this long.
DRAIN_TIME = 0.1


class Recorder(Node):
    """Subscribes to topics as raw bytes and writes them to a :class:`BagWriter`.

    :param request_stop: called when the recording should end: with ``drain=True`` when the
        duration is reached, ``drain=False`` after a write error
    :param kwargs: passed to ``rclpy.node.Node``
    :raises OSError: if the bag cannot be created at ``output``
    :raises ValueError: on invalid parameter values (a ParameterError naming the parameter)
    """

    def __init__(self, request_stop: Optional[Callable[..., None]] = None, **kwargs) -> None:
        super().__init__('recorder', **kwargs)
        self._request_stop = request_stop if request_stop is not None else \
            (lambda drain=True: None)
        params: Dict[str, Any] = declare_parameters(self, SCHEMA)
        output = params['output'] or self._default_output()
        # Relative names resolve in the recorder's namespace, as every node's topics do.
        topics = [self.resolve_topic_name(t) for t in params['topics'] if t]
        self._wanted: Optional[Set[str]] = set(topics) or None
        self._include_hidden = params['include_hidden']
        duration = params['duration']
        chunk_interval = params['chunk_interval']
        compression = params['compression']
        self._bag = BagWriter(
            output, chunk_size=params['chunk_size'],
            compression=None if compression == 'none' else compression,
            chunk_interval=chunk_interval if chunk_interval > 0.0 else None,
            min_free_space=params['min_free_space_mb'] * 2**20)
        self._failure: Optional[BaseException] = None
        self._writer = BagWriterThread(self._bag, WRITE_PERIOD, on_error=self._fail,
                                       queue_seconds=params['queue_seconds'])
        try:
            self._start(duration)
        except BaseException:
            self._writer.close()  # never leave an unfinished file behind a failed start
            raise

    def _start(self, duration: float) -> None:
        # Asking the clock per message costs a lock; use_sim_time rarely changes, so the flag
        # is refreshed periodically instead.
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
        self.create_timer(SIM_TIME_CHECK_PERIOD, self._check_sim_time, clock=steady)
        self._diagnostics = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self.create_timer(DIAGNOSTICS_PERIOD, self.publish_diagnostics, clock=steady)
        if duration > 0.0:
            self._duration_timer = self.create_timer(duration, self._on_duration, clock=steady)
        self._discover()

    def _on_duration(self) -> None:
        self._duration_timer.cancel()
        self._request_stop(drain=True)

    @staticmethod
    def _default_output() -> str:
        return 'runs/' + datetime.datetime.now().strftime('%Y_%m_%d-%H_%M_%S')

    @property
    def bag(self) -> BagWriter:
        """Return the bag being written."""
        return self._bag

    @property
    def writer(self) -> BagWriterThread:
        """Return the writer thread (its queue, what it dropped)."""
        return self._writer

    @property
    def failure(self) -> Optional[BaseException]:
        """Return the error that ended the recording, if any."""
        return self._failure

    def _discover(self) -> None:
        if self._writer.closed:
            return
        if self._wanted is not None and self._wanted <= self._subscribed.keys() | self._ignored:
            return  # every named topic is taken: no graph query needed
        for name, type_name, publishers in topics_to_take(
                self, self._subscribed, self._ignored, self._wanted, self._include_hidden,
                'recording'):
            self._subscribe(name, type_name, publishers)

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
            channel = self._writer.add_topic(name, type_name, offered,
                                             type_description_hash=type_hash)
        except DefinitionNotFoundError as exc:
            # rosbag2 too records a type it has no definition for, with an empty one.
            self.get_logger().warning(f'{name}: {exc}; recording it without a definition')
            channel = self._writer.add_topic(name, type_name, offered,
                                             type_description_hash=type_hash,
                                             schema_text='', schema_encoding='unknown')
        self._subscribed[name] = self.create_subscription(
            message_type, name, self._make_callback(channel), subscription_qos(offered),
            raw=True)
        self.get_logger().info(f'subscribed to {name} [{type_name}]')

    def _make_callback(self, channel: int) -> Callable[[bytes], None]:
        # Everything else (the bag's bookkeeping, chunks, the disk) is the writer thread's.
        append = self._writer.append
        # The rcl clock itself: Clock.now() would wrap each reading in a checked Time (3 us
        # against 1 here), and under sim time every message reads it.
        sim_now = self.get_clock().handle.get_now
        wall_ns = time.time_ns

        def on_message(data: bytes) -> None:
            received = wall_ns()
            # Without sim time the node clock is the system clock: the wall time is the log time.
            append((channel, sim_now().nanoseconds if self._sim_time else received,
                    received, data))

        return on_message

    def publish_diagnostics(self) -> None:
        """Publish the writer queue's state (and what it dropped) on /diagnostics."""
        level, message, values = self._writer.health()
        status = DiagnosticStatus(level=bytes([level]), name=f'{self.get_name()}: writer queue',
                                  message=message, hardware_id=str(self._bag.path),
                                  values=[KeyValue(key=k, value=v) for k, v in values])
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self._diagnostics.publish(array)

    def _check_sim_time(self) -> None:
        self._sim_time = self.get_clock().ros_time_is_active

    def _fail(self, exc: BaseException) -> None:
        # Called on the writer thread: logging and the stop request are both thread-safe.
        if self._failure is None:
            self._failure = exc
            self.get_logger().error(f'writing {self._bag.path} failed: {exc}')
            self._request_stop(drain=False)

    def close_bag(self) -> None:
        """Stop taking messages and close the bag complete; safe to call more than once."""
        for subscription in self._subscribed.values():
            self.destroy_subscription(subscription)
        self._subscribed.clear()
        if self._writer.closed:
            return
        try:
            self._writer.close()  # writes what is queued, joins the thread, closes the bag
        except OSError as exc:
            # E.g. the disk filled up: what reached it is still recoverable.
            if self._failure is None:
                self._failure = exc
            print(f'recorder: could not finish {self._bag.path}: {exc}; complete it with '
                  f'python -m shape_compliance.recording.recovery {self._bag.path}',
                  file=sys.stderr, flush=True)
            return
        finally:
            if self._failure is None and self._writer.failure is not None:
                self._failure = self._writer.failure  # from the last batch, on this thread
            if self._writer.unwritten:
                print(f'recorder: {self._writer.unwritten} messages received after the '
                      f'failure were not written', file=sys.stderr, flush=True)
            overflow = self._writer.overflow_text()
            if overflow:
                print(f'recorder: {overflow}', file=sys.stderr, flush=True)
        print(f'bag complete: {self._bag.path} ({self._bag.message_count} messages)',
              flush=True)

    def destroy_node(self) -> None:
        """Close the bag (if :meth:`close_bag` has not) before the node goes."""
        self.close_bag()
        super().destroy_node()


def main(args: Optional[List[str]] = None) -> int:
    """Run the recorder until SIGINT/SIGTERM, the duration, or a write failure.

    :param args: command line, default ``sys.argv``
    :return: exit code: 0 on a clean stop, 1 if writing failed, 2 if recording could not start
    """

    code = answer_command_line(args, 'recorder', HELP_SUMMARY, SCHEMA, HELP_EXAMPLE)
    if code is not None:
        return code

    def build(stop: StopFlag) -> Recorder:
        try:
            return Recorder(stop.set)
        except (OSError, ValueError) as exc:
            raise ValueError(f'recorder: cannot start recording: {exc}') from None

    def finish(node: Recorder) -> Optional[int]:
        node.close_bag()
        if node.failure is not None:
            print(f'recorder: recording stopped early: {node.failure}', file=sys.stderr,
                  flush=True)
            return 1
        return None

    return run(build, args, on_stop=finish, slice_s=SPIN_SLICE, drain_s=DRAIN_TIME)


if __name__ == '__main__':
    sys.exit(main())
