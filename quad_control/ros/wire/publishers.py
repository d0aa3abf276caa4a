"""Synchronous publishers for the lockstep loop's 1 kHz topics.

Why (measured figures in :mod:`quad_control.ros.wire`): a rospy publisher with a ``queue_size`` hands each
message to a writer thread, and that GIL hand-over is most of a control step's cost; with ``queue_size=None`` the
publishing thread serialises and writes the message itself. rospy allows it but warns at every such publisher
(a ``SyntaxWarning`` asking for an explicit ``queue_size``), since it is the less safe choice for a node whose
callbacks publish from several threads at once; here it is the intent, so the warning is silenced at its cause,
for that one message only.
"""
from __future__ import annotations

import warnings

_QUEUE_SIZE_WARNING = "The publisher should be created with an explicit keyword argument 'queue_size'"


def synchronous_publisher(topic: str, msg_type: type, latch: bool = False):
    """A rospy.Publisher of ``topic`` that writes from the publishing thread (``queue_size=None``), with
    TCP_NODELAY (a 1 kHz message must not wait for Nagle's algorithm)."""
    import rospy

    with warnings.catch_warnings():
        warnings.filterwarnings('ignore', message=_QUEUE_SIZE_WARNING, category=SyntaxWarning)
        return rospy.Publisher(topic, msg_type, queue_size=None, tcp_nodelay=True, latch=latch)
