"""rospy's simulated time without its per-step /clock subscription (private rospy: rospy.impl.simtime).

Why (measured figures in :mod:`quad_control.ros.wire`): every /clock subscriber costs the simulator a write and
itself a wake-up per simulated step. rospy offers no public way to change how it follows /clock, so these three
functions reach into ``rospy.impl.simtime`` (its ``_clock_sub`` subscriber and ``_set_rostime_clock_wrapper``
callback) and ``rospy.rostime._set_rostime``, as rospy 1.15 (Noetic) names them; they are the only code of the
package that does.
"""
from __future__ import annotations

from quad_control.ros.topics import CLOCK
from quad_control.ros.wire.batching import DEFAULT_BUFF_SIZE, DEFAULT_PERIOD, Batched


def drop_clock() -> bool:
    """Unsubscribe rospy from /clock, for a node whose time comes with its 1 kHz input (the simulator is the
    clock, the controller answers stamped odometry). Set the node's time with :func:`set_time` before logging.

    Returns
    -------
    Whether there was a subscription to drop (use_sim_time is set).
    """
    import rospy.impl.simtime as simtime

    sub = getattr(simtime, '_clock_sub', None)
    if sub is None:
        return False
    sub.unregister()
    simtime._clock_sub = None
    return True


def set_time(secs: int, nsecs: int) -> None:
    """Set rospy's simulated time [s, ns] (for the stamps of the log) in a node that dropped /clock."""
    import rospy
    import rospy.rostime

    rospy.rostime._set_rostime(rospy.Time(secs, nsecs))


def read_clock_in_batches(period: float = DEFAULT_PERIOD):
    """Replace rospy's /clock subscription (one wake-up per simulated step) by a :class:`Batched` one.

    Call right after ``rospy.init_node``. The node's ``rospy.Time.now()`` then lags the simulator by at most
    ``period`` wall seconds, which log stamps and the stamps of slow topics do not mind; nodes that need the
    time of each step (the controller) take it from the odometry instead.

    Returns
    -------
    The new rospy.Subscriber, or None without use_sim_time (nothing to replace).
    """
    import rospy
    import rospy.impl.simtime as simtime
    from rosgraph_msgs.msg import Clock

    if not drop_clock():
        return None
    simtime._clock_sub = rospy.Subscriber(CLOCK, Clock, Batched(simtime._set_rostime_clock_wrapper, period),
                                          queue_size=1, buff_size=DEFAULT_BUFF_SIZE)
    return simtime._clock_sub
