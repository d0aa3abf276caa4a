"""The clock workarounds on rospy's private simtime: dropping /clock, setting the time, nothing without sim time."""
import pytest

rospy = pytest.importorskip('rospy')
import rospy.impl.simtime as simtime  # noqa: E402
import rospy.rostime as rostime  # noqa: E402

from quad_control.ros.wire.clock import drop_clock, read_clock_in_batches, set_time  # noqa: E402


class FakeSubscription:
    def __init__(self):
        self.unregistered = 0

    def unregister(self):
        self.unregistered += 1


def test_drop_clock_unregisters_rospy_s_clock_subscriber_once(monkeypatch):
    sub = FakeSubscription()
    monkeypatch.setattr(simtime, '_clock_sub', sub, raising=False)
    assert drop_clock() is True
    assert sub.unregistered == 1 and simtime._clock_sub is None
    assert drop_clock() is False  # nothing left to drop
    assert sub.unregistered == 1


def test_without_sim_time_there_is_no_clock_to_read_in_batches(monkeypatch):
    monkeypatch.setattr(simtime, '_clock_sub', None, raising=False)
    assert read_clock_in_batches() is None


@pytest.mark.filterwarnings('ignore:notifyAll:DeprecationWarning')  # rospy 1.15's own, under Python 3.10+
def test_set_time_sets_rospy_s_simulated_time(monkeypatch):
    monkeypatch.setattr(rostime, '_rostime_current', None, raising=False)
    monkeypatch.setattr(rostime, '_rostime_initialized', True, raising=False)
    set_time(19, 250_000_000)
    assert rospy.get_rostime() == rospy.Time(19, 250_000_000)
