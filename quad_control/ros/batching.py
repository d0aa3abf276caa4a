"""Subscribers that read their socket in batches, for nodes that only log a high-rate stream.

A subscriber thread blocked on its socket must be woken by the kernel for every message: on this kind of
machine that wake-up costs the *publisher's* write about 18 us instead of about 1 us (measured with a 700-byte
message on the loopback), and in the lockstep loop the publisher is the simulator or the controller. A
subscriber that naps between reads is not waiting on its socket while the messages pile up in the kernel's
buffer, and rospy then hands it the whole pile at its next read: one wake-up per nap instead of one per
message. The price is latency (up to ``period`` seconds), which a logger does not mind.
"""
import time

DEFAULT_PERIOD = 0.01
"""Nap [s, wall] of a batching subscriber: 10 ms is about 30 messages of a 1 kHz topic at 3x real time."""

DEFAULT_BUFF_SIZE = 1 << 20
"""Receive buffer [bytes] to pass as the Subscriber's ``buff_size``: a nap's pile read in one go."""


class Batched:
    """Wraps a subscriber callback so that its thread naps for ``period`` after the first message of a batch.

    A message that comes within ``pile_gap`` of the previous callback's return is part of the pile that
    accumulated during a nap (rospy delivers a pile back to back) and does not nap again; one that comes later
    woke the thread, and the nap that follows lets the next ones pile up. A stream so dense that it never
    leaves a gap still naps every other period.
    """

    def __init__(self, callback, period=DEFAULT_PERIOD, pile_gap=2e-4, clock=time.monotonic, sleep=time.sleep):
        if not period >= 0:
            raise ValueError(f'batching period must be >= 0 s, got {period!r}')
        self.callback = callback
        self.period = float(period)
        self.pile_gap = float(pile_gap)
        self._clock, self._sleep = clock, sleep
        self._returned = self._napped = -float('inf')

    def __call__(self, msg):
        start = self._clock()
        self.callback(msg)
        if self.period and (start - self._returned > self.pile_gap or start - self._napped > 2.0 * self.period):
            self._sleep(self.period)
            self._napped = self._clock()
        self._returned = self._clock()


def drop_clock():
    """Unsubscribe rospy from /clock, for a node whose time comes with its 1 kHz input (the simulator is the
    clock, the controller answers stamped odometry): reading /clock back would cost the simulator a write and
    this node a wake-up per step. Set the node's time with :func:`set_time` before logging. Returns whether
    there was a subscription (use_sim_time)."""
    import rospy.impl.simtime as simtime

    sub = getattr(simtime, '_clock_sub', None)
    if sub is None:
        return False
    sub.unregister()
    simtime._clock_sub = None
    return True


def set_time(secs, nsecs):
    """Set rospy's simulated time (for the stamps of the log) in a node that dropped /clock."""
    import rospy
    import rospy.rostime

    rospy.rostime._set_rostime(rospy.Time(secs, nsecs))


def read_clock_in_batches(period=DEFAULT_PERIOD):
    """Replace rospy's /clock subscription (one wake-up per simulated step) by a batching one.

    Call right after ``rospy.init_node``. The node's ``rospy.Time.now()`` then lags the simulator by at most
    ``period`` wall seconds, which log stamps and the stamps of slow topics do not mind; nodes that need the
    time of each step (the controller) take it from the odometry instead. Does nothing without use_sim_time.
    """
    import rospy
    import rospy.impl.simtime as simtime
    from rosgraph_msgs.msg import Clock

    if not drop_clock():
        return None
    simtime._clock_sub = rospy.Subscriber('/clock', Clock, Batched(simtime._set_rostime_clock_wrapper, period),
                                          queue_size=1, buff_size=DEFAULT_BUFF_SIZE)
    return simtime._clock_sub
