"""Passivity-based controller with the momentum-based wrench estimator (report section 3.2, Eqs. (3.8)-(3.10)).

:class:`PController` is the hierarchical :class:`~quad_control.control.hierarchical.Controller` with two
computations replaced, as the report's class design says: the virtual acceleration (Eq. (3.9)) compensates
the estimated external force, and the torque (Eq. (3.10)) is the passivity-based law in Euler coordinates
instead of the feedback linearisation, compensating the estimated external torque. The estimate of Eq. (3.8)
(:class:`~quad_control.control.estimator.MomentumObserver`) is smoothed by an LP2Filter (section 3.3).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from quad_control import vec3
from quad_control.control.attitude import AttitudeKinematics
from quad_control.control.estimator import MomentumObserver
from quad_control.control.hierarchical import Controller
from quad_control.control.lp2filter import LP2Filter
from quad_control.types import Vector3, Vector6
from quad_control.vec3 import Mat3, Vec3
from quad_control.vehicle import VehicleModel

if TYPE_CHECKING:
    from quad_control.control.config import ControllerConfig
    from quad_control.control.reference import Reference
    from quad_control.state import RigidBodyState


class PController(Controller):
    """Passivity-based controller; same interface as :class:`Controller`.

    Gains (table 3.1): K_P = kp, K_D = kpd [N/m, N s/m] in Eq. (3.9); K_O = ko, D_O = kod [N m/rad,
    N m s/rad] and nu = v [1/s] in Eq. (3.10); c0 [1/s] for Eq. (3.8); ``estimator`` false drops the
    compensation terms (the laws stay passivity-based).

    Attributes
    ----------
    estimate : (6,) smoothed F_hat = (f_e world NED [N], tau_e on the Euler angles [N m]) (a new array; the
        law keeps the list ``estimate_floats``).
    raw_estimate : (6,) F_hat before smoothing (likewise ``raw_estimate_floats``).
    """

    LEARNS_ON_A_FOOT = True
    """Pivoted on a foot before lift-off the estimate goes on learning the weight (upwards only): hop, 24
    directions x scales 0.7, 1.0, 1.2, within all three of issue 13's bounds at 1-1.5 N 96 -> 116 of 144 (1.5 N at
    0.7: 3.54 -> 2.82 cm over the whole flight); the report's mission in 1 N 2.27 -> 2.18 cm."""

    def __init__(self, config: ControllerConfig, model: VehicleModel) -> None:
        self.observer = MomentumObserver(model.mass, model.inertia, config.c0)
        self.estimate_filter = LP2Filter(config.estFilterBand, config.estFilterBand, config.estFilterRate)
        super().__init__(config, model)

    def reset(self) -> None:
        super().reset()
        self.observer.reset()
        self.estimate_filter.reset()
        self.estimate_floats: list[float] = [0.0] * 6
        self.raw_estimate_floats: list[float] = [0.0] * 6

    @property
    def estimate(self) -> Vector6:
        return np.array(self.estimate_floats)

    @property
    def raw_estimate(self) -> Vector6:
        return np.array(self.raw_estimate_floats)

    def observe(self, state: RigidBodyState, kinematics: AttitudeKinematics, dt: float, grounded: bool,
                rotation: Mat3 | None = None) -> None:
        """Advance Eq. (3.8) with the command sent at the previous step; hold it while grounded."""
        if not self.config.estimator:
            return
        if grounded:
            # The ground's reaction is no disturbance to compensate in flight: keep the estimate as it is.
            self.observer.hold(state, kinematics, rotation)
        else:
            self.raw_estimate_floats = self.observer.update_floats(state, kinematics, self.thrust, self.torque_body,
                                                                   dt, rotation)
        self.estimate_floats = self.estimate_filter.update_floats(self.raw_estimate_floats, dt)[0]

    def _learn_weight(self, e_z: float, dt: float) -> None:
        """On its feet at take-off, the estimate's vertical force grows by ``m takeoff_kpi e_z`` per second
        towards the weight the model misses (without the estimator or with takeoff_kpi 0: the hierarchical
        law's integral).

        Eq. (3.8) sees no disturbance there: the ground's reaction cancels the missing weight until the thrust
        carries the vehicle, so alone the estimate learns it only after lift-off, from the climb's error (model
        30 % light, no wind: 3.15 cm over the hop). Meanwhile Eq. (3.8) keeps pulling the estimate at c0 towards
        what the ground leaves unexplained (the thrust's excess over the model's weight): on the feet the two
        balance at about ``m takeoff_kpi / c0`` x the height error (72 N/m at 3000), which lifts the vehicle
        off with the missing weight in the estimate (1.66 cm; held there and integrated instead, 1.33 cm at
        0.7 but 2.73 cm at a model 20 % heavy, which lifts off early and overshoots).
        """
        c = self.config
        if not (c.estimator and c.takeoff_kpi > 0.0):
            super()._learn_weight(e_z, dt)
            return
        self.observer.shift(2, self.mass * c.takeoff_kpi * e_z * dt)
        self.raw_estimate_floats = self.observer.estimate_floats

    def virtual_acceleration(self, state: RigidBodyState, ref: Reference, e_p: Vector3 | Vec3,
                             e_v: Vector3 | Vec3, kinematics: AttitudeKinematics) -> Vec3:
        """Eq. (3.9): mu_bar = p_ddot_d - (K_P e_p + K_D e_p_dot (+ K_Pi int e_p)) / m - f_hat_e / m (3,) NED."""
        c = self.config
        kp, kpd, m = c.kp, c.kpd, self.mass
        force = (kp * e_p[0] + kpd * e_v[0], kp * e_p[1] + kpd * e_v[1], kp * e_p[2] + kpd * e_v[2])
        if c.kpi:
            force = vec3.add(force, vec3.scale(c.kpi, vec3.floats(self.position_integral)))
        ax, ay, az = vec3.floats(ref.acceleration)
        mu = (ax - force[0] / m, ay - force[1] / m, az - force[2] / m)
        if c.estimator:
            f = self.estimate_floats
            mu = (mu[0] - f[0] / m, mu[1] - f[1] / m, mu[2] - f[2] / m)
        return mu

    def torque(self, state: RigidBodyState, kinematics: AttitudeKinematics, e_eta: Vector3 | Vec3,
               e_eta_dot: Vector3 | Vec3, eta_d_dot: Vector3 | Vec3, eta_d_ddot: Vector3 | Vec3) -> Vec3:
        """Eq. (3.10): tau^b = Q^-T (M eta_r_ddot + C eta_r_dot - tau_hat_e - D_O nu_eta - K_O e_eta), FRD (3,).

        ``eta_r_dot = eta_d_dot - nu e_eta``, ``eta_r_ddot = eta_d_ddot - nu e_eta_dot``,
        ``nu_eta = e_eta_dot + nu e_eta``. With M = Q^T I_b Q and C = Q^T (I_b Q_dot - S(I_b omega) Q),
        ``Q^-T (M a + C b) = I_b (Q a + Q_dot b) + (Q b) x (I_b omega)``.
        """
        c = self.config
        nu, ko, kod = c.v, c.ko, c.kod
        e, ed = vec3.floats(e_eta), vec3.floats(e_eta_dot)
        eta_r_dot = vec3.sub(vec3.floats(eta_d_dot), vec3.scale(nu, e))
        eta_r_ddot = vec3.sub(vec3.floats(eta_d_ddot), vec3.scale(nu, ed))
        nu_eta = vec3.add(ed, vec3.scale(nu, e))
        inertia = self._inertia
        q_b = vec3.mul(kinematics.q_rows, eta_r_dot)
        model = vec3.add(
            vec3.mul(inertia, vec3.add(vec3.mul(kinematics.q_rows, eta_r_ddot),
                                       vec3.mul(kinematics.q_dot_rows, eta_r_dot))),
            vec3.cross(q_b, vec3.mul(inertia, kinematics.w)))
        generalised = (-kod * nu_eta[0] - ko * e[0], -kod * nu_eta[1] - ko * e[1], -kod * nu_eta[2] - ko * e[2])
        if c.koi:
            generalised = vec3.sub(generalised, vec3.scale(c.koi, vec3.floats(self.attitude_integral)))
        if c.estimator:
            generalised = vec3.sub(generalised, self.estimate_floats[3:])
        return vec3.add(model, kinematics.generalised_to_body(generalised))

    def hover_thrust(self) -> float:
        """Model weight plus the estimated unmodelled downward force [N] (used by the failsafe)."""
        extra = self.estimate_floats[2] if self.config.estimator else 0.0
        return max(0.0, super().hover_thrust() + extra)
