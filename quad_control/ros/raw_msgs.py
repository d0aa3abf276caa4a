"""Deferred decoding of high-rate messages: a subscriber that only logs keeps the bytes and decodes them in one
batch later. For the mission monitor, which would otherwise spend tens of microseconds per 1 kHz message
building genpy objects in the lockstep loop's path."""
import struct

import numpy as np
from nav_msgs.msg import Odometry

_U32 = struct.Struct('<I')
_STAMP = struct.Struct('<2I')
_POSE = struct.Struct('<7d')


class RawOdometry(Odometry):
    """nav_msgs/Odometry whose deserialisation keeps the serialized bytes in ``raw`` and decodes nothing."""

    __slots__ = ('raw',)

    def deserialize(self, buff):
        self.raw = bytes(buff)
        return self


def odometry_poses(raws):
    """(N, 8) array of (stamp [s], x, y, z, qx, qy, qz, qw) from serialized nav_msgs/Odometry messages.

    Layout: header (seq, stamp secs, nsecs, frame_id), child_frame_id, then pose.pose (position, orientation).
    """
    rows = np.empty((len(raws), 8))
    for k, raw in enumerate(raws):
        secs, nsecs = _STAMP.unpack_from(raw, 4)
        offset = 12
        offset += 4 + _U32.unpack_from(raw, offset)[0]  # frame_id
        offset += 4 + _U32.unpack_from(raw, offset)[0]  # child_frame_id
        rows[k, 0] = secs + 1e-9 * nsecs
        rows[k, 1:] = _POSE.unpack_from(raw, offset)
    return rows
