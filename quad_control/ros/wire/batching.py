"""Subscribers that read their socket in batches, for nodes that only log or plan from a high-rate stream.

Why (measured figures in :mod:`quad_control.ros.wire`): a subscriber blocked on its socket costs the publisher's
write a kernel wake-up. Subscribe with ``queue_size=None`` and ``buff_size=DEFAULT_BUFF_SIZE``, or rospy drops
what piled up during a nap.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

DEFAULT_PERIOD = 0.01
"""Nap [s, wall] of a batching subscriber: 10 ms is about 30 messages of a 1 kHz topic at 3x real time."""

DEFAULT_BUFF_SIZE = 1 << 20
"""Receive buffer [bytes] to pass as the Subscriber's ``buff_size``: a nap's pile read in one go."""


class Batched:
    """Wraps a subscriber callback so that its thread naps for ``period`` after the first message of a batch.

    A subscriber that naps is not waiting on its socket while the messages pile up in the kernel's buffer, and
    rospy hands it the whole pile at its next read: one wake-up per nap instead of one per message, at the price
    of up to ``period`` seconds of latency, which a logger does not mind.

    A message that comes within ``pile_gap`` [s] of the previous callback's return is part of the pile that
    accumulated during a nap (rospy delivers a pile back to back) and does not nap again; one that comes later
    woke the thread, and the nap that follows lets the next ones pile up. A stream so dense that it never
    leaves a gap still naps every other period. ``clock`` and ``sleep`` are injectable for tests.
    """

    def __init__(self, callback: Callable[[Any], None], period: float = DEFAULT_PERIOD, pile_gap: float = 2e-4,
                 clock: Callable[[], float] = time.monotonic, sleep: Callable[[float], None] = time.sleep):
        if not period >= 0:
            raise ValueError(f'batching period must be >= 0 s, got {period!r}')
        self.callback = callback
        self.period = float(period)
        self.pile_gap = float(pile_gap)
        self._clock, self._sleep = clock, sleep
        self._returned = self._napped = -float('inf')

    def __call__(self, msg: Any) -> None:
        start = self._clock()
        self.callback(msg)
        if self.period and (start - self._returned > self.pile_gap or start - self._napped > 2.0 * self.period):
            self._sleep(self.period)
            self._napped = self._clock()
        self._returned = self._clock()
