"""Frames shared by every module: ENU/NED, FLU/FRD, quaternions, ZYX Euler angles and yaw wrapping.

Conventions (docs/ROS_API.md): the scene's world frame is ENU (``world``); planning, odometry given to the
controller and its commands are in world NED (``worldNED``: x north = ENU y, y east = ENU x, z down) with the
body frame FRD. Quaternions are ``(x, y, z, w)`` as in ROS and PyBullet. Euler angles are ZYX
(yaw psi, pitch theta, roll phi): ``R = Rz(psi) @ Ry(theta) @ Rx(phi)``, body -> world.

This module holds the package's only angle wrap (:func:`wrap_angle`) and its only yaw-from-quaternion
(:func:`yaw_from_quaternion`): both take Python floats on a math fast path (the 1 kHz controller and the
planner's step loop call them on single numbers) and arrays on a numpy path (the same bits for the wrap; the
yaw's ``np.arctan2`` may differ from ``math.atan2`` in the last bit).
"""
import math
from typing import Any, overload

import numpy as np

from quad_control.types import ArrayLike, FloatArray, Matrix3, Quaternion, Vector3, VectorLike

TWO_PI = 2.0 * math.pi
"""One turn [rad]."""

ENU_TO_NED = np.array([[0.0, 1.0, 0.0],
                       [1.0, 0.0, 0.0],
                       [0.0, 0.0, -1.0]])
"""Maps a world ENU vector to world NED (and back: the matrix is its own inverse)."""

FLU_TO_FRD = np.diag([1.0, -1.0, -1.0])
"""Maps a body FLU vector to body FRD (and back)."""


@overload
def wrap_angle(angle: float) -> float: ...


@overload
def wrap_angle(angle: FloatArray | list[float]) -> FloatArray: ...


def wrap_angle(angle: float | ArrayLike) -> float | FloatArray:
    """Wrap an angle [rad] to the interval (-pi, pi].

    Parameters
    ----------
    angle : a float (numpy's float64 included) or an array-like of any shape [rad].

    Returns
    -------
    A float for a float, an int or a 0-d array, else an array of the input's shape.

    A float takes ``math`` (numpy's per-call overhead dominates on one number: bench/README.md,
    Micro-measurements); anything else ``np.mod``. Both compute ``pi - ((pi - a) mod 2 pi)`` with the same
    floored remainder: they agree to the bit.
    """
    if isinstance(angle, float):
        return math.pi - (math.pi - angle) % TWO_PI
    wrapped = np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), TWO_PI)
    return float(wrapped) if np.ndim(wrapped) == 0 else wrapped


@overload
def yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float: ...


@overload
def yaw_from_quaternion(x: FloatArray, y: FloatArray, z: FloatArray, w: FloatArray) -> FloatArray: ...


def yaw_from_quaternion(x: Any, y: Any, z: Any, w: Any) -> float | FloatArray:
    """ZYX yaw [rad] in [-pi, pi] of the rotation of a unit quaternion ``(x, y, z, w)`` (body -> world).

    The heading of the body x axis in the quaternion's world frame: NED yaw (from north, clockwise seen from
    above) for an FRD -> NED quaternion, ENU yaw (from east, counter-clockwise) for an FLU -> ENU one.
    Floats give a float (``math.atan2``); (N,) arrays, e.g. the columns of recorded odometry, an (N,) array
    (``np.arctan2``, which may differ from ``math.atan2`` in the last bit). The quaternion is assumed normalised
    (as every ROS message and PyBullet state holds it).
    """
    sine = 2.0 * (w * z + x * y)
    cosine = 1.0 - 2.0 * (y * y + z * z)
    if isinstance(sine, float):
        return math.atan2(sine, cosine)
    return np.arctan2(sine, cosine)


def enu_to_ned(vector: ArrayLike) -> FloatArray:
    """Convert a world vector (3,) or (N, 3) between ENU and NED (the map is an involution)."""
    return np.asarray(vector, dtype=float) @ ENU_TO_NED.T


ned_to_enu = enu_to_ned


def flu_to_frd(vector: ArrayLike) -> FloatArray:
    """Convert a body vector (3,) or (N, 3) between FLU and FRD (the map is an involution)."""
    return np.asarray(vector, dtype=float) @ FLU_TO_FRD.T


frd_to_flu = flu_to_frd


def rotation_enu_to_ned(rotation_enu_flu: ArrayLike) -> Matrix3:
    """Body FLU -> world ENU rotation (3, 3) to body FRD -> world NED rotation (3, 3), and back."""
    return ENU_TO_NED @ np.asarray(rotation_enu_flu, dtype=float) @ FLU_TO_FRD


rotation_ned_to_enu = rotation_enu_to_ned


def quaternion_to_rotation(q: VectorLike) -> Matrix3:
    """Rotation matrix (3, 3) of a quaternion ``(x, y, z, w)`` (normalised first)."""
    # Scalar math: called at 1 kHz by the controller, where numpy's per-call overhead on 4 numbers dominates.
    x, y, z, w = (float(c) for c in q)
    scale = 2.0 / (x * x + y * y + z * z + w * w)
    xx, yy, zz = scale * x * x, scale * y * y, scale * z * z
    xy, xz, yz = scale * x * y, scale * x * z, scale * y * z
    wx, wy, wz = scale * w * x, scale * w * y, scale * w * z
    return np.array([
        [1.0 - yy - zz, xy - wz, xz + wy],
        [xy + wz, 1.0 - xx - zz, yz - wx],
        [xz - wy, yz + wx, 1.0 - xx - yy],
    ])


def rotation_to_quaternion(rotation: ArrayLike) -> Quaternion:
    """Unit quaternion ``(x, y, z, w)`` with ``w >= 0`` of a rotation matrix (3, 3) (Shepperd's method)."""
    r = np.asarray(rotation, dtype=float)
    trace = np.trace(r)
    candidates = np.array([trace, r[0, 0], r[1, 1], r[2, 2]])
    k = int(np.argmax(candidates))
    # Dividing by the largest component keeps the conversion well conditioned for every rotation.
    if k == 0:
        s = 2.0 * np.sqrt(1.0 + trace)
        q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, 0.25 * s]
    elif k == 1:
        s = 2.0 * np.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        q = [0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s, (r[2, 1] - r[1, 2]) / s]
    elif k == 2:
        s = 2.0 * np.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
        q = [(r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s, (r[0, 2] - r[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
        q = [(r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s, (r[1, 0] - r[0, 1]) / s]
    quaternion = np.array(q)
    return quaternion if quaternion[3] >= 0 else -quaternion


def euler_to_rotation(roll: float, pitch: float, yaw: float) -> Matrix3:
    """ZYX Euler angles [rad] to the body -> world rotation ``Rz(yaw) Ry(pitch) Rx(roll)`` (3, 3)."""
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def rotation_to_euler(rotation: ArrayLike) -> Vector3:
    """ZYX Euler angles ``(roll, pitch, yaw)`` [rad] of a body -> world rotation (3, 3); yaw in (-pi, pi]."""
    # Scalar math on the five entries used (quad_control/vec3.py says why): called for every logged sample.
    r = np.asarray(rotation, dtype=float)
    (r00, _, _), (r10, _, _), (r20, r21, r22) = r.tolist()
    pitch = -math.asin(min(max(r20, -1.0), 1.0))
    roll = math.atan2(r21, r22)
    yaw = wrap_angle(math.atan2(r10, r00))
    return np.array([roll, pitch, yaw])


def euler_rate_matrix(roll: float, pitch: float) -> Matrix3:
    """Matrix Q of the report (section 3.1) with ``omega_body = Q @ eta_dot`` for ZYX angles.

    Q = [[1, 0, -s_theta], [0, c_phi, c_theta s_phi], [0, -s_phi, c_theta c_phi]].
    """
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    return np.array([[1.0, 0.0, -sp],
                     [0.0, cr, cp * sr],
                     [0.0, -sr, cp * cr]])


def body_rates_to_euler_rates(euler: VectorLike, omega_body: ArrayLike) -> Vector3:
    """Euler-angle rates (3,) from body angular velocity (3,): ``eta_dot = Q^-1 omega`` (pitch != +-pi/2)."""
    return np.linalg.solve(euler_rate_matrix(euler[0], euler[1]), np.asarray(omega_body, dtype=float))


@overload
def yaw_ned_to_enu(yaw_ned: float) -> float: ...


@overload
def yaw_ned_to_enu(yaw_ned: FloatArray | list[float]) -> FloatArray: ...


def yaw_ned_to_enu(yaw_ned: float | ArrayLike) -> float | FloatArray:
    """Heading in NED (from north, clockwise) to ENU yaw (from east, counter-clockwise), wrapped to (-pi, pi]
    (and back: the map is an involution). A float gives a float, an array an array of its shape [rad]."""
    return wrap_angle(np.pi / 2.0 - np.asarray(yaw_ned, dtype=float))


yaw_enu_to_ned = yaw_ned_to_enu
