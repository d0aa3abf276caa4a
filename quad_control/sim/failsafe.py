"""The simulator's own failsafe when its controller is lost: a near-level, slow descent, then motors off.

As PX4's land failsafe: the attitude is held (nearly) level by a simple law of the simulator's own, the thrust
is just below hover so that the UAV sinks at ``descent_speed``, and the motors stop at touchdown (contact with
any body while the vertical speed is below ``touchdown_speed``); a UAV already resting on the ground gets its
motors off at once. The law knows the true state and the true vehicle (it is part of the simulated world, not
of the controller under test):

- vertical: a_z = k_v (descent_speed - v_z), world NED (down positive), within +-``max_vertical_acc``;
- horizontal: a_xy = -k_p (p_xy - p0_xy) - k_h v_xy around the position p0 where the failsafe began, the tilt
  it needs capped at ``max_tilt`` (0.2 rad holds against table 1.1's 1 N wind, 0.14 rad; a level UAV would
  drift at 1.4 m/s^2 into the walls);
- attitude: the thrust direction of ``m (g e_3 - a)`` with the current heading, tracked by the geometric law
  tau = J (-k_R e_R - k_w omega) + omega x J omega (e_R = vee(R_d^T R - R^T R_d) / 2; Lee et al. 2010).
"""
from __future__ import annotations

import math

import numpy as np

from quad_control.state import RigidBodyState
from quad_control.vehicle import GRAVITY

MOTORS_OFF = (0.0, (0.0, 0.0, 0.0))


class FailsafeDescent:
    """The failsafe command ``(u_T [N], tau^b (3,) body FRD [N m])`` for the current state.

    Parameters
    ----------
    mass : true mass [kg]; inertia : (3, 3) true inertia, body FRD [kg m^2].
    descent_speed : vertical speed of the descent [m/s] (> 0).
    touchdown_speed : a contact with a vertical speed below this [m/s] is a touchdown.
    max_tilt : largest tilt from level [rad]; max_vertical_acc : [m/s^2].
    k_v, k_h : vertical and horizontal speed gains [1/s]; k_p : horizontal position gain [1/s^2];
    k_r, k_w : attitude gains [1/s^2], [1/s].

    Attributes
    ----------
    landed : True once the motors are off for good.
    """

    def __init__(self, mass: float, inertia: np.ndarray, descent_speed: float = 0.3, touchdown_speed: float = 0.1,
                 max_tilt: float = 0.2, max_vertical_acc: float = 2.0, k_v: float = 2.0, k_h: float = 4.0,
                 k_p: float = 4.0, k_r: float = 64.0, k_w: float = 12.8):
        if not (math.isfinite(descent_speed) and 0 < descent_speed <= 2.0):
            raise ValueError(f'failsafe descent speed must be in (0, 2] m/s, got {descent_speed!r}')
        self.mass = float(mass)
        self.inertia = np.asarray(inertia, dtype=float)
        self.descent_speed, self.touchdown_speed = float(descent_speed), float(touchdown_speed)
        self.max_tilt, self.max_vertical_acc = float(max_tilt), float(max_vertical_acc)
        self.k_v, self.k_h, self.k_p = float(k_v), float(k_h), float(k_p)
        self.k_r, self.k_w = float(k_r), float(k_w)
        self.landed = False
        self._anchor = None  # (2,) world NED position held [m], where the first command was asked

    def command(self, state: RigidBodyState, touching: bool) -> tuple[float, tuple[float, float, float]]:
        """The command for ``state`` (world NED, body FRD) when the UAV touches a body (``touching``) or not."""
        if self.landed:
            return MOTORS_OFF
        velocity = np.asarray(state.velocity, dtype=float)
        if touching and abs(velocity[2]) < self.touchdown_speed:
            self.landed = True
            return MOTORS_OFF
        a_z = float(np.clip(self.k_v * (self.descent_speed - velocity[2]), -self.max_vertical_acc,
                            self.max_vertical_acc))
        position = np.asarray(state.position, dtype=float)
        if self._anchor is None:
            self._anchor = position[:2].copy()
        a_xy = -self.k_p * (position[:2] - self._anchor) - self.k_h * velocity[:2]
        reach = (GRAVITY - a_z) * math.tan(self.max_tilt)
        norm = float(np.hypot(*a_xy))
        if norm > reach:
            a_xy *= reach / norm
        force = self.mass * np.array([-a_xy[0], -a_xy[1], GRAVITY - a_z])  # = u R e_3
        rotation = np.asarray(state.rotation, dtype=float)
        thrust = max(float(force @ rotation[:, 2]), 0.0)
        b3 = force / np.linalg.norm(force)
        heading = np.array([rotation[0, 0], rotation[1, 0], 0.0])  # the body x axis, projected level
        b2 = np.cross(b3, heading)
        b2 /= np.linalg.norm(b2)
        desired = np.column_stack((np.cross(b2, b3), b2, b3))
        skew = desired.T @ rotation - rotation.T @ desired
        e_r = 0.5 * np.array([skew[2, 1], skew[0, 2], skew[1, 0]])
        omega = np.asarray(state.angular_velocity, dtype=float)
        j = self.inertia
        torque = j @ (-self.k_r * e_r - self.k_w * omega) + np.cross(omega, j @ omega)
        return thrust, (float(torque[0]), float(torque[1]), float(torque[2]))
