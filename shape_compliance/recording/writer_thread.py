"""Write a bag on a thread of its own, so that taking a message costs one ``deque.append``.

A recorder's callbacks run on the executor's thread, between deliveries; whatever they do
beyond storing the message delays the next one and costs CPU while the middleware's data is
cold in the cache. :class:`BagWriterThread` takes (channel id, log time, publish time, bytes)
records through :attr:`BagWriterThread.append` (no lock: ``deque.append`` is atomic) and writes
them every ``period`` seconds in one batch through :meth:`BagWriter.write_records`, which is
where the batch pays off: one loop, one chunk's bookkeeping.

What the bag promised stays true: :meth:`BagWriterThread.close` writes everything appended
before it, joins the thread, and only then closes the bag; an error on the thread (a full disk)
is kept in :attr:`BagWriterThread.failure` and handed to ``on_error`` at once, and the bag is
still closed with what reached it. A process killed outright loses what was queued (at most
``period``) besides the open chunk (at most ``chunk_interval``).

The queue is bounded: it holds ``queue_seconds`` of the highest message rate the thread has
seen (and at least ``min_capacity`` records), so a stalled disk costs a bounded amount of
memory. A record that finds the queue full is dropped and counted per topic
(:meth:`BagWriterThread.dropped`); :meth:`BagWriterThread.close` writes the counts into the
bag's metadata (an MCAP metadata record named :data:`OVERFLOW_RECORD`). While the thread
keeps up, the queue never holds more than one period's messages and nothing is dropped.
"""

from collections import deque
import math
import threading
import time
from typing import Any, Callable, Deque, Dict, List, Optional, Tuple

from .bag_writer import BagWriter, ChannelRecord

__all__ = ['BagWriterThread', 'DEFAULT_MIN_CAPACITY', 'DEFAULT_PERIOD', 'DEFAULT_QUEUE_SECONDS',
           'OVERFLOW_RECORD']

#: How often the thread writes what was appended [s]: short against a chunk's age bound.
DEFAULT_PERIOD = 0.05
#: How many seconds of the recorded rate the queue holds by default [s].
DEFAULT_QUEUE_SECONDS = 2.0
#: The fewest records the queue holds, whatever the rate (a start's burst, the first round).
DEFAULT_MIN_CAPACITY = 1000
#: Name of the MCAP metadata record that lists what a full queue dropped.
OVERFLOW_RECORD = 'shape_compliance.recorder.overflow'


class BagWriterThread:
    """Owns a :class:`BagWriter` and writes to it from a thread of its own.

    Every use of the bag goes through this object (:meth:`add_topic`, :meth:`close`); the
    thread takes a lock around each batch, so adding a topic while it writes is safe.

    :param bag: the open bag; closed by :meth:`close`
    :param period: how often the thread writes the queued records [s]
    :param on_error: called once, on the writer thread, with the exception that stopped the
        writing (``OSError`` from the disk, or anything unexpected); the records still queued
        then are not written
    :param queue_seconds: the queue holds this many seconds of the highest rate seen [s]
    :param min_capacity: and at least this many records
    :raises ValueError: if ``period`` or ``queue_seconds`` is not positive, or
        ``min_capacity`` is below 1
    """

    def __init__(self, bag: BagWriter, period: float = DEFAULT_PERIOD,
                 on_error: Optional[Callable[[BaseException], None]] = None,
                 queue_seconds: float = DEFAULT_QUEUE_SECONDS,
                 min_capacity: int = DEFAULT_MIN_CAPACITY) -> None:
        if not period > 0.0:
            raise ValueError(f'period must be positive, got {period}')
        if not queue_seconds > 0.0:
            raise ValueError(f'queue_seconds must be positive, got {queue_seconds}')
        if min_capacity < 1:
            raise ValueError(f'min_capacity must be at least 1, got {min_capacity}')
        self._bag = bag
        self._period = float(period)
        self._on_error = on_error
        self._queue_seconds = float(queue_seconds)
        self._min_capacity = int(min_capacity)
        self._capacity = self._min_capacity
        self._peak_rate = 0.0
        self._last_take = time.monotonic()
        self._queue: Deque[ChannelRecord] = deque()
        self._dropped: Dict[int, int] = {}
        self._topics: Dict[int, str] = {}
        queue, dropped = self._queue, self._dropped

        def append(record: ChannelRecord) -> None:
            if len(queue) < self._capacity:
                queue.append(record)
            else:
                dropped[record[0]] = dropped.get(record[0], 0) + 1

        #: Queue one record (channel id from :meth:`add_topic`, log time [ns], publish time
        #: [ns], serialized bytes): callable from one thread at a time, never blocks; a full
        #: queue drops the record and counts it.
        self.append: Callable[[ChannelRecord], None] = append
        self._lock = threading.Lock()
        self._stopping = threading.Event()
        self._failure: Optional[BaseException] = None
        self._unwritten = 0
        self._closed = False
        self._thread = threading.Thread(target=self._run, name='bag_writer', daemon=True)
        self._thread.start()

    @property
    def failure(self) -> Optional[BaseException]:
        """Return the error that stopped the writing, if any."""
        return self._failure

    @property
    def queued(self) -> int:
        """Return the number of records waiting for the thread."""
        return len(self._queue)

    @property
    def unwritten(self) -> int:
        """Return the number of records that were queued and never written (after a failure)."""
        return self._unwritten

    @property
    def capacity(self) -> int:
        """Return how many records the queue holds now (it grows with the rate seen)."""
        return self._capacity

    @property
    def peak_rate(self) -> float:
        """Return the highest rate the thread has taken records at [1/s]."""
        return self._peak_rate

    def dropped(self) -> Dict[str, int]:
        """Return the records a full queue dropped, by topic (only topics that lost any)."""
        return {self._topics.get(channel, str(channel)): count
                for channel, count in sorted(dict(self._dropped).items())}

    def overflow_text(self) -> str:
        """Return one line on what a full queue dropped and why, or '' when it dropped nothing."""
        dropped = self.dropped()
        if not dropped:
            return ''
        topics = ', '.join(f'{topic} {count}' for topic, count in dropped.items())
        return (f'{sum(dropped.values())} messages dropped by a full writer queue ({topics}): '
                f'the writer fell behind (a slow disk or no CPU) for longer than the queue '
                f'holds ({self._capacity} records, {self._queue_seconds:g} s at '
                f'{self._peak_rate:.0f} messages/s)')

    def health(self) -> Tuple[int, str, List[Tuple[str, str]]]:
        """Return the queue's state for a diagnostics report: level, message, key-values.

        :return: (0 OK, 1 WARN once anything was dropped, 2 ERROR after a write failure;
            the message; queued, capacity, peak rate, written and dropped per topic)
        """
        dropped = self.dropped()
        values = [('queued', str(len(self._queue))), ('capacity', str(self._capacity)),
                  ('peak_rate_hz', f'{self._peak_rate:.1f}'),
                  ('written', str(self._bag.message_count)),
                  ('dropped_total', str(sum(dropped.values())))]
        values += [(f'dropped {topic}', str(count)) for topic, count in dropped.items()]
        if self._failure is not None:
            return 2, f'writing failed: {self._failure}', values
        if dropped:
            return 1, self.overflow_text(), values
        return 0, 'recording', values

    @property
    def closed(self) -> bool:
        """Return True once :meth:`close` has run."""
        return self._closed

    def add_topic(self, *args: Any, **kwargs: Any) -> int:
        """Register a topic with the bag: :meth:`BagWriter.add_topic`, under the lock.

        :param args: positional arguments of :meth:`BagWriter.add_topic`
        :param kwargs: keyword arguments of :meth:`BagWriter.add_topic`
        :return: the channel id to put into the records of this topic
        """
        with self._lock:
            channel = self._bag.add_topic(*args, **kwargs)
        self._topics[channel] = str(args[0] if args else kwargs['name'])
        return channel

    def _take(self) -> List[ChannelRecord]:
        # Only what is there now: what is appended meanwhile waits for the next round.
        pop = self._queue.popleft
        batch = [pop() for _ in range(len(self._queue))]
        now = time.monotonic()
        elapsed, self._last_take = now - self._last_take, now
        if batch and elapsed > 0.0:
            rate = len(batch) / elapsed
            if rate > self._peak_rate:
                self._peak_rate = rate
                self._capacity = max(self._min_capacity,
                                     math.ceil(self._queue_seconds * rate))
        return batch

    def _write_queued(self) -> None:
        batch = self._take()
        with self._lock:
            if batch:
                self._bag.write_records(batch)
            self._bag.flush_if_due()

    def _run(self) -> None:
        try:
            while not self._stopping.wait(self._period):
                self._write_queued()
            self._write_queued()  # everything appended before close() was asked for
        except BaseException as exc:  # whatever stops the writing must reach the node
            self._failure = exc
            if self._on_error is not None:
                self._on_error(exc)

    def close(self) -> None:
        """Write what is queued, join the thread, then close the bag; safe to call again.

        After a failure the queued records are dropped (:attr:`unwritten` counts them) and the
        bag is closed with what it has.

        :raises OSError: if the bag cannot be finished (what reached the disk is recoverable)
        """
        if self._closed:
            return
        self._closed = True
        self._stopping.set()
        self._thread.join()
        try:
            if self._failure is None:
                # Records appended while the thread was finishing its last round.
                self._write_queued()
        except Exception as exc:  # as on the thread: kept, and the bag still closed
            self._failure = exc
        finally:
            self._unwritten = len(self._queue)
            self._queue.clear()
            self._record_overflow()
            self._bag.close()

    def _record_overflow(self) -> None:
        dropped = self.dropped()
        if not dropped:
            return
        try:
            self._bag.add_metadata(OVERFLOW_RECORD, {
                'reason': 'writer queue full', 'capacity': str(self._capacity),
                'queue_seconds': f'{self._queue_seconds:g}',
                'peak_rate': f'{self._peak_rate:.1f}',
                **{f'dropped:{topic}': str(count) for topic, count in dropped.items()}})
        except Exception as exc:  # the bag still closes; the counts are still reported
            if self._failure is None:
                self._failure = exc
