"""ROS conversions of the UAV's state: nav_msgs/Odometry and TF, ENU and NED.

Conventions (docs/ROS_API.md, Frames and units; nav_msgs/Odometry's own): the pose is in ``header.frame_id`` (``world``
ENU or ``worldNED``), the twist in ``child_frame_id``, i.e. in the body frame (``hummingbird/base_link`` FLU or
``hummingbird/base_linkNED`` FRD), as RotorS' odometry. The wrench command on /hummingbird/command/wrenchNED
carries the total thrust u_T >= 0 [N] in ``force.z`` and the body torque tau^b (FRD) [N m] in ``torque``.

The simulator fills preallocated messages from PyBullet's raw ENU data (position, quaternion, world-frame
velocities, row-major rotation) with plain floats: it publishes two odometry messages per 1 ms step. Everything
else can use the :class:`~quad_control.state.RigidBodyState` forms. What a command must be to be flown is
quad_control/sim/commands.py's.
"""
import functools
import math
import struct

import numpy as np
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Odometry

from quad_control import frames
from quad_control.state import state_from_pose_twist

WORLD_FRAME = 'world'
WORLD_NED_FRAME = 'worldNED'
BASE_FRAME = 'hummingbird/base_link'
BASE_NED_FRAME = 'hummingbird/base_linkNED'

_HALF_SQRT2 = math.sqrt(0.5)
WORLD_TO_NED_QUATERNION = (_HALF_SQRT2, _HALF_SQRT2, 0.0, 0.0)
"""Orientation ``(x, y, z, w)`` of ``worldNED`` in ``world`` (ENU): a half turn about (1, 1, 0)/sqrt(2)."""


def _multiply(a, b):
    """Hamilton product of quaternions ``(x, y, z, w)`` given as tuples of floats."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def quaternion_enu_to_ned(q):
    """Body FLU -> world ENU quaternion ``(x, y, z, w)`` to body FRD -> world NED (``E q F``; w >= 0)."""
    # E = WORLD_TO_NED_QUATERNION rotates ENU onto NED; F = (1, 0, 0, 0), the half turn about x (FLU -> FRD).
    px, py, pz, pw = _multiply(WORLD_TO_NED_QUATERNION, q)
    x, y, z, w = pw, pz, -py, -px  # p * (1, 0, 0, 0)
    return (x, y, z, w) if w >= 0.0 else (-x, -y, -z, -w)


def _to_body(rotation, vector):
    """R^T v for a row-major (9,) body -> world rotation and a world vector (3,), as a tuple."""
    r = rotation
    vx, vy, vz = vector
    return (r[0] * vx + r[3] * vy + r[6] * vz, r[1] * vx + r[4] * vy + r[7] * vz,
            r[2] * vx + r[5] * vy + r[8] * vz)


def _fill(msg, position, quaternion, linear, angular):
    pose, twist = msg.pose.pose, msg.twist.twist
    pose.position.x, pose.position.y, pose.position.z = position
    o = pose.orientation
    o.x, o.y, o.z, o.w = quaternion
    twist.linear.x, twist.linear.y, twist.linear.z = linear
    twist.angular.x, twist.angular.y, twist.angular.z = angular


_HEADER = struct.Struct('<3I')
_POSE = struct.Struct('<7d')
_TWIST = struct.Struct('<6d')
_COVARIANCE = struct.Struct('<36d')


class PackedOdometry(Odometry):
    """nav_msgs/Odometry (same type, md5sum and wire format) with a faster serialisation.

    The generated ``serialize`` builds two ``struct.Struct`` objects and encodes both frame names at every
    call; this one caches the encoded frame names and packs the covariances only when they are not zero (the
    simulator publishes two odometry messages per 1 ms step).
    """

    __slots__ = ()

    def serialize(self, buff):
        """Serialise into ``buff`` (a writable binary buffer), byte for byte as ``Odometry.serialize``."""
        header, pose, twist = self.header, self.pose, self.twist
        p, o = pose.pose.position, pose.pose.orientation
        v, w = twist.twist.linear, twist.twist.angular
        buff.write(_HEADER.pack(header.seq, header.stamp.secs, header.stamp.nsecs))
        buff.write(_frame_bytes(header.frame_id, self.child_frame_id))
        buff.write(_POSE.pack(p.x, p.y, p.z, o.x, o.y, o.z, o.w))
        buff.write(_covariance_bytes(pose.covariance))
        buff.write(_TWIST.pack(v.x, v.y, v.z, w.x, w.y, w.z))
        buff.write(_covariance_bytes(twist.covariance))


def _string_bytes(text):
    data = text.encode('utf-8')
    return struct.pack('<I', len(data)) + data


_ZERO_COVARIANCE = _COVARIANCE.pack(*([0.0] * 36))


@functools.lru_cache(maxsize=64)
def _frame_bytes(frame_id, child_frame_id):
    """Both frame names as serialised strings (frame names are a handful of constants)."""
    return _string_bytes(frame_id) + _string_bytes(child_frame_id)


def _covariance_bytes(covariance):
    return _ZERO_COVARIANCE if not any(covariance) else _COVARIANCE.pack(*covariance)


def new_odometry(frame_id, child_frame_id):
    """An empty odometry (:class:`PackedOdometry`) with its frames set, to be filled in place at every step."""
    msg = PackedOdometry()
    msg.header.frame_id = frame_id
    msg.child_frame_id = child_frame_id
    return msg


def fill_odometry_enu(msg, stamp, position, quaternion, rotation, velocity, omega):
    """Fill an ENU odometry in place from PyBullet's raw data.

    Parameters
    ----------
    msg : nav_msgs/Odometry (frame ``world``, child ``hummingbird/base_link``).
    stamp : rospy.Time.
    position : (3,) world ENU [m]; quaternion : (4,) body FLU -> world ENU ``(x, y, z, w)``.
    rotation : (9,) the same rotation, row-major; velocity, omega : (3,) world ENU [m/s], [rad/s].
    """
    msg.header.stamp = stamp
    _fill(msg, position, quaternion, _to_body(rotation, velocity), _to_body(rotation, omega))


def fill_odometry_ned(msg, stamp, position, quaternion, rotation, velocity, omega):
    """Fill a NED odometry (frame ``worldNED``, child ``hummingbird/base_linkNED``) from raw ENU data.

    Same inputs as :func:`fill_odometry_enu`; the pose becomes world NED and the twist body FRD.
    """
    msg.header.stamp = stamp
    x, y, z = position
    bvx, bvy, bvz = _to_body(rotation, velocity)
    bwx, bwy, bwz = _to_body(rotation, omega)
    _fill(msg, (y, x, -z), quaternion_enu_to_ned(quaternion), (bvx, -bvy, -bvz), (bwx, -bwy, -bwz))


def state_to_odometry(state, stamp, frame_id=WORLD_NED_FRAME, child_frame_id=BASE_NED_FRAME):
    """nav_msgs/Odometry of a :class:`RigidBodyState` (pose in the world frame, twist in the body frame).

    The state's frames are the message's: a NED/FRD state for the default frames, or ``state.to_enu()`` with
    ``world``/``hummingbird/base_link``.
    """
    msg = new_odometry(frame_id, child_frame_id)
    msg.header.stamp = stamp
    rotation = np.asarray(state.rotation, dtype=float)
    _fill(msg, np.asarray(state.position, dtype=float).tolist(),
          frames.rotation_to_quaternion(rotation).tolist(),
          (rotation.T @ np.asarray(state.velocity, dtype=float)).tolist(),
          np.asarray(state.angular_velocity, dtype=float).tolist())
    return msg


def odometry_to_state(msg):
    """:class:`RigidBodyState` of a nav_msgs/Odometry, in the message's frames (e.g. world NED / body FRD).

    Raises ValueError when the message holds a non-finite value or a zero quaternion.
    """
    pose, twist = msg.pose.pose, msg.twist.twist
    p, o, v, w = pose.position, pose.orientation, twist.linear, twist.angular
    return state_from_pose_twist((p.x, p.y, p.z, o.x, o.y, o.z, o.w), (v.x, v.y, v.z, w.x, w.y, w.z))


def transform(stamp, parent, child, position, quaternion, msg=None):
    """A geometry_msgs/TransformStamped ``parent -> child`` (reusing ``msg`` when given)."""
    msg = TransformStamped() if msg is None else msg
    msg.header.stamp = stamp
    msg.header.frame_id = parent
    msg.child_frame_id = child
    t, r = msg.transform.translation, msg.transform.rotation
    t.x, t.y, t.z = position
    r.x, r.y, r.z, r.w = quaternion
    return msg


def world_to_ned_transform(stamp):
    """The static transform ``world`` (ENU) -> ``worldNED``."""
    return transform(stamp, WORLD_FRAME, WORLD_NED_FRAME, (0.0, 0.0, 0.0), WORLD_TO_NED_QUATERNION)
