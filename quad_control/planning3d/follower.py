"""Flying a 3D escape polyline (section 2.2) at navVelocity with a pure-pursuit carrot, acceleration-limited.

The 3D form of :func:`quad_control.planning.follower.follow_path`: the desired velocity points at a carrot
``lookahead`` ahead along the polyline in 3D, the speed is brought down before each corner (braking at
maxAcc / 2) so that the swing wide of it stays within a quarter of navEta, and, with ``final``, it tapers to
stop on the goal. maxVel_p bounds the speed's norm; each step is :func:`quad_control.planning.kinematics.step`
(|a| <= maxAcc, |a_z| <= maxVerticalAcc).
"""
from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from quad_control.frames import wrap_angle
from quad_control.planning.config import PlannerConfig
from quad_control.planning.kinematics import Budget, Samples, State, step, yaw_force
from quad_control.planning.outcome import Segment

Point = tuple[float, float, float]


def follow_path3d(state: State, polyline: npt.ArrayLike, goal: tuple[float, float, float, float], final: bool,
                  cfg: PlannerConfig, samples: Samples, budget: Budget) -> tuple[State, Segment]:
    """Follow a 3D escape polyline at navVelocity, sampled every navSampleTime.

    Parameters
    ----------
    state : tuple of 8 floats
        World NED state (x, y, z, yaw, vx, vy, vz, wz).
    polyline : (M, 3) array
        NED vertices [m], ``polyline[0]`` at the current position.
    goal : tuple of 4 floats
        The segment's goal (x, y, z, yaw): its yaw is attracted by Eq. (2.1).
    final : bool
        The polyline's last vertex is the goal.

    Returns
    -------
    (state, outcome) : :attr:`Segment.DONE`, the budget's :class:`Segment`, or :attr:`Segment.LOST` when the
    end is not reached within the step allowance (ten times the nominal duration).
    """
    pts: list[Point] = [(float(p[0]), float(p[1]), float(p[2])) for p in np.asarray(polyline, dtype=float)]
    dt = cfg.nav_sample_time
    speed = min(cfg.navVelocity, cfg.maxVel_p) if cfg.maxVel_p > 0 else cfg.navVelocity
    swing = max(0.25 * cfg.navEta, 0.02)
    lookahead = min(max(2.0 * speed * speed / cfg.maxAcc, 0.05), swing)
    brake_acc = 0.5 * cfg.maxAcc
    tol = cfg.navErrTolerance if final else max(cfg.navErrTolerance, 0.5 * speed * dt)
    cum = [0.0]
    for k in range(len(pts) - 1):
        cum.append(cum[-1] + math.dist(pts[k], pts[k + 1]))
    corner2 = [speed * speed] * len(pts)
    for k in range(1, len(pts) - 1):
        d1, d2 = np.subtract(pts[k], pts[k - 1]), np.subtract(pts[k + 1], pts[k])
        cos_turn = float(np.dot(d1, d2) / max(np.linalg.norm(d1) * np.linalg.norm(d2), 1e-12))
        half_sin = math.sqrt(max(0.5 * (1.0 - min(max(cos_turn, -1.0), 1.0)), 1e-12))
        corner2[k] = min(speed * speed, cfg.maxAcc * swing / half_sin)
    steps_left = int(10.0 * (cum[-1] / speed + 2.0 * speed / cfg.maxAcc + 2.0) / dt) + 100
    seg, last = 0, len(pts) - 1
    gyaw = goal[3]
    extend = samples.values.extend
    state = tuple(float(v) for v in state)  # type: ignore[assignment]
    while steps_left > 0:
        steps_left -= 1
        budget.steps += 1
        if budget.steps % 1024 == 0:
            reason = budget.exhausted()
            if reason:
                return state, reason
        here = (state[0], state[1], state[2])
        speed_now = math.sqrt(state[4] ** 2 + state[5] ** 2 + state[6] ** 2)
        if math.dist(pts[-1], here) <= tol and (not final or speed_now <= cfg.maxAcc * dt):
            return state, Segment.DONE
        while seg < last - 1:
            a, b = pts[seg], pts[seg + 1]
            s = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
            if sum((here[m] - a[m]) * s[m] for m in range(3)) < sum(v * v for v in s):
                break
            seg += 1
        carrot = _carrot(pts, seg, here, lookahead)
        dx, dy, dz = carrot[0] - here[0], carrot[1] - here[1], carrot[2] - here[2]
        dn = math.sqrt(dx * dx + dy * dy + dz * dz)
        to_next = math.dist(here, pts[seg + 1])
        v2 = speed * speed
        for k in range(seg + 1, last):
            v2 = min(v2, corner2[k] + 2.0 * brake_acc * (to_next + cum[k] - cum[seg + 1]))
        v = math.sqrt(v2)
        if final:
            remaining = to_next + cum[last] - cum[seg + 1]
            v = min(v, math.sqrt(2.0 * brake_acc * remaining), 2.0 * remaining)
        vdes = (v * dx / dn, v * dy / dn, v * dz / dn) if dn > 1e-12 else (0.0, 0.0, 0.0)
        wdes = yaw_force(wrap_angle(gyaw - state[3]), cfg.ka, cfg.maxVel_o)
        state = step(state, vdes, wdes, dt, cfg)
        extend((dt,) + state)
    return state, Segment.LOST


def _carrot(pts: list[Point], seg: int, here: Point, lookahead: float) -> Point:
    """The point ``lookahead`` along the polyline beyond the projection of ``here`` on segment ``seg``."""
    a, b = np.array(pts[seg]), np.array(pts[seg + 1])
    s = b - a
    ll = float(s @ s)
    t = 0.0 if ll == 0 else min(max(float((np.array(here) - a) @ s) / ll, 0.0), 1.0)
    p = a + t * s
    left = lookahead
    while True:  # bounded: seg grows to the last segment
        b = np.array(pts[seg + 1])
        d = float(np.linalg.norm(b - p))
        if d >= left or seg + 1 == len(pts) - 1:
            if d <= left:
                return float(b[0]), float(b[1]), float(b[2])
            q = p + (b - p) * left / d
            return float(q[0]), float(q[1]), float(q[2])
        left -= d
        p = b
        seg += 1
