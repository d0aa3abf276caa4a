"""Hierarchical controller of report section 3.1: outer position loop, inner attitude loop (Eqs. (3.1)-(3.6)).

Frames: world NED (z down, gravity +g along z) and body FRD. The translational model is
``m p_ddot = m g e3 - u_T R e3 + f_e``; the outer loop demands the acceleration ``mu`` (Eq. (3.1)) that the
thrust direction and magnitude realise (Eqs. (3.2)-(3.4)); the inner loop linearises the Euler-angle dynamics
(Eqs. (3.5)-(3.6)). :class:`~quad_control.control.passivity.PController` overrides only
:meth:`Controller.virtual_acceleration` and :meth:`Controller.torque`.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from quad_control import vec3
from quad_control.control.attitude import AttitudeKinematics, euler_from_rows
from quad_control.control.lp2filter import LP2Filter
from quad_control.frames import wrap_angle
from quad_control.types import Vector3
from quad_control.vec3 import Mat3, Vec3
from quad_control.vehicle import GRAVITY, VehicleModel

if TYPE_CHECKING:
    from quad_control.control.config import ControllerConfig
    from quad_control.control.reference import Reference
    from quad_control.state import RigidBodyState

TORQUE_SHARE = 0.5
"""Fraction of the rotors' torque authority at the commanded thrust that the controller may demand in flight
(roll and pitch: l u_T / 2 moves one rotor pair by the whole per-rotor share; yaw: k_m u_T); the rest is margin
for the allocation. Tried in closed loop: 1.0 lets saturated bang-bang torques excite the attitude (the
PController's mission: 0.75 -> 1.21 cm after the take-off, yaw 0.0022 -> 0.0056 rad), 0.35 clips ordinary
manoeuvres. The take-off and a landing's foot contact may use another share for roll and pitch
(``takeoff_torque_share``, ``landing_torque_share``, :attr:`Controller.torque_share`)."""


class Controller:
    """Hierarchical controller: (state, reference, dt) -> (thrust u_T [N], torque tau^b (3,) FRD [N m]).

    ``LEARNS_ON_A_FOOT`` (False here): whether the take-off's weight learning (:meth:`_learn_weight`) goes on,
    upwards only, while the vehicle is pivoted on a foot before lift-off. Measured on this law (hop, 8
    directions): 1 N at scale 0.7 3.19 -> 3.88 cm over the whole flight, 0 N at 0.7 1.14 -> 2.45 (its integral
    overshoots once the vehicle carries itself); :class:`PController` does.

    Parameters
    ----------
    config : ControllerConfig (gains, filter bandwidths, saturations).
    model : VehicleModel the controller believes in (mass [kg], inertia (3, 3) FRD [kg m^2], rotor limits).
    """

    LEARNS_ON_A_FOOT = False

    def __init__(self, config: ControllerConfig, model: VehicleModel) -> None:
        self.config = config
        self.model = model
        """The vehicle the controller believes in (its landing feet are the flight phases': ControlTick)."""
        self.mass = float(model.mass)
        self.inertia = np.array(model.inertia, dtype=float)
        self._inertia: Mat3 = vec3.rows(self.inertia)
        self.max_thrust = float(len(model.rotor_positions) * model.max_rotor_thrust)
        self.gravity = GRAVITY
        self.arm_length = float(model.arm_length)
        self.moment_constant = float(model.moment_constant)
        self.max_tilt_tan = math.tan(config.max_tilt)
        self.attitude_filter = LP2Filter(config.k1, config.k2, config.filterRate)
        self.reset()

    def reset(self) -> None:
        """Forget integrals, filter states and the last command (e.g. before a new take-off)."""
        self.position_integral = np.zeros(3)
        self.attitude_integral = np.zeros(3)
        self.attitude_filter.reset()
        self.thrust = 0.0
        self.torque_body: Vec3 = vec3.ZERO
        self.desired_euler: Vec3 = vec3.ZERO
        self.tilt_demand = (0.0, 0.0)
        """The last (roll_d, pitch_d) [rad] of Eqs. (3.3)-(3.4) before the attitude filter (levelling starts
        from it)."""
        self.saturated = False
        self.torque_share = TORQUE_SHARE
        """The share of the rotors' roll and pitch authority :meth:`bound_torque` allows (set by the tick: at
        take-off ``takeoff_torque_share``, tilted on a foot when landing ``landing_torque_share``, else
        :data:`TORQUE_SHARE`)."""
        self.on_feet = False
        """The vehicle stands on the ground it takes off from (set by the tick): see :meth:`_learn_weight`."""
        self.pivoting = False
        """Before lift-off, a foot is still down while the centre has risen (pivoted onto its upwind feet in a
        wind; set by the tick): the weight is learnt there too when :attr:`LEARNS_ON_A_FOOT`."""
        self.level = False
        """Demand a level attitude (no horizontal acceleration): set by the tick while landed. The desired roll
        and pitch go to zero at most at ``level_rate`` (see :meth:`_levelling`), not at once."""

    def observe(self, state: RigidBodyState, kinematics: AttitudeKinematics, dt: float, grounded: bool,
                rotation: Mat3 | None = None) -> None:
        """Hook run first in each step for a disturbance estimator (``rotation``: the state's rotation as rows
        of floats); the hierarchical law has none."""

    # ---- the two computations PController overrides -------------------------------------------------------

    def virtual_acceleration(self, state: RigidBodyState, ref: Reference, e_p: Vector3 | Vec3,
                             e_v: Vector3 | Vec3, kinematics: AttitudeKinematics) -> Vec3:
        """Eq. (3.1): mu_d = -K_p [e_p; e_p_dot] (- K_pi int e_p) + p_ddot_d, world NED (3,) [m/s^2]."""
        c = self.config
        kp, kpd = c.kp, c.kpd
        ax, ay, az = vec3.floats(ref.acceleration)
        ex, ey = e_p[0], e_p[1]
        limit = c.max_approach_speed
        if limit > 0.0 and kpd > 0.0 and kp / kpd * math.hypot(ex, ey) > limit:
            # kp e + kpd e_v = kpd (e_v + (kp / kpd) e): the horizontal speed the position error asks is bounded
            scale = limit / (kp / kpd * math.hypot(ex, ey))
            ex, ey = ex * scale, ey * scale
        mu = (ax - kp * ex - kpd * e_v[0], ay - kp * ey - kpd * e_v[1], az - kp * e_p[2] - kpd * e_v[2])
        if c.kpi:
            mu = vec3.sub(mu, vec3.scale(c.kpi, vec3.floats(self.position_integral)))
        return mu

    def torque(self, state: RigidBodyState, kinematics: AttitudeKinematics, e_eta: Vector3 | Vec3,
               e_eta_dot: Vector3 | Vec3, eta_d_dot: Vector3 | Vec3, eta_d_ddot: Vector3 | Vec3) -> Vec3:
        """Eqs. (3.5)-(3.6): tau^b = I_b Q tau_tilde + Q^-T C eta_dot, body FRD (3,) [N m].

        With ``tau_tilde = eta_ddot_d - K_o [e_eta; e_eta_dot] (- K_oi int e_eta)`` the closed loop is
        ``e_eta_ddot + kod e_eta_dot + ko e_eta (+ koi int e_eta) = 0``; ``Q^-T C eta_dot`` evaluates to
        ``I_b Q_dot eta_dot + omega x I_b omega`` for the factorisation of :mod:`attitude`.
        """
        c = self.config
        ko, kod = c.ko, c.kod
        tau_tilde = tuple(a - ko * e - kod * ed for a, e, ed in zip(eta_d_ddot, e_eta, e_eta_dot, strict=True))
        if c.koi:
            tau_tilde = vec3.sub(tau_tilde, vec3.scale(c.koi, vec3.floats(self.attitude_integral)))
        omega = kinematics.w
        inertia = self._inertia
        inner = vec3.add(vec3.mul(kinematics.q_rows, tau_tilde), vec3.mul(kinematics.q_dot_rows, kinematics.rates))
        return vec3.add(vec3.mul(inertia, inner), vec3.cross(omega, vec3.mul(inertia, omega)))

    # ---- the shared pipeline ------------------------------------------------------------------------------

    def compute(self, state: RigidBodyState, ref: Reference, dt: float,
                grounded: bool = False) -> tuple[float, Vec3]:
        """One control step.

        Parameters
        ----------
        state : RigidBodyState (world NED, body FRD).
        ref : Reference (world NED).
        dt : time since the previous step [s] (> 0).
        grounded : the vehicle rests on the ground: integrals (and PController's estimator) are held, so
            nothing winds up against the ground's reaction before take-off.

        Returns
        -------
        (thrust u_T [N] in [0, max thrust], torque tau^b (3,) body FRD [N m]).
        """
        c = self.config
        e_p = vec3.sub(vec3.floats(state.position), vec3.floats(ref.position))
        e_v = vec3.sub(vec3.floats(state.velocity), vec3.floats(ref.velocity))
        rotation = vec3.rows(state.rotation)
        euler = euler_from_rows(rotation)
        kinematics = AttitudeKinematics(euler, vec3.floats(state.angular_velocity))
        self.observe(state, kinematics, dt, grounded, rotation)
        integrating = not grounded and c.kpi > 0.0
        if integrating:
            before = self.position_integral.tolist()
        if self.on_feet and not grounded:
            self._learn_weight(e_p[2], dt)  # with or without the integral (PController: its estimate learns)
        elif self.pivoting and self.LEARNS_ON_A_FOOT and not grounded:
            # Pivoted into the wind, the centre rises by the pivot, not by the thrust: a height error above the
            # reference says nothing about the weight, so only the one below it is learnt.
            self._learn_weight(max(e_p[2], 0.0), dt)
        elif integrating:
            self._integrate(self.position_integral, e_p, dt, c.integral_limit, c.kpi)
        mu = self.virtual_acceleration(state, ref, e_p, e_v, kinematics)
        if self.level:
            mu = (0.0, 0.0, mu[2])
        mu, clipped = self._bounded_acceleration(mu)
        if integrating and clipped:
            # Anti-windup by conditional integration: while the demand is beyond the tilt (or lift) bound the
            # error is not the integral's to remove; integrated on, it wound up in a 2 N wind and drove a limit
            # cycle of the bounded tilt (70 cm at max_tilt 0.6 with the triple pole at -4.5).
            self.position_integral[:] = before
        thrust, roll_d, pitch_d = self.thrust_and_attitude(mu, ref.yaw)
        if self.level:
            roll_d, pitch_d = self._levelling(roll_d, pitch_d, dt)
        self.tilt_demand = (roll_d, pitch_d)

        # The filtered demand is the inner loop's reference: consistent with the derivatives fed forward (a
        # step of the trajectory's acceleration steps the raw demand, which no torque could follow).
        rp_d, rp_d_dot, rp_d_ddot = self.attitude_filter.update_floats((roll_d, pitch_d), dt)
        desired = (rp_d[0], rp_d[1], ref.yaw)
        self.desired_euler = desired
        eta_d_dot = (rp_d_dot[0], rp_d_dot[1], ref.yaw_rate)
        eta_d_ddot = (rp_d_ddot[0], rp_d_ddot[1], ref.yaw_acceleration)
        # A large heading error would demand more yaw moment than the rotors give at this thrust (and teach
        # the estimator the shortfall): it is closed at the bounded rate of a bounded error.
        limit = c.max_yaw_error
        e_eta = (euler[0] - desired[0], euler[1] - desired[1],
                 vec3.clip(wrap_angle(euler[2] - desired[2]), -limit, limit))
        e_eta_dot = vec3.sub(kinematics.rates, eta_d_dot)
        if not grounded:
            self._integrate(self.attitude_integral, e_eta, dt, c.attitude_integral_limit, c.koi)
        torque = self.bound_torque(self.torque(state, kinematics, e_eta, e_eta_dot, eta_d_dot, eta_d_ddot),
                                   thrust, kinematics)
        self.saturated = thrust > self.max_thrust
        self.thrust = min(thrust, self.max_thrust)
        self.torque_body = torque
        return self.thrust, torque

    def _levelling(self, roll_d: float, pitch_d: float, dt: float) -> tuple[float, float]:
        """The level demand (roll_d, pitch_d) [rad] reached from the last desired attitude at ``level_rate``.

        Landed, friction holds the vehicle sideways: a tilt demand (into the wind) would only keep it on one
        foot, so it is taken away, but slowly: the vehicle pivots about the foot it touched with, and its body
        comes down onto the other feet at about ``level_rate`` x the feet's 0.17 m from the centre. Levelled at
        once (the attitude filter's 100 rad/s), a vehicle tilted 0.14 rad in a 1 N wind dropped the last 2 cm
        at 0.21 m/s.
        """
        step = self.config.level_rate * dt
        last_roll, last_pitch = self.tilt_demand
        return (last_roll + min(max(roll_d - last_roll, -step), step),
                last_pitch + min(max(pitch_d - last_pitch, -step), step))

    def _learn_weight(self, e_z: float, dt: float) -> None:
        """On its feet at take-off, the vertical integral learns the weight the model misses at ``takeoff_kpi``.

        The ground holds the vehicle still until the thrust carries its weight, so the integral may rise as fast
        as it likes without exciting anything: at lift-off it holds the missing weight, which at kpi took a
        position error (a model 30 % light: 5 cm at the take-off). Horizontally the feet's friction, not the
        wind, holds the vehicle: nothing to learn there before lift-off (the horizontal integral is held).
        """
        c = self.config
        rate = c.takeoff_kpi / c.kpi if c.takeoff_kpi > 0.0 and c.kpi > 0.0 else 1.0
        self._integrate(self.position_integral, (0.0, 0.0, rate * e_z), dt, c.integral_limit, c.kpi)

    @staticmethod
    def _integrate(integral: Vector3, error: Vec3, dt: float, limit: float, gain: float) -> None:
        """Anti-windup integral: clamp each component to +-limit; skip the work when the gain is zero."""
        if gain > 0.0:
            integral[:] = [vec3.clip(i + e * dt, -limit, limit) for i, e in zip(integral.tolist(), error, strict=True)]

    def bound_acceleration(self, mu: Vector3 | Vec3) -> Vec3:
        """Saturate mu (3,) so that u_T > 0 and the tilt stays within ``max_tilt``.

        The upward specific thrust ``g - mu_z`` is kept >= ``min_lift_acceleration`` and the horizontal part
        within ``tan(max_tilt)`` of it, so the argument of the asin of Eq. (3.3) is at most sin(max_tilt) < 1.
        """
        return self._bounded_acceleration(mu)[0]

    def _bounded_acceleration(self, mu: Vector3 | Vec3) -> tuple[Vec3, bool]:
        """:meth:`bound_acceleration`'s mu (3,) NED, and whether mu asked more (too little lift, or too much
        tilt)."""
        lift = self.gravity - mu[2]
        floor = self.config.min_lift_acceleration
        clipped = lift < floor
        if clipped:
            lift = floor
        horizontal = math.hypot(mu[0], mu[1])
        limit = self.max_tilt_tan * lift
        scale = 1.0
        if horizontal > limit:
            scale, clipped = limit / horizontal, True
        return (mu[0] * scale, mu[1] * scale, self.gravity - lift), clipped

    def bound_torque(self, torque: Vector3 | Vec3, thrust: float,
                     kinematics: AttitudeKinematics | None = None) -> Vec3:
        """Saturate tau^b (3,) FRD to what four rotors sharing ``thrust`` [N] can give around the hover point.

        Roll/pitch: one rotor pair at +-:attr:`torque_share` x the per-rotor share of the thrust, times the
        arm (at 1, one rotor of the pair stops and the other doubles); yaw: :data:`TORQUE_SHARE` x the drag
        moment of the thrust. Keeps the command inside the allocation's feasible set, so the wrench applied
        equals the wrench commanded (which the estimator assumes).

        With ``kinematics``, roll and pitch are bounded first in the Euler coordinates (``Q^T tau^b``): when
        tilted, a generalised roll torque needs a body yaw torque to leave the heading alone, and a clipped
        roll must not keep claiming the yaw moment for a roll it no longer gets (clipping tau^b alone turns an
        infeasible roll demand into a heading error).
        """
        thrust = min(thrust, self.max_thrust)
        roll_pitch = self.arm_length * thrust * self.torque_share / 2.0
        yaw = TORQUE_SHARE * self.moment_constant * thrust
        tx, ty, tz = vec3.floats(torque)
        if kinematics is not None and (abs(tx) > roll_pitch or abs(ty) > roll_pitch):
            gx, gy, gz = kinematics.body_to_generalised((tx, ty, tz))
            tx, ty, tz = kinematics.generalised_to_body((vec3.clip(gx, -roll_pitch, roll_pitch),
                                                         vec3.clip(gy, -roll_pitch, roll_pitch), gz))
        return (vec3.clip(tx, -roll_pitch, roll_pitch), vec3.clip(ty, -roll_pitch, roll_pitch),
                vec3.clip(tz, -yaw, yaw))

    def thrust_and_attitude(self, mu: Vector3 | Vec3, yaw_d: float) -> tuple[float, float, float]:
        """Eqs. (3.2)-(3.4): thrust [N], desired roll and pitch [rad] realising mu (3,) NED with heading yaw_d.

        Eq. (3.4) is written here for z down: ``theta_d = atan2(-(mu_x c_psi + mu_y s_psi), g - mu_z)`` (the
        report's arguments with both signs flipped, i.e. the same tangent on the branch with |theta_d| < pi/2:
        accelerating north with psi_d = 0 pitches the nose down, theta_d < 0).
        """
        mx, my, mz = float(mu[0]), float(mu[1]), float(mu[2])
        thrust = self.mass * math.sqrt(mx * mx + my * my + (mz - self.gravity) ** 2)
        cy, sy = math.cos(yaw_d), math.sin(yaw_d)
        roll_d = math.asin(self.mass * (my * cy - mx * sy) / thrust)
        pitch_d = math.atan2(-(mx * cy + my * sy), self.gravity - mz)
        return thrust, roll_d, pitch_d

    def hover_thrust(self) -> float:
        """Thrust [N] the controller believes holds the vehicle level at rest (used by the failsafe)."""
        return self.mass * (self.gravity + self.config.kpi * self.position_integral[2])
