"""Synchronous publishers: no rospy SyntaxWarning for them, while other publishers without queue_size still warn."""
import warnings

import pytest

rospy = pytest.importorskip('rospy')
from std_msgs.msg import String  # noqa: E402

from quad_control.ros.wire.publishers import synchronous_publisher  # noqa: E402


def test_a_synchronous_publisher_is_made_without_the_queue_size_warning_that_rospy_gives_otherwise():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter('always')
        pub = synchronous_publisher('/wire_test/synchronous', String, latch=True)
        assert caught == []
        plain = rospy.Publisher('/wire_test/plain', String, queue_size=None)
        assert [w.category for w in caught] == [SyntaxWarning]  # the filter ended with the synchronous one
    try:
        assert pub.impl.is_latch and pub.resolved_name == '/wire_test/synchronous'
    finally:
        pub.unregister()
        plain.unregister()
