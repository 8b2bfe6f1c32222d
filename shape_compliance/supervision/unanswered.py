"""Service requests that went unanswered for too long, to be sent again.

A service server may drop its answer to a client whose response reader it has not yet
discovered: the client already saw the server (its wait is one-sided), and rmw_fastrtps waits
only a bounded time for the reader before it gives up on the reply. On a loaded machine that
is likely for a node's first call, and the caller would wait forever. Requests that may be
repeated (a keyed goal sets the same values again) are therefore resent after a while.
"""

from typing import Dict, Hashable, List, Tuple


class UnansweredRequests:
    """Requests in flight, by the caller's handle (an rclpy future), with their send time.

    :param resend_after_ns: how long a request may go unanswered [ns].
    """

    def __init__(self, resend_after_ns: int) -> None:
        if resend_after_ns <= 0:
            raise ValueError('resend_after_ns must be positive')
        self.resend_after_ns = int(resend_after_ns)
        self._sent: Dict[Hashable, Tuple[object, int]] = {}
        #: Requests sent again so far.
        self.resent = 0

    def __len__(self) -> int:
        return len(self._sent)

    def sent(self, handle: Hashable, request: object, now_ns: int) -> None:
        """Remember `request`, sent at `now_ns` and answered through `handle`."""
        self._sent[handle] = (request, int(now_ns))

    def answered(self, handle: Hashable) -> bool:
        """Forget a request that got its answer; False for one already given up on."""
        return self._sent.pop(handle, None) is not None

    def overdue(self, now_ns: int) -> List[Tuple[Hashable, object]]:
        """The requests unanswered for longer than the limit, forgotten here.

        :param now_ns: the time now, on the clock of :meth:`sent`.
        :return: (handle, request) of each; the caller abandons the handle and sends the
            request again (and calls :meth:`sent` with the new handle).
        """
        late = [(h, r) for h, (r, t) in self._sent.items()
                if now_ns - t > self.resend_after_ns]
        for handle, _ in late:
            del self._sent[handle]
        self.resent += len(late)
        return late
