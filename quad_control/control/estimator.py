"""Momentum-based estimator of the external wrench and unmodelled dynamics (report section 3.2.1, Eq. (3.8)).

Model (3.7) in the coordinates ``xi = (p, eta)``: position p in world NED and ZYX Euler angles eta,

    M_xi xi_ddot + C_xi xi_dot + G_xi = Delta_u + F_e,
    M_xi = diag(m I_3, Q^T I_b Q),   G_xi = (-m g e3, 0),   Delta_u = (-u_T R e3, Q^T tau^b),

with the generalised momentum ``q = M_xi xi_dot = (m p_dot, Q^T I_b omega)``. Since M_dot = C + C^T,
``q_dot = Delta_u + F_e - G_xi + C_xi^T xi_dot``, and Eq. (3.8)

    F_hat(t) = k0 q(t) - int_0^t [c0 F_hat + k0 (C^T xi_dot + Delta_u - G)] dsigma  (with q(0) removed)

gives ``F_hat_dot = k0 F_e - c0 F_hat``: with ``k0 = c0`` (the only estimator gain of table 3.1) the estimate
follows the true wrench through a first-order lag of time constant 1/c0 and unit DC gain. ``C^T xi_dot`` is
evaluated as ``(0, Q_dot^T I_b omega - Q^T (omega x I_b omega))`` without forming C. The integral is advanced
with the command applied over the last step (known exactly by the controller that sent it).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from quad_control.control.attitude import AttitudeKinematics, cross
from quad_control.types import ArrayLike, Matrix3, Vector3, Vector6
from quad_control.vehicle import GRAVITY

if TYPE_CHECKING:
    from quad_control.state import RigidBodyState


class MomentumObserver:
    """Eq. (3.8) in discrete time.

    Parameters
    ----------
    mass : model mass [kg].
    inertia : (3, 3) model inertia, body FRD [kg m^2].
    c0 : observer gain [1/s] (> 0); k0 defaults to it (unit DC gain).
    k0 : momentum gain [1/s] (optional).

    Attributes
    ----------
    estimate : (6,) F_hat = (f_e (3,) world NED [N], tau_e (3,) generalised on the Euler angles [N m]).
    """

    def __init__(self, mass: float, inertia: ArrayLike, c0: float, k0: float | None = None) -> None:
        if not (np.isfinite(c0) and c0 > 0.0):
            raise ValueError(f'estimator gain c0 must be finite and > 0, got {c0}')
        self.mass = float(mass)
        self.inertia = np.array(inertia, dtype=float)
        self.c0 = float(c0)
        self.k0 = float(c0 if k0 is None else k0)
        self.reset()

    def reset(self) -> None:
        """Restart from F_hat = 0 at the next update (its momentum becomes q(0))."""
        self.estimate: Vector6 = np.zeros(6)
        self._integral: Vector6 = np.zeros(6)
        self._q0: Vector6 | None = None
        # The state the last step started from: its rotation and kinematics give the model's rate over it.
        self._start: tuple[Matrix3, AttitudeKinematics] | None = None

    def momentum(self, velocity: Vector3, kinematics: AttitudeKinematics) -> Vector6:
        """q (6,) = (m p_dot [kg m/s], Q^T I_b omega [kg m^2/s])."""
        q = np.empty(6)
        q[:3] = self.mass * velocity
        q[3:] = kinematics.q.T @ (self.inertia @ kinematics.omega)
        return q

    def _known_rate(self, rotation: Matrix3, kinematics: AttitudeKinematics, thrust: float,
                    torque_body: Vector3) -> Vector6:
        """C^T xi_dot + Delta_u - G (6,): the momentum rate the model explains without F_e."""
        rate = np.empty(6)
        rate[:3] = -thrust * rotation[:, 2]
        rate[2] += self.mass * GRAVITY
        omega = kinematics.omega
        i_omega = self.inertia @ omega
        rate[3:] = kinematics.q_dot.T @ i_omega + kinematics.q.T @ (torque_body - cross(omega, i_omega))
        return rate

    def hold(self, state: RigidBodyState, kinematics: AttitudeKinematics) -> None:
        """Freeze the estimate at ``state``: Eq. (3.8) restarts from here with F_hat(0) = the current estimate.

        Used while the vehicle rests on the ground, whose reaction must not be learnt as a disturbance.
        """
        self._q0 = self.momentum(state.velocity, kinematics)
        self._integral = -self.estimate.copy()
        self._start = state.rotation, kinematics

    def update(self, state: RigidBodyState, kinematics: AttitudeKinematics, thrust: float, torque_body: Vector3,
               dt: float) -> Vector6:
        """Advance by ``dt`` [s] to ``state``, reached under the command applied over the step.

        Parameters
        ----------
        state : RigidBodyState (world NED / body FRD) at the end of the step.
        kinematics : AttitudeKinematics of ``state``.
        thrust, torque_body : command u_T [N] and tau^b (3,) FRD [N m] applied during the step.
        dt : step [s].

        Returns
        -------
        estimate (6,): see the class attributes.
        """
        q = self.momentum(state.velocity, kinematics)
        if self._q0 is None or self._start is None:
            self._q0 = q
        else:
            # Rectangle rule over the step just ended: the model's rate at its start, under its command.
            known = self._known_rate(*self._start, thrust, torque_body)
            self._integral += dt * (self.c0 * self.estimate + self.k0 * known)
            self.estimate = self.k0 * (q - self._q0) - self._integral
        self._start = state.rotation, kinematics
        return self.estimate
