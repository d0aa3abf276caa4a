"""Batching subscribers nap once per batch and lose no message."""
import pytest

from quad_control.ros.wire.batching import Batched


class FakeTime:
    def __init__(self):
        self.now = 0.0
        self.naps = []

    def clock(self):
        return self.now

    def sleep(self, seconds):
        self.naps.append(seconds)
        self.now += seconds


def _fed(batched, t, gaps):
    for gap in gaps:
        t.now += gap
        batched(t.now)


def test_naps_after_a_fresh_message_not_within_its_pile():
    t = FakeTime()
    got = []
    batched = Batched(got.append, period=0.01, clock=t.clock, sleep=t.sleep)
    _fed(batched, t, [0.0])  # a fresh message: nap so that the next ones pile up
    assert t.naps == [0.01]
    _fed(batched, t, [1e-5] * 30)  # the pile, delivered back to back
    assert t.naps == [0.01]
    _fed(batched, t, [3e-4])  # the thread blocked, then a message woke it: nap again
    assert t.naps == [0.01, 0.01]
    assert len(got) == 32


def test_a_stream_without_gaps_still_naps_every_other_period():
    t = FakeTime()
    batched = Batched(lambda msg: None, period=0.01, clock=t.clock, sleep=t.sleep)
    _fed(batched, t, [1e-5] * 10_000)  # 0.1 s of messages 10 us apart, plus the naps
    assert 4 <= len(t.naps) <= 6


def test_zero_period_never_naps_and_a_negative_one_is_refused():
    t = FakeTime()
    got = []
    batched = Batched(got.append, period=0.0, clock=t.clock, sleep=t.sleep)
    _fed(batched, t, [1e-3] * 5)
    assert len(got) == 5 and t.naps == []
    with pytest.raises(ValueError, match='batching period'):
        Batched(got.append, period=-1.0)
