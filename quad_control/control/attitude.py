"""Euler-angle kinematics shared by the controllers and the estimator (report section 3.1).

ZYX angles ``eta = (roll phi, pitch theta, yaw psi)`` of the body FRD in world NED; ``omega_b = Q(eta) eta_dot``
with the report's Q. The rotational dynamics in these coordinates are

    M(eta) eta_ddot + C(eta, eta_dot) eta_dot = Q^T (tau^b + tau_e^b),   M = Q^T I_b Q,
    C = Q^T (I_b Q_dot - S(I_b omega) Q),

a factorisation with ``M_dot = C + C^T`` (S(.) is the skew-symmetric cross-product matrix), so the generalised
momentum of Eq. (3.8) obeys ``q_dot = Q^T tau^b + C^T eta_dot + Q^T tau_e^b``. All functions take and return
plain floats / small numpy arrays and avoid building matrices the callers do not need.
"""
import math

import numpy as np

from quad_control.frames import wrap_angle
from quad_control.types import Matrix3, Vector3


def euler_from_rotation(r: Matrix3) -> Vector3:
    """ZYX angles (roll, pitch, yaw) (3,) [rad] of a body FRD -> world NED rotation (3, 3), as
    ``frames.rotation_to_euler`` (yaw in (-pi, pi]) with scalar math instead of array calls."""
    r20 = float(r[2, 0])
    pitch = -math.asin(min(max(r20, -1.0), 1.0))
    roll = math.atan2(float(r[2, 1]), float(r[2, 2]))
    yaw = wrap_angle(math.atan2(float(r[1, 0]), float(r[0, 0])))
    return np.array([roll, pitch, yaw])


def q_matrix(roll: float, pitch: float) -> Matrix3:
    """Q (3, 3) of section 3.1: body FRD angular velocity = Q @ ZYX Euler-angle rates."""
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    return np.array([[1.0, 0.0, -sp],
                     [0.0, cr, cp * sr],
                     [0.0, -sr, cp * cr]])


def q_inverse(roll: float, pitch: float) -> Matrix3:
    """Q^-1 (3, 3): Euler-angle rates from body rates (defined for |pitch| < pi/2)."""
    cr, sr, cp, tp = math.cos(roll), math.sin(roll), math.cos(pitch), math.tan(pitch)
    return np.array([[1.0, sr * tp, cr * tp],
                     [0.0, cr, -sr],
                     [0.0, sr / cp, cr / cp]])


def q_dot(roll: float, pitch: float, roll_rate: float, pitch_rate: float) -> Matrix3:
    """Time derivative of Q (3, 3) along the Euler-angle rates [1/s]."""
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    return np.array([[0.0, 0.0, -cp * pitch_rate],
                     [0.0, -sr * roll_rate, -sp * sr * pitch_rate + cp * cr * roll_rate],
                     [0.0, -cr * roll_rate, -sp * cr * pitch_rate - cp * sr * roll_rate]])


def cross(a: Vector3, b: Vector3) -> Vector3:
    """Cross product of two (3,) arrays (cheaper than numpy.cross for single vectors: on Python floats)."""
    ax, ay, az = a.tolist()
    bx, by, bz = b.tolist()
    return np.array([ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx])


class AttitudeKinematics:
    """Q, Q^-1, Q_dot and the Euler-angle rates of one state, computed once per control step.

    Parameters
    ----------
    euler : (3,) ZYX angles (roll, pitch, yaw) [rad], |pitch| < pi/2.
    omega : (3,) body FRD angular velocity [rad/s].
    """

    __slots__ = ('euler', 'omega', 'q', 'q_inv', 'euler_rate', 'q_dot')

    def __init__(self, euler: Vector3, omega: Vector3) -> None:
        roll, pitch = float(euler[0]), float(euler[1])
        self.euler = euler
        self.omega = omega
        self.q = q_matrix(roll, pitch)
        self.q_inv = q_inverse(roll, pitch)
        self.euler_rate = self.q_inv @ omega
        self.q_dot = q_dot(roll, pitch, float(self.euler_rate[0]), float(self.euler_rate[1]))

    def generalised_to_body(self, torque_eta: Vector3) -> Vector3:
        """Q^-T @ torque_eta: a generalised torque in Euler coordinates [N m] to a body FRD torque [N m]."""
        return self.q_inv.T @ torque_eta

    def body_to_generalised(self, torque_body: Vector3) -> Vector3:
        """Q^T @ torque_body: a body FRD torque [N m] to the generalised torque on the Euler angles [N m]."""
        return self.q.T @ torque_body
