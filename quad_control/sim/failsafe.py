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
        self._inertia = tuple(tuple(row) for row in self.inertia.tolist())
        self.descent_speed, self.touchdown_speed = float(descent_speed), float(touchdown_speed)
        self.max_tilt, self.max_vertical_acc = float(max_tilt), float(max_vertical_acc)
        self.k_v, self.k_h, self.k_p = float(k_v), float(k_h), float(k_p)
        self.k_r, self.k_w = float(k_r), float(k_w)
        self.landed = False
        # (2,) world NED position held [m], where the first command was asked.
        self._anchor: tuple[float, float] | None = None

    def command(self, state: RigidBodyState, touching: bool) -> tuple[float, tuple[float, float, float]]:
        """The command for ``state`` (world NED, body FRD) when the UAV touches a body (``touching``) or not.

        Plain floats rather than numpy: on 3-vectors numpy's per-call overhead would make this law cost more
        than the physics step it commands.
        """
        if self.landed:
            return MOTORS_OFF
        vx, vy, vz = (float(v) for v in state.velocity)
        if touching and abs(vz) < self.touchdown_speed:
            self.landed = True
            return MOTORS_OFF
        px, py = float(state.position[0]), float(state.position[1])
        if self._anchor is None:
            self._anchor = (px, py)
        a_z = min(max(self.k_v * (self.descent_speed - vz), -self.max_vertical_acc), self.max_vertical_acc)
        ax = -self.k_p * (px - self._anchor[0]) - self.k_h * vx
        ay = -self.k_p * (py - self._anchor[1]) - self.k_h * vy
        reach = (GRAVITY - a_z) * math.tan(self.max_tilt)
        norm = math.hypot(ax, ay)
        if norm > reach:
            ax, ay = ax * reach / norm, ay * reach / norm
        m = self.mass
        fx, fy, fz = -m * ax, -m * ay, m * (GRAVITY - a_z)  # = u R e_3
        r = np.asarray(state.rotation, dtype=float).tolist()
        thrust = max(fx * r[0][2] + fy * r[1][2] + fz * r[2][2], 0.0)
        f = math.sqrt(fx * fx + fy * fy + fz * fz)
        b3 = (fx / f, fy / f, fz / f)
        b2 = _cross(b3, (r[0][0], r[1][0], 0.0))  # the body x axis, projected level: the heading held
        n2 = math.sqrt(b2[0] * b2[0] + b2[1] * b2[1] + b2[2] * b2[2])
        b2 = (b2[0] / n2, b2[1] / n2, b2[2] / n2)
        b1 = _cross(b2, b3)
        # e_R = vee(R_d^T R - R^T R_d) / 2 with R_d = [b1 b2 b3]: (R_d^T R)_ij = b_i . r_j (r_j: column j of R).
        col = [(r[0][j], r[1][j], r[2][j]) for j in range(3)]
        d = [[_dot(b, c) for c in col] for b in (b1, b2, b3)]
        e_r = (0.5 * (d[2][1] - d[1][2]), 0.5 * (d[0][2] - d[2][0]), 0.5 * (d[1][0] - d[0][1]))
        w = tuple(float(v) for v in state.angular_velocity)
        j = self._inertia
        jw = tuple(_dot(row, w) for row in j)
        acc = tuple(-self.k_r * e - self.k_w * wi for e, wi in zip(e_r, w, strict=True))
        gyro = _cross(w, jw)
        torque = tuple(_dot(row, acc) + g for row, g in zip(j, gyro, strict=True))
        return thrust, torque


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
