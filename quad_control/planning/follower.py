"""Flying an escape polyline (section 2.2), 2D or 3D, at navVelocity with a pure-pursuit carrot, jerk-limited.

Both planners fly their escape paths here: APPlanner2D's polylines are (M, 2) (north, east), the height and
the yaw keeping their attractive forces (2.1); APPlanner3D's are (M, 3) NED, the carrot then leads in 3D and
only the yaw is attracted. Every step is :func:`quad_control.planning.kinematics.step` (|a| <= maxAcc,
|a_z| <= maxVerticalAcc, |j| <= maxJerk, |v| <= maxVel_p).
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


def follow_path(state: State, polyline: npt.ArrayLike, goal: tuple[float, float, float, float],  # noqa: C901
                final: bool, cfg: PlannerConfig, samples: Samples, budget: Budget) -> tuple[State, Segment]:
    """Follow an escape polyline at navVelocity, jerk-limited (kinematics.step), sampled every navSampleTime.

    The desired velocity points at a carrot ``lookahead`` ahead along the polyline (at least the travel in
    2 maxAcc / maxJerk, the velocity's response time, or the pursuit weaves). A velocity that turns by theta
    at |a| <= maxAcc swings wide of the corner by about v^2 sin(theta / 2) / maxAcc, plus
    v (maxAcc / maxJerk) sin(theta / 2) while the acceleration ramps, so the speed is brought down before each
    corner (braking at maxAcc / 2 after a ramp at maxJerk) to keep that within a quarter of navEta, the
    clearance the escape path was planned with. With ``final`` the polyline ends on the goal and the speed
    tapers to stop there; otherwise the path is left at its end at cruise speed.

    Parameters
    ----------
    state : tuple of 12 floats
        World NED state (x, y, z, yaw, vx, vy, vz, wz, ax, ay, az, aw).
    polyline : (M, 2) or (M, 3) array
        NED vertices [m], ``polyline[0]`` at the current position: (north, east) for a horizontal path (the
        height is attracted to the goal's, Eq. (2.1)), (north, east, down) for a 3D one.
    goal : tuple of 4 floats
        The segment's goal (x, y, z, yaw): its yaw is attracted by Eq. (2.1).
    final : bool
        The polyline's last vertex is the goal.

    Returns
    -------
    (state, outcome) : outcome :attr:`Segment.DONE`, or the budget's :class:`Segment`, or
    :attr:`Segment.LOST` when the end is not reached within the step allowance (ten times the nominal
    duration).
    """
    vertices = np.asarray(polyline, dtype=float)
    vertical = vertices.shape[1] == 3
    # A horizontal path is laid at the current height: its geometry is then the 2D one.
    z0 = float(state[2])
    pts: list[Point] = [(float(p[0]), float(p[1]), float(p[2]) if vertical else z0) for p in vertices]
    dt = cfg.nav_sample_time
    speed = min(cfg.navVelocity, cfg.maxVel_p) if cfg.maxVel_p > 0 else cfg.navVelocity
    swing = max(0.25 * cfg.navEta, 0.02)
    # The carrot's distance sets the gain of the cross-track correction (speed / lookahead); the velocity takes
    # about maxAcc / maxJerk to respond, so a carrot nearer than twice that travel would make it weave.
    lookahead = max(min(max(2.0 * speed * speed / cfg.maxAcc, 0.05), swing), 2.0 * speed * cfg.maxAcc / cfg.maxJerk)
    brake_acc = 0.5 * cfg.maxAcc
    brake_c = 0.5 * brake_acc * brake_acc / cfg.maxJerk
    brake_c2 = brake_c * brake_c
    # Leaving at cruise speed, the end is passed within half a step; stopping on the goal, within tolerance.
    tol = cfg.navErrTolerance if final else max(cfg.navErrTolerance, 0.5 * speed * dt)
    cum = [0.0]
    for k in range(len(pts) - 1):
        cum.append(cum[-1] + math.dist(pts[k], pts[k + 1]))
    # Squared corner speeds of the interior vertices (index = vertex).
    corner2 = [speed * speed] * len(pts)
    ramp = cfg.maxAcc / cfg.maxJerk
    for k in range(1, len(pts) - 1):
        d1, d2 = np.subtract(pts[k], pts[k - 1]), np.subtract(pts[k + 1], pts[k])
        cos_turn = float(np.dot(d1, d2) / max(np.linalg.norm(d1) * np.linalg.norm(d2), 1e-12))
        half_sin = math.sqrt(max(0.5 * (1.0 - min(max(cos_turn, -1.0), 1.0)), 1e-12))  # sin(theta / 2)
        # v^2 sin(theta / 2) / maxAcc + v ramp sin(theta / 2) <= swing, solved for v.
        a_q, b_q = half_sin / cfg.maxAcc, ramp * half_sin
        corner = (math.sqrt(b_q * b_q + 4.0 * a_q * swing) - b_q) / (2.0 * a_q)
        corner2[k] = min(speed * speed, corner * corner)
    # Braking at brake_acc after a ramp at maxJerk: v^2 / (2 b) + v b / (2 maxJerk) <= corner^2 / (2 b) + d, d
    # the distance to the corner: per segment s, the least over the corners ahead of
    # brake_c^2 + corner^2 + 2 b (cum[k] - cum[s + 1]), to which 2 b times the distance to the segment's end adds.
    ahead = [math.inf] * len(pts)
    for s in range(len(pts) - 2, -1, -1):
        ahead[s] = min([brake_c2 + corner2[k] + 2.0 * brake_acc * (cum[k] - cum[s + 1])
                        for k in range(s + 1, len(pts) - 1)], default=math.inf)
    steps_left = int(10.0 * (cum[-1] / speed + 2.0 * speed / cfg.maxAcc + 2.0) / dt) + 100
    seg, last = 0, len(pts) - 1
    gz, gyaw = goal[2], goal[3]
    extend = samples.values.extend
    state = tuple(float(v) for v in state)  # type: ignore[assignment]  # numpy scalars would be slower
    while steps_left > 0:
        steps_left -= 1
        budget.steps += 1
        if budget.steps % 1024 == 0:
            reason = budget.exhausted()
            if reason:
                return state, reason
        here = (state[0], state[1], state[2] if vertical else z0)
        d_end = math.dist(pts[-1], here)
        if d_end <= tol and (not final or math.sqrt(state[4] ** 2 + state[5] ** 2 + (state[6] ** 2 if vertical
                                                                                      else 0.0)) <= cfg.maxAcc * dt):
            return state, Segment.DONE
        # Advance along the polyline while the UAV is past the current segment's end.
        while seg < last - 1:
            a, b = pts[seg], pts[seg + 1]
            sx, sy, sz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
            if (here[0] - a[0]) * sx + (here[1] - a[1]) * sy + (here[2] - a[2]) * sz < sx * sx + sy * sy + sz * sz:
                break
            seg += 1
        carrot = _carrot(pts, seg, here, lookahead)
        dx, dy, dz = carrot[0] - here[0], carrot[1] - here[1], carrot[2] - here[2]
        dn = math.sqrt(dx * dx + dy * dy + dz * dz)
        to_next = math.dist(here, pts[seg + 1])
        v = speed
        if ahead[seg] < math.inf:
            v = min(v, math.sqrt(ahead[seg] + 2.0 * brake_acc * to_next) - brake_c)
        if final:
            remaining = to_next + cum[last] - cum[seg + 1]
            v = min(v, math.sqrt(brake_c2 + 2.0 * brake_acc * remaining) - brake_c, 2.0 * remaining)
        vx, vy, vz = (v * dx / dn, v * dy / dn, v * dz / dn) if dn > 1e-12 else (0.0, 0.0, 0.0)
        if not vertical:
            ez = gz - state[2]
            vz = cfg.ka * ez if abs(ez) <= 1.0 else math.copysign(cfg.ka, ez)
        # maxVel_p bounds the speed's norm (3D): the cruise and the climb share it. The step keeps the velocity
        # within that ball as it moves towards this desired one.
        speed2 = vx * vx + vy * vy + vz * vz
        if cfg.maxVel_p > 0 and speed2 > cfg.maxVel_p * cfg.maxVel_p:
            c = cfg.maxVel_p / math.sqrt(speed2)
            vx, vy, vz = vx * c, vy * c, vz * c
        wdes = yaw_force(wrap_angle(gyaw - state[3]), cfg.ka, cfg.maxVel_o)
        state = step(state, (vx, vy, vz), wdes, dt, cfg)
        extend((dt,) + state)
    return state, Segment.LOST


def _carrot(pts: list[Point], seg: int, here: Point, lookahead: float) -> Point:
    """The point ``lookahead`` along the polyline beyond the projection of ``here`` on segment ``seg``."""
    ax, ay, az = pts[seg]
    bx, by, bz = pts[seg + 1]
    sx, sy, sz = bx - ax, by - ay, bz - az
    ll = sx * sx + sy * sy + sz * sz
    t = 0.0 if ll == 0 else min(max(((here[0] - ax) * sx + (here[1] - ay) * sy + (here[2] - az) * sz) / ll, 0.0), 1.0)
    px, py, pz = ax + t * sx, ay + t * sy, az + t * sz
    left = lookahead
    while True:  # bounded: seg grows to the last segment
        bx, by, bz = pts[seg + 1]
        d = math.sqrt((bx - px) ** 2 + (by - py) ** 2 + (bz - pz) ** 2)
        if d >= left or seg + 1 == len(pts) - 1:
            if d <= left:
                return bx, by, bz
            f = left / d
            return px + (bx - px) * f, py + (by - py) * f, pz + (bz - pz) * f
        left -= d
        px, py, pz = bx, by, bz
        seg += 1
