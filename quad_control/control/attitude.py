"""Euler-angle kinematics shared by the controllers and the estimator (report section 3.1).

ZYX angles ``eta = (roll phi, pitch theta, yaw psi)`` of the body FRD in world NED; ``omega_b = Q(eta) eta_dot``
with the report's Q. The rotational dynamics in these coordinates are

    M(eta) eta_ddot + C(eta, eta_dot) eta_dot = Q^T (tau^b + tau_e^b),   M = Q^T I_b Q,
    C = Q^T (I_b Q_dot - S(I_b omega) Q),

a factorisation with ``M_dot = C + C^T`` (S(.) is the skew-symmetric cross-product matrix), so the generalised
momentum of Eq. (3.8) obeys ``q_dot = Q^T tau^b + C^T eta_dot + Q^T tau_e^b``. The per-step work is on tuples of
floats (:mod:`quad_control.vec3` says why); the array forms are for callers that want numpy.
"""
import math

import numpy as np

from quad_control import vec3
from quad_control.frames import wrap_angle
from quad_control.types import Matrix3, Vector3
from quad_control.vec3 import Mat3, Vec3


def euler_from_rotation(r: Matrix3) -> Vector3:
    """ZYX angles (roll, pitch, yaw) (3,) [rad] of a body FRD -> world NED rotation (3, 3), as
    ``frames.rotation_to_euler`` (yaw in (-pi, pi])."""
    return np.array(euler_from_rows(vec3.rows(r)))


def euler_from_rows(r: Mat3) -> Vec3:
    """:func:`euler_from_rotation` of a rotation given as rows of floats (:mod:`quad_control.vec3`)."""
    pitch = -math.asin(vec3.clip(r[2][0], -1.0, 1.0))
    roll = math.atan2(r[2][1], r[2][2])
    yaw = wrap_angle(math.atan2(r[1][0], r[0][0]))
    return roll, pitch, yaw


def _q_rows(roll: float, pitch: float) -> Mat3:
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    return ((1.0, 0.0, -sp),
            (0.0, cr, cp * sr),
            (0.0, -sr, cp * cr))


def _q_inverse_rows(roll: float, pitch: float) -> Mat3:
    cr, sr, cp, tp = math.cos(roll), math.sin(roll), math.cos(pitch), math.tan(pitch)
    return ((1.0, sr * tp, cr * tp),
            (0.0, cr, -sr),
            (0.0, sr / cp, cr / cp))


def _q_dot_rows(roll: float, pitch: float, roll_rate: float, pitch_rate: float) -> Mat3:
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    return ((0.0, 0.0, -cp * pitch_rate),
            (0.0, -sr * roll_rate, -sp * sr * pitch_rate + cp * cr * roll_rate),
            (0.0, -cr * roll_rate, -sp * cr * pitch_rate - cp * sr * roll_rate))


def q_matrix(roll: float, pitch: float) -> Matrix3:
    """Q (3, 3) of section 3.1: body FRD angular velocity = Q @ ZYX Euler-angle rates."""
    return vec3.matrix(_q_rows(roll, pitch))


def q_inverse(roll: float, pitch: float) -> Matrix3:
    """Q^-1 (3, 3): Euler-angle rates from body rates (defined for |pitch| < pi/2)."""
    return vec3.matrix(_q_inverse_rows(roll, pitch))


def q_dot(roll: float, pitch: float, roll_rate: float, pitch_rate: float) -> Matrix3:
    """Time derivative of Q (3, 3) along the Euler-angle rates [1/s]."""
    return vec3.matrix(_q_dot_rows(roll, pitch, roll_rate, pitch_rate))


def cross(a: Vector3, b: Vector3) -> Vector3:
    """Cross product of two (3,) arrays, as a (3,) array."""
    return np.array(vec3.cross(vec3.floats(a), vec3.floats(b)))


class AttitudeKinematics:
    """Q, Q^-1, Q_dot and the Euler-angle rates of one state, computed once per control step.

    Parameters
    ----------
    euler : (3,) ZYX angles (roll, pitch, yaw) [rad], |pitch| < pi/2 (an array or a tuple of floats).
    omega : (3,) body FRD angular velocity [rad/s].

    The laws use the tuple forms (:mod:`quad_control.vec3`): ``rates`` (Euler-angle rates), ``w`` (omega),
    ``q_rows``, ``q_inv_rows``, ``q_dot_rows``; the array forms ``q``, ``q_inv``, ``q_dot``, ``euler_rate``
    are built on request.
    """

    __slots__ = ('euler', 'omega', 'w', 'q_rows', 'q_inv_rows', 'rates', 'q_dot_rows')

    def __init__(self, euler: Vector3 | Vec3, omega: Vector3 | Vec3) -> None:
        roll, pitch = float(euler[0]), float(euler[1])
        self.euler = euler
        self.omega = omega
        self.w = wx, wy, wz = vec3.floats(omega)
        # Q, Q^-1 and Q_dot as in q_matrix, q_inverse and q_dot, sharing one evaluation of the sines and cosines.
        cr, sr, cp, sp, tp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.tan(pitch)
        self.q_rows = ((1.0, 0.0, -sp), (0.0, cr, cp * sr), (0.0, -sr, cp * cr))
        self.q_inv_rows = q_inv = ((1.0, sr * tp, cr * tp), (0.0, cr, -sr), (0.0, sr / cp, cr / cp))
        self.rates = vec3.mul(q_inv, (wx, wy, wz))
        rr, pr = self.rates[0], self.rates[1]
        self.q_dot_rows = ((0.0, 0.0, -cp * pr), (0.0, -sr * rr, -sp * sr * pr + cp * cr * rr),
                           (0.0, -cr * rr, -sp * cr * pr - cp * sr * rr))

    @property
    def q(self) -> Matrix3:
        return vec3.matrix(self.q_rows)

    @property
    def q_inv(self) -> Matrix3:
        return vec3.matrix(self.q_inv_rows)

    @property
    def q_dot(self) -> Matrix3:
        return vec3.matrix(self.q_dot_rows)

    @property
    def euler_rate(self) -> Vector3:
        """(3,) Euler-angle rates eta_dot = Q^-1 omega [rad/s]."""
        return np.array(self.rates)

    def generalised_to_body(self, torque_eta: Vector3 | Vec3) -> Vec3:
        """Q^-T @ torque_eta: a generalised torque in Euler coordinates [N m] to a body FRD torque [N m]."""
        return vec3.mul_t(self.q_inv_rows, torque_eta)

    def body_to_generalised(self, torque_body: Vector3 | Vec3) -> Vec3:
        """Q^T @ torque_body: a body FRD torque [N m] to the generalised torque on the Euler angles [N m]."""
        return vec3.mul_t(self.q_rows, torque_body)
