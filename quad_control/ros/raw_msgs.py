"""Deferred decoding of high-rate messages: a subscriber that only logs keeps the bytes and decodes them in one
batch later. For the mission monitor, which would otherwise spend tens of microseconds per 1 kHz message
building genpy objects in the lockstep loop's path."""
import struct

import numpy as np
from nav_msgs.msg import Odometry

_U32 = struct.Struct('<I')
_STAMP = struct.Struct('<2I')
_POSE = struct.Struct('<7d')
_TWIST = struct.Struct('<6d')
_COVARIANCE_SIZE = 36 * 8


class RawOdometry(Odometry):
    """nav_msgs/Odometry whose deserialisation keeps the serialized bytes in ``raw`` and decodes nothing."""

    __slots__ = ('raw',)

    def __init__(self, *args, **kwargs):
        # rospy makes one instance per message: skip building the fields that are never decoded.
        self.raw = b''

    def deserialize(self, buff):
        self.raw = bytes(buff)
        return self


def _pose_offset(raw):
    offset = 12  # header seq, stamp secs, nsecs
    offset += 4 + _U32.unpack_from(raw, offset)[0]  # frame_id
    return offset + 4 + _U32.unpack_from(raw, offset)[0]  # child_frame_id


def odometry_values(raw):
    """``(secs, nsecs, pose (x, y, z, qx, qy, qz, qw), twist (vx, vy, vz, wx, wy, wz))`` of a serialized
    nav_msgs/Odometry: what a 1 kHz controller needs, without building the message's objects."""
    secs, nsecs = _STAMP.unpack_from(raw, 4)
    offset = _pose_offset(raw)
    pose = _POSE.unpack_from(raw, offset)
    twist = _TWIST.unpack_from(raw, offset + _POSE.size + _COVARIANCE_SIZE)
    return secs, nsecs, pose, twist


def odometry_poses(raws):
    """(N, 8) array of (stamp [s], x, y, z, qx, qy, qz, qw) from serialized nav_msgs/Odometry messages.

    Layout: header (seq, stamp secs, nsecs, frame_id), child_frame_id, then pose.pose (position, orientation).
    """
    rows = np.empty((len(raws), 8))
    for k, raw in enumerate(raws):
        secs, nsecs = _STAMP.unpack_from(raw, 4)
        rows[k, 0] = secs + 1e-9 * nsecs
        rows[k, 1:] = _POSE.unpack_from(raw, _pose_offset(raw))
    return rows
