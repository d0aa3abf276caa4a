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

from quad_control import vec3
from quad_control.control.attitude import AttitudeKinematics
from quad_control.types import ArrayLike, Vector3, Vector6
from quad_control.vec3 import Mat3, Vec3
from quad_control.vehicle import GRAVITY

if TYPE_CHECKING:
    from quad_control.state import RigidBodyState

Floats6 = list[float]
"""A 6-vector as a list of floats (:mod:`quad_control.vec3` says why)."""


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
    estimate : (6,) F_hat = (f_e (3,) world NED [N], tau_e (3,) generalised on the Euler angles [N m]) (a new
        array; ``estimate_floats`` is the list the observer keeps).
    """

    def __init__(self, mass: float, inertia: ArrayLike, c0: float, k0: float | None = None) -> None:
        if not (np.isfinite(c0) and c0 > 0.0):
            raise ValueError(f'estimator gain c0 must be finite and > 0, got {c0}')
        self.mass = float(mass)
        self.inertia = np.array(inertia, dtype=float)
        self._inertia: Mat3 = vec3.rows(self.inertia)
        self.c0 = float(c0)
        self.k0 = float(c0 if k0 is None else k0)
        self.reset()

    def reset(self) -> None:
        """Restart from F_hat = 0 at the next update (its momentum becomes q(0))."""
        self.estimate_floats: Floats6 = [0.0] * 6
        self._integral: Floats6 = [0.0] * 6
        self._q0: Floats6 | None = None
        # The state the last step started from: its rotation's third column (body z in the world) and its
        # kinematics give the model's rate over it.
        self._start: tuple[Vec3, AttitudeKinematics] | None = None

    @property
    def estimate(self) -> Vector6:
        return np.array(self.estimate_floats)

    def momentum(self, velocity: Vector3 | Vec3, kinematics: AttitudeKinematics) -> Vector6:
        """q (6,) = (m p_dot [kg m/s], Q^T I_b omega [kg m^2/s])."""
        return np.array(self._momentum(velocity, kinematics))

    def _momentum(self, velocity: Vector3 | Vec3, kinematics: AttitudeKinematics) -> Floats6:
        m = self.mass
        angular = vec3.mul_t(kinematics.q_rows, vec3.mul(self._inertia, kinematics.w))
        return [m * velocity[0], m * velocity[1], m * velocity[2], *angular]

    def _known_rate(self, body_z: Vec3, kinematics: AttitudeKinematics, thrust: float,
                    torque_body: Vec3) -> Floats6:
        """C^T xi_dot + Delta_u - G (6,): the momentum rate the model explains without F_e; ``body_z`` is the
        rotation's third column (world NED)."""
        omega = kinematics.w
        i_omega = vec3.mul(self._inertia, omega)
        coriolis = vec3.mul_t(kinematics.q_dot_rows, i_omega)
        generalised = vec3.mul_t(kinematics.q_rows, vec3.sub(torque_body, vec3.cross(omega, i_omega)))
        return [-thrust * body_z[0], -thrust * body_z[1], -thrust * body_z[2] + self.mass * GRAVITY,
                coriolis[0] + generalised[0], coriolis[1] + generalised[1], coriolis[2] + generalised[2]]

    def hold(self, state: RigidBodyState, kinematics: AttitudeKinematics, rotation: Mat3 | None = None) -> None:
        """Freeze the estimate at ``state``: Eq. (3.8) restarts from here with F_hat(0) = the current estimate.

        Used while the vehicle rests on the ground, whose reaction must not be learnt as a disturbance.
        ``rotation``: the state's rotation as rows of floats, when the caller has them.
        """
        r = rotation if rotation is not None else vec3.rows(state.rotation)
        self._q0 = self._momentum(vec3.floats(state.velocity), kinematics)
        self._integral = [-e for e in self.estimate_floats]
        self._start = (r[0][2], r[1][2], r[2][2]), kinematics

    def shift(self, index: int, delta: float) -> None:
        """Move component ``index`` of the estimate by ``delta`` [N or N m]: the integral of Eq. (3.8) takes it,
        so that the estimate goes on from the new value (a disturbance learnt by other means)."""
        self.estimate_floats[index] += delta
        self._integral[index] -= delta

    def update(self, state: RigidBodyState, kinematics: AttitudeKinematics, thrust: float,
               torque_body: Vector3 | Vec3, dt: float, rotation: Mat3 | None = None) -> Vector6:
        """Advance by ``dt`` [s] to ``state``, reached under the command applied over the step.

        Parameters
        ----------
        state : RigidBodyState (world NED / body FRD) at the end of the step.
        kinematics : AttitudeKinematics of ``state``.
        thrust, torque_body : command u_T [N] and tau^b (3,) FRD [N m] applied during the step.
        dt : step [s].
        rotation : the state's rotation as rows of floats, when the caller has them.

        Returns
        -------
        estimate (6,): see the class attributes.
        """
        return np.array(self.update_floats(state, kinematics, thrust, torque_body, dt, rotation))

    def update_floats(self, state: RigidBodyState, kinematics: AttitudeKinematics, thrust: float,
                      torque_body: Vector3 | Vec3, dt: float, rotation: Mat3 | None = None) -> Floats6:
        """:meth:`update` returning the observer's own list of floats (read it, do not modify it)."""
        r = rotation if rotation is not None else vec3.rows(state.rotation)
        q = self._momentum(vec3.floats(state.velocity), kinematics)
        if self._q0 is None or self._start is None:
            self._q0 = q
        else:
            # Rectangle rule over the step just ended: the model's rate at its start, under its command.
            known = self._known_rate(*self._start, thrust, vec3.floats(torque_body))
            c0, k0 = self.c0, self.k0
            integral = [i + dt * (c0 * e + k0 * k)
                        for i, e, k in zip(self._integral, self.estimate_floats, known, strict=True)]
            self._integral = integral
            self.estimate_floats = [k0 * (qi - q0) - i for qi, q0, i in zip(q, self._q0, integral, strict=True)]
        self._start = (r[0][2], r[1][2], r[2][2]), kinematics
        return self.estimate_floats
