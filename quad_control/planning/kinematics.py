"""Sampled, jerk-limited kinematics shared by the planner's loops: samples, bounds, one step, braking.

The report integrates q_dot = f_t(q) with Euler steps of the variable sample time of section 2.1. Here a force
(or any desired velocity) is followed by a velocity whose acceleration has norm at most ``maxAcc`` (and |a_z| <=
maxVerticalAcc) and whose jerk has norm at most ``maxJerk``: the acceleration is piecewise linear in time (a
constant jerk over each sample interval), so that the controller's reference has no acceleration step. Over an
interval of length T from (q_k, v_k, a_k) to the new acceleration a_{k+1}::

    v_{k+1} = v_k + T (a_k + a_{k+1}) / 2
    q_{k+1} = q_k + T v_k + T^2 (2 a_k + a_{k+1}) / 6

which is the exact motion under the constant jerk j_k = (a_{k+1} - a_k) / T, so positions, velocities and
accelerations of the samples agree exactly. Far from the bounds the velocity reaches the desired one within a
few steps, as the report's Euler step does at once.

The new acceleration is chosen on the braking curve towards the desired velocity (:func:`track`): the largest
acceleration from which ramping down at maxJerk still ends on the desired velocity, so the velocity reaches it
without overshoot (and with a vanishing acceleration), then stepped towards from a_k by at most maxJerk T.
The yaw channel does the same with maxAcc and maxJerk read in rad/s^2 and rad/s^3.

States are (x, y, z, yaw, vx, vy, vz, wz, ax, ay, az, aw): world NED [m], yaw [rad] unwrapped inside a segment,
their rates [m/s, rad/s] and accelerations [m/s^2, rad/s^2].
"""
from __future__ import annotations

import math
import time
from array import array
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from quad_control.frames import wrap_angle
from quad_control.planning.arrays import FloatArray
from quad_control.planning.outcome import Segment

if TYPE_CHECKING:
    from quad_control.planning.config import PlannerConfig

COLUMNS = ('dt', 'x', 'y', 'z', 'yaw', 'vx', 'vy', 'vz', 'wz', 'ax', 'ay', 'az', 'aw')

State = tuple[float, float, float, float, float, float, float, float, float, float, float, float]
"""(x, y, z, yaw, vx, vy, vz, wz, ax, ay, az, aw): world NED [m], yaw [rad], their rates [m/s, rad/s] and
accelerations [m/s^2, rad/s^2]."""

SNAP = 1e-12
"""Velocity error [m/s, rad/s] under which a velocity at (near) zero acceleration is set to the desired one
exactly: the braking curve converges to it geometrically, and a segment ends at rest only at exactly zero."""


def at_rest(x: float, y: float, z: float, yaw: float) -> State:
    """The state at rest (zero rates and accelerations) at a pose (world NED [m], yaw [rad])."""
    return (float(x), float(y), float(z), float(yaw), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


class Samples:
    """Growing trajectory samples, interleaved in one ``array('d')`` (one ``extend`` per step is the cheapest
    way to grow them): per sample dt, NED position (x, y, z), yaw, velocity (vx, vy, vz), yaw rate,
    acceleration (ax, ay, az), yaw acceleration."""

    def __init__(self) -> None:
        self.values = array('d')

    def __len__(self) -> int:
        return len(self.values) // len(COLUMNS)

    def add(self, dt: float, state: Sequence[float]) -> None:
        """Append one sample: ``state`` = (x, y, z, yaw, vx, vy, vz, wz, ax, ay, az, aw)."""
        if len(state) != len(COLUMNS) - 1:
            raise ValueError(f'a sample state has {len(COLUMNS) - 1} values, got {len(state)}')
        self.values.append(dt)
        self.values.extend(state)

    def column(self, name: str, first: int = 0) -> FloatArray:
        """(N - first,) copy of one column from sample ``first`` on (without copying the others)."""
        width = len(COLUMNS)
        return np.array(self.values[first * width + COLUMNS.index(name)::width], dtype=float)

    def as_arrays(self) -> dict[str, FloatArray]:
        """Dict of (N,) numpy arrays, one per column, over a copy of the samples.

        A copy, not a view: a numpy view exports the ``array('d')``'s buffer, which then cannot grow while the
        view lives anywhere (``BufferError: cannot resize an array that is exporting buffers`` at the next
        sample, in flight 2 of the robustness campaign on a Dask worker). The copy costs about 1 ms for the
        mission's 22,000 samples, made once per plan (:meth:`column` copies one column).
        """
        table = np.array(self.values, dtype=float).reshape(-1, len(COLUMNS))
        return {name: table[:, k] for k, name in enumerate(COLUMNS)}


class Budget:
    """Bounds of one request: integration steps and wall time (``clock`` injected for tests)."""

    def __init__(self, max_steps: int, max_time: float, clock: Callable[[], float] = time.perf_counter) -> None:
        self.max_steps = int(max_steps)
        self.clock = clock
        self.deadline = clock() + max_time
        self.steps = 0

    def exhausted(self) -> Segment | None:
        """None while within bounds, else :attr:`Segment.STEP_BOUND` or :attr:`Segment.TIME_BOUND`."""
        if self.steps >= self.max_steps:
            return Segment.STEP_BOUND
        if self.clock() > self.deadline:
            return Segment.TIME_BOUND
        return None


def braking_acceleration(r: float, dt: float, jerk: float) -> float:
    """Largest acceleration m >= 0 from which ramping down to 0 in steps of ``dt`` at ``jerk`` adds ``r``.

    ``r`` [m/s] is the velocity error left after this step's share of the current acceleration, a_k dt / 2;
    the step to m adds m dt / 2 and the ramp m, m - jerk dt, ..., 0 (the last step shorter) adds
    jerk dt^2 (n^2 + 2 n f + f) / 2 where m = (n + f) jerk dt, n integer, 0 <= f < 1. Solving for m: n is the
    largest integer with n (n + 1) <= 2 r / (jerk dt^2) and f = (2 r / (jerk dt^2) - n (n + 1)) / (2 (n + 1)).
    Followed step after step at this dt, the acceleration goes down by exactly jerk dt per step and the
    velocity lands on the desired one with zero acceleration. Under one jerk step (r <= jerk dt^2) this is the
    dead-beat r / dt: the velocity is reached in two steps.
    """
    q = r / (jerk * dt * dt)
    if q <= 1.0:
        return r / dt
    n = math.floor(0.5 * (math.sqrt(1.0 + 8.0 * q) - 1.0))
    return (n + (2.0 * q - n * (n + 1)) / (2.0 * (n + 1))) * jerk * dt


def track(v: Sequence[float], a: Sequence[float], vdes: Sequence[float], dt: float, amax: float, azmax: float,
          jerk: float, cap: float = 0.0) -> tuple[float, float, float]:
    """The next acceleration (3,) [m/s^2] of the jerk-limited velocity tracker (linear channel).

    The target acceleration points along the velocity error left after this step's share of a_k, with the
    magnitude of :func:`braking_acceleration`; the acceleration moves towards it by at most jerk dt.

    With a speed cap the target is also shaped so that the speed can keep it (:func:`_toward_cap`;
    :func:`speed_guard` then keeps the last bit exactly): turning a velocity of norm s at a transverse
    acceleration A needs a radial jerk A^2 / s just to hold the speed, so the outward component is bounded
    by a braking curve towards the cap with the jerk that turning leaves, and the transverse component, at
    every speed, by sqrt(jerk s / 4). Without a cap, |a| <= amax and |a_z| <= azmax by scaling the target.

    Parameters
    ----------
    v, a, vdes : (3,) velocity, acceleration and desired velocity now (world NED [m/s, m/s^2]).
    dt : sample time [s] of the step.
    amax, azmax, jerk : bounds on |a|, |a_z| and |j| (norms) [m/s^2, m/s^2, m/s^3].
    cap : speed cap [m/s] (0 = none); ``vdes`` is within it.

    Returns
    -------
    (ax, ay, az) at the end of the step: |a| <= amax, |a_z| <= azmax, |a - a_k| <= jerk dt.
    """
    ax, ay, az = a[0], a[1], a[2]
    vx, vy, vz = v[0], v[1], v[2]
    rx = vdes[0] - vx - 0.5 * dt * ax
    ry = vdes[1] - vy - 0.5 * dt * ay
    rz = vdes[2] - vz - 0.5 * dt * az
    r2 = rx * rx + ry * ry + rz * rz
    jdt2 = jerk * dt * dt
    if r2 <= jdt2 * jdt2:  # within one jerk step: the dead-beat r / dt of braking_acceleration
        tx, ty, tz = rx / dt, ry / dt, rz / dt
    else:
        r = math.sqrt(r2)
        s = braking_acceleration(r, dt, jerk) / r
        tx, ty, tz = rx * s, ry * s, rz * s
    jdt = jerk * dt
    if cap > 0.0:
        speed = math.sqrt(vx * vx + vy * vy + vz * vz)
        if speed > 0.0:
            return _toward_cap(v, a, (tx, ty, tz), speed, dt, amax, azmax, jerk, cap)
    return _plain_step(ax, ay, az, tx, ty, tz, amax, azmax, jdt)


def _bounded(nx: float, ny: float, nz: float, amax: float, azmax: float) -> tuple[float, float, float]:
    """The acceleration (nx, ny, nz) scaled onto |a| <= amax, then its vertical part clipped to |a_z| <= azmax."""
    n = math.sqrt(nx * nx + ny * ny + nz * nz)
    if n > amax:
        nx, ny, nz = nx * amax / n, ny * amax / n, nz * amax / n
    if nz > azmax or nz < -azmax:
        nz = math.copysign(azmax, nz)
    return nx, ny, nz


def _plain_step(ax: float, ay: float, az: float, tx: float, ty: float, tz: float, amax: float, azmax: float,
                jdt: float) -> tuple[float, float, float]:
    """The acceleration one step from (ax, ay, az) straight towards the target (tx, ty, tz), the target first
    projected on |t| <= amax and |t_z| <= azmax, the change at most ``jdt`` (the jerk bound times dt)."""
    t2 = tx * tx + ty * ty + tz * tz
    if t2 > amax * amax:
        s = amax / math.sqrt(t2)
        tx, ty, tz = tx * s, ty * s, tz * s
    if tz > azmax or tz < -azmax:
        s = azmax / abs(tz)
        tx, ty, tz = tx * s, ty * s, tz * s
    dx, dy, dz = tx - ax, ty - ay, tz - az
    d = math.sqrt(dx * dx + dy * dy + dz * dz)
    if d > jdt:
        s = jdt / d
        dx, dy, dz = dx * s, dy * s, dz * s
    return ax + dx, ay + dy, az + dz


def _toward_cap(v: Sequence[float], a: Sequence[float], t: Sequence[float], speed: float, dt: float, amax: float,
                azmax: float, jerk: float, cap: float) -> tuple[float, float, float]:
    """The tracker's step with the target ``t`` shaped for the speed cap (see :func:`track`).

    Along u = v / |v| the target is at most the braking acceleration towards the cap, with the jerk left
    after the growth of the radial acceleration as v turns (|a_perp|^2 / |v| per second), and across u at
    most sqrt(jerk |v| / 4) (so that turning takes at most a quarter of the jerk): the speed obeys
    s'' = j_r + |a_perp|^2 / s, so a transverse acceleration beyond sqrt(jerk s) makes the speed grow whatever
    the jerk does, and it must be kept small before the speed nears the cap, not once it is there (a velocity
    whipped round at low speed by a hand-over or a repulsion would otherwise overshoot the cap). When the
    acceleration and the target are inside that set (one braking step from its edge) the step is the plain
    one; otherwise the step gives the radial change priority over the transverse one. The result is
    projected on |a| <= amax and |a_z| <= azmax, which keeps the step within jerk dt.
    """
    ax, ay, az = a[0], a[1], a[2]
    tx, ty, tz = t[0], t[1], t[2]
    ux, uy, uz = v[0] / speed, v[1] / speed, v[2] / speed
    t_r = tx * ux + ty * uy + tz * uz
    a_r = ax * ux + ay * uy + az * uz
    gap = cap - speed - 0.5 * dt * a_r
    across_a2 = ax * ax + ay * ay + az * az - a_r * a_r
    brake_jerk = max(0.5 * jerk - across_a2 / speed, 0.05 * jerk)
    allowed = braking_acceleration(gap, dt, brake_jerk) if gap > 0.0 else gap / dt
    jdt = jerk * dt
    turn2 = 0.25 * jerk * speed
    margin = allowed - brake_jerk * dt
    t2 = tx * tx + ty * ty + tz * tz
    inside = ((t_r <= margin and a_r <= margin) or (t_r <= 0.0 and a_r <= 0.0)
              or (0.0 < gap <= brake_jerk * dt * dt and t_r <= allowed and a_r <= allowed))
    if inside and across_a2 <= turn2 and t2 - t_r * t_r <= turn2:
        # Both the acceleration and the target inside the shaped set: one braking step from its edge, or
        # neither pushing the speed up, or (cruising at the cap) both within the dead-beat acceleration gap / dt,
        # which carries the speed at most half-way to the cap. The plain step (straight towards the target)
        # stays inside; speed_guard takes the second-order rest (the transverse part) exactly.
        return _plain_step(ax, ay, az, tx, ty, tz, amax, azmax, jdt)
    if t_r > allowed:
        t_r = allowed
    # Transverse parts of the target and of the acceleration, the target's within sqrt(jerk |v| / 4).
    px, py, pz = tx - (tx * ux + ty * uy + tz * uz) * ux, ty - (tx * ux + ty * uy + tz * uz) * uy, \
        tz - (tx * ux + ty * uy + tz * uz) * uz
    across2 = px * px + py * py + pz * pz
    if across2 > turn2:
        s = math.sqrt(turn2 / across2)
        px, py, pz = px * s, py * s, pz * s
    d_r, qx, qy, qz = _split_step(t_r - a_r, (px - (ax - a_r * ux), py - (ay - a_r * uy), pz - (az - a_r * uz)),
                                  jdt, a_r < 0.0 and across_a2 > turn2)
    nx, ny, nz = ax + d_r * ux + qx, ay + d_r * uy + qy, az + d_r * uz + qz
    return _bounded(nx, ny, nz, amax, azmax)


def _split_step(d_r: float, q: Sequence[float], jdt: float,
                transverse_first: bool) -> tuple[float, float, float, float]:
    """The acceleration step (radial d_r, transverse q (3,)) within |step| <= jdt, one part before the other.

    Radial first, unless ``transverse_first``: slowing down with too much transverse acceleration, shrinking
    it comes first (the speed is not growing; it would, once the velocity has turned into the acceleration).
    """
    qx, qy, qz = q[0], q[1], q[2]
    qn = math.sqrt(qx * qx + qy * qy + qz * qz)
    if transverse_first:
        if qn > jdt:
            s = jdt / qn
            qx, qy, qz, qn = qx * s, qy * s, qz * s, jdt
        room = math.sqrt(max(jdt * jdt - qn * qn, 0.0))
        return min(max(d_r, -room), room), qx, qy, qz
    d_r = min(max(d_r, -jdt), jdt)
    room = math.sqrt(max(jdt * jdt - d_r * d_r, 0.0))
    if qn > room:
        s = room / qn
        qx, qy, qz = qx * s, qy * s, qz * s
    return d_r, qx, qy, qz


def speed_guard(v: Sequence[float], a: Sequence[float], new: Sequence[float], dt: float, cap: float,
                amax: float, azmax: float, jerk: float) -> tuple[float, float, float]:
    """The next acceleration, changed as little as needed to keep the next speed within ``cap`` [m/s].

    The tracker heads for a desired velocity inside the ball |v| <= cap, but a changing desired velocity
    (turning, a sample time that changes) can carry the velocity a little past it. The next velocity is
    v + dt a + dt d / 2 for the acceleration step d = new - a: the step -jerk dt along w = v + dt a lowers the
    next speed most, and the step taken is the nearest to the tracker's one on the segment between the two
    that keeps |v_{k+1}| <= cap. The result is then projected on |a| <= amax and |a_z| <= azmax (projections on
    convex sets holding a: the step stays within jerk dt). Returns ``new`` when it already keeps the bound.
    """
    wx, wy, wz = v[0] + dt * a[0], v[1] + dt * a[1], v[2] + dt * a[2]
    dx, dy, dz = new[0] - a[0], new[1] - a[1], new[2] - a[2]
    h = 0.5 * dt
    px, py, pz = wx + h * dx, wy + h * dy, wz + h * dz
    excess = px * px + py * py + pz * pz - cap * cap
    w = math.sqrt(wx * wx + wy * wy + wz * wz)
    if excess <= 0.0 or w == 0.0:
        return new[0], new[1], new[2]
    jdt = jerk * dt
    bx, by, bz = -jdt * wx / w, -jdt * wy / w, -jdt * wz / w
    qx, qy, qz = h * (bx - dx), h * (by - dy), h * (bz - dz)
    qq, pq = qx * qx + qy * qy + qz * qz, px * qx + py * qy + pz * qz
    disc = pq * pq - qq * excess
    lam = 1.0 if qq == 0.0 or disc < 0.0 else min((-pq - math.sqrt(disc)) / qq, 1.0)
    nx, ny, nz = a[0] + dx + lam * (bx - dx), a[1] + dy + lam * (by - dy), a[2] + dz + lam * (bz - dz)
    return _bounded(nx, ny, nz, amax, azmax)


def track_scalar(w: float, aw: float, wdes: float, dt: float, amax: float, jerk: float, cap: float) -> float:
    """The next acceleration of the jerk-limited tracker on one channel (the yaw rate), see :func:`track`;
    with ``cap`` > 0 the next rate keeps |w_{k+1}| <= cap as :func:`speed_guard` does."""
    r = wdes - w - 0.5 * dt * aw
    m = braking_acceleration(abs(r), dt, jerk)
    t = math.copysign(m if m < amax else amax, r)
    jdt = jerk * dt
    d = t - aw
    if d > jdt:
        d = jdt
    elif d < -jdt:
        d = -jdt
    if cap > 0.0:
        # w_{k+1} = w + dt aw + dt d / 2: keep it within [-cap, cap], then within the acceleration bound.
        lo = max(2.0 * (-cap - w - dt * aw) / dt, -jdt, -amax - aw)
        hi = min(2.0 * (cap - w - dt * aw) / dt, jdt, amax - aw)
        if lo <= hi:
            d = min(max(d, lo), hi)
        else:  # out of reach in one step: brake the rate as hard as the bounds let
            d = max(-jdt, -amax - aw) if w + dt * aw > 0.0 else min(jdt, amax - aw)
    return aw + d


def yaw_force(eyaw: float, ka: float, wmax: float) -> float:
    """Attractive yaw rate of Eq. (2.1) on the wrapped yaw error, capped to maxVel_o (0 = none)."""
    f = ka * eyaw if abs(eyaw) <= 1.0 else math.copysign(ka, eyaw)
    if wmax > 0 and abs(f) > wmax:
        f = math.copysign(wmax, f)
    return f


def step(state: State, vdes: Sequence[float], wdes: float, dt: float, cfg: PlannerConfig) -> State:
    """One jerk-limited step of length ``dt`` [s] towards the desired velocity ``vdes`` (3,) and yaw rate ``wdes``.

    The accelerations come from :func:`track` and :func:`track_scalar` (bounds maxAcc, maxVerticalAcc, maxJerk);
    the motion over the step is the exact one under constant jerk (module docstring). A velocity within
    :data:`SNAP` of the desired one, at an acceleration that can drop to zero in this step, lands on it exactly.

    Returns the next state (x, y, z, yaw, vx, vy, vz, wz, ax, ay, az, aw).
    """
    x, y, z, yaw, vx, vy, vz, wz, ax, ay, az, aw = state
    jdt = cfg.maxJerk * dt
    ex, ey, ez = vdes[0] - vx - 0.5 * dt * ax, vdes[1] - vy - 0.5 * dt * ay, vdes[2] - vz - 0.5 * dt * az
    if ex * ex + ey * ey + ez * ez <= SNAP * SNAP and ax * ax + ay * ay + az * az <= jdt * jdt:
        nx = ny = nz = 0.0
        vx1, vy1, vz1 = float(vdes[0]), float(vdes[1]), float(vdes[2])
    else:
        v, a = (vx, vy, vz), (ax, ay, az)
        cap = cfg.maxVel_p
        nx, ny, nz = track(v, a, vdes, dt, cfg.maxAcc, cfg.maxVerticalAcc, cfg.maxJerk, cap)
        vx1, vy1, vz1 = vx + 0.5 * dt * (ax + nx), vy + 0.5 * dt * (ay + ny), vz + 0.5 * dt * (az + nz)
        if cap > 0.0 and vx1 * vx1 + vy1 * vy1 + vz1 * vz1 > cap * cap:  # speed_guard's own test, first
            nx, ny, nz = speed_guard(v, a, (nx, ny, nz), dt, cap, cfg.maxAcc, cfg.maxVerticalAcc, cfg.maxJerk)
            vx1, vy1, vz1 = vx + 0.5 * dt * (ax + nx), vy + 0.5 * dt * (ay + ny), vz + 0.5 * dt * (az + nz)
    if abs(wdes - wz - 0.5 * dt * aw) <= SNAP and abs(aw) <= jdt:
        nw, wz1 = 0.0, float(wdes)
    else:
        nw = track_scalar(wz, aw, wdes, dt, cfg.maxAcc, cfg.maxJerk, cfg.maxVel_o)
        wz1 = wz + 0.5 * dt * (aw + nw)
    h = dt * dt / 6.0
    return (x + dt * vx + h * (2.0 * ax + nx), y + dt * vy + h * (2.0 * ay + ny), z + dt * vz + h * (2.0 * az + nz),
            yaw + dt * wz + h * (2.0 * aw + nw), vx1, vy1, vz1, wz1, nx, ny, nz, nw)


def settle(state: State, goal_yaw: float, cfg: PlannerConfig, samples: Samples, budget: Budget,
           hold_position: bool) -> tuple[State, Segment]:
    """Finish a segment: bring velocity, yaw rate and accelerations to zero (jerk-limited), finishing the yaw.

    With ``hold_position`` the desired velocity is zero while the yaw error is brought within o_eps by its
    attractive force; otherwise only the residual rates are braked. Samples at sampleTimeMin.

    Returns
    -------
    (state, outcome) : outcome :attr:`Segment.REACHED` or the budget's :class:`Segment`.
    """
    dt = cfg.sample_times[0]
    while True:
        budget.steps += 1
        if budget.steps % 1024 == 0:
            reason = budget.exhausted()
            if reason:
                return state, reason
        eyaw = wrap_angle(goal_yaw - state[3])
        yaw_pending = hold_position and abs(eyaw) > cfg.o_eps
        if not yaw_pending and not any(state[4:]):
            return state, Segment.REACHED
        wdes = yaw_force(eyaw, cfg.ka, cfg.maxVel_o) if yaw_pending else 0.0
        # The braking curve lands on zero rate and acceleration exactly (SNAP), so the loop ends.
        state = step(state, (0.0, 0.0, 0.0), wdes, dt, cfg)
        samples.add(dt, state)
