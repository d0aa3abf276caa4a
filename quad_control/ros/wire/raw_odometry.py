"""nav_msgs/Odometry read straight from its serialized bytes, without genpy's message objects.

Why (measured figures in :mod:`quad_control.ros.wire`): genpy builds a dozen objects per odometry message, in
the lockstep loop's path at 1 kHz. The controller reads the few fields it needs with :func:`odometry_state`; a
subscriber that only logs keeps the bytes and decodes them in one batch later (:func:`odometry_poses`).
"""
from __future__ import annotations

import struct

import numpy as np
from nav_msgs.msg import Odometry

from quad_control.ros.odometry import state_from_pose_twist
from quad_control.state import RigidBodyState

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


def odometry_values(raw: bytes) -> tuple[int, int, tuple, tuple]:
    """``(secs, nsecs, pose (x, y, z, qx, qy, qz, qw), twist (vx, vy, vz, wx, wy, wz))`` of a serialized
    nav_msgs/Odometry: what a 1 kHz controller needs, without building the message's objects. The pose is in the
    message's frame, the twist in its child (body) frame. Raises struct.error for a truncated message."""
    secs, nsecs = _STAMP.unpack_from(raw, 4)
    offset = _pose_offset(raw)
    pose = _POSE.unpack_from(raw, offset)
    twist = _TWIST.unpack_from(raw, offset + _POSE.size + _COVARIANCE_SIZE)
    return secs, nsecs, pose, twist


def odometry_state(raw: bytes) -> tuple[int, int, RigidBodyState]:
    """``(secs, nsecs, state)`` of a serialized nav_msgs/Odometry: the stamp and the
    :class:`~quad_control.state.RigidBodyState` in the message's frames (world NED / body FRD for
    /hummingbird/odometryNED).

    Raises struct.error for a truncated message, ValueError for a non-finite value or a zero quaternion.
    """
    secs, nsecs, pose, twist = odometry_values(raw)
    return secs, nsecs, state_from_pose_twist(pose, twist)


def odometry_poses(raws) -> np.ndarray:
    """(N, 8) array of (stamp [s], x, y, z, qx, qy, qz, qw) from serialized nav_msgs/Odometry messages.

    Layout: header (seq, stamp secs, nsecs, frame_id), child_frame_id, then pose.pose (position, orientation).
    """
    rows = np.empty((len(raws), 8))
    for k, raw in enumerate(raws):
        secs, nsecs = _STAMP.unpack_from(raw, 4)
        rows[k, 0] = secs + 1e-9 * nsecs
        rows[k, 1:] = _POSE.unpack_from(raw, _pose_offset(raw))
    return rows
