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
"""

from collections import deque
import threading
from typing import Any, Callable, Deque, List, Optional

from .bag_writer import BagWriter, ChannelRecord

__all__ = ['BagWriterThread', 'DEFAULT_PERIOD']

#: How often the thread writes what was appended [s]: short against a chunk's age bound.
DEFAULT_PERIOD = 0.05


class BagWriterThread:
    """Owns a :class:`BagWriter` and writes to it from a thread of its own.

    Every use of the bag goes through this object (:meth:`add_topic`, :meth:`close`); the
    thread takes a lock around each batch, so adding a topic while it writes is safe.

    :param bag: the open bag; closed by :meth:`close`
    :param period: how often the thread writes the queued records [s]
    :param on_error: called once, on the writer thread, with the exception that stopped the
        writing (``OSError`` from the disk, or anything unexpected); the records still queued
        then are not written
    :raises ValueError: if ``period`` is not positive
    """

    def __init__(self, bag: BagWriter, period: float = DEFAULT_PERIOD,
                 on_error: Optional[Callable[[BaseException], None]] = None) -> None:
        if not period > 0.0:
            raise ValueError(f'period must be positive, got {period}')
        self._bag = bag
        self._period = float(period)
        self._on_error = on_error
        self._queue: Deque[ChannelRecord] = deque()
        #: Queue one record (channel id from :meth:`add_topic`, log time [ns], publish time
        #: [ns], serialized bytes): callable from any thread, never blocks.
        self.append: Callable[[ChannelRecord], None] = self._queue.append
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
            return self._bag.add_topic(*args, **kwargs)

    def _take(self) -> List[ChannelRecord]:
        # Only what is there now: what is appended meanwhile waits for the next round.
        pop = self._queue.popleft
        return [pop() for _ in range(len(self._queue))]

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
            self._bag.close()
