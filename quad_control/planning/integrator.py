"""The potentials loop (2.1)-(2.3): acceleration-limited Euler integration until reached or stuck.

This loop runs once per integration step (tens of thousands per mission), so it is written as flat scalar
Python over the cached per-cell terms of :class:`~quad_control.planning.field_lookup.FieldLookup`: numpy's
per-call overhead on 2-vectors would cost more than the arithmetic. It takes the step of
:func:`quad_control.planning.kinematics.step` (a unit test checks it).
"""
from __future__ import annotations

import math

from quad_control.frames import wrap_angle
from quad_control.planning.config import PlannerConfig
from quad_control.planning.field_lookup import FieldLookup, LeftMap, Terms
from quad_control.planning.kinematics import COLUMNS, Budget, Samples, State
from quad_control.planning.outcome import Segment


def run_potentials(state: State, goal: tuple[float, float, float, float], cfg: PlannerConfig,  # noqa: C901 - fast
                   lookup: FieldLookup, samples: Samples, budget: Budget) -> tuple[State, Segment]:
    """Integrate the potentials (2.1)-(2.3) from ``state`` towards ``goal`` until reached or stuck.

    The body inlines :meth:`FieldLookup.repulsion`, ``kinematics.yaw_force`` and ``kinematics.step`` (a unit
    test checks that it takes the same steps as they do): function calls would dominate the cost of a step.

    Parameters
    ----------
    state : tuple of 8 floats
        (x, y, z, yaw, vx, vy, vz, wz), world NED [m, rad, m/s, rad/s].
    goal : tuple of 4 floats
        (x, y, z, yaw) world NED.
    cfg : PlannerConfig
    lookup : FieldLookup
    samples : Samples
        Receives one sample per step.
    budget : Budget

    Returns
    -------
    (state, outcome) : the last state and :attr:`Segment.REACHED`, :attr:`Segment.STUCK` or the budget's
    :class:`Segment`.
    """
    gx, gy, gz, gyaw = (float(v) for v in goal)
    ka, wmax = cfg.ka, cfg.maxVel_o
    amax, azmax = cfg.maxAcc, cfg.maxVerticalAcc
    times = cfg.sample_times
    caps = _speed_caps(cfg)
    near_goal2 = max(cfg.p_eps, cfg.navMaxFt / ka) ** 2
    p_eps, o_eps, max_disp = cfg.p_eps, cfg.o_eps, cfg.navMaxDisp
    p_eps2, max_ft2 = p_eps * p_eps, cfg.navMaxFt ** 2
    d_min2, d_avg2 = cfg.goalDistMin ** 2, cfg.goalDistAvg ** 2
    north0, east0, inv_res = lookup.north0, lookup.east0, lookup.inv_res
    umax, vmax_idx = lookup.rows - 1, lookup.cols - 1
    cell_terms = lookup.cell_terms
    ui, ui1, vj, vj1 = 1.0, 0.0, 1.0, 0.0  # an empty cell: the first step looks its cell up
    terms: tuple[Terms, ...] = ()
    cell_level = 2
    kr, gamma3 = lookup.kr, lookup.gamma == 3.0
    sqrt, copysign, pi = math.sqrt, math.copysign, math.pi
    extend = samples.values.extend
    x, y, z, yaw, vx, vy, vz, wz = (float(v) for v in state)  # numpy scalars would be ~10x slower
    lims = [amax * t for t in times]
    brake2 = amax  # 2 * (maxAcc / 2): v^2 <= brake2 * distance stops within the distance
    ngn = nge = 0.0
    zlims = [azmax * t for t in times]
    t_since = 0.0
    e_check = math.dist((x, y, z), (gx, gy, gz))
    values = samples.values
    first, width = len(values), len(COLUMNS)
    wcap = wmax if wmax > 0 else math.inf
    outcome = None
    while outcome is None:
        # Norms are compared squared: a square root is taken only where its value is used.
        ex, ey, ez = gx - x, gy - y, gz - z
        e2 = ex * ex + ey * ey + ez * ez
        eyaw = gyaw - yaw
        if not -pi < eyaw <= pi:
            eyaw = wrap_angle(eyaw)
        if e2 <= p_eps2 and -o_eps <= eyaw <= o_eps:
            outcome = Segment.REACHED
            break
        # Repulsion (2.2): bilinear distance fields of the obstacles active in this cell.
        u = (x - north0) * inv_res
        v = (y - east0) * inv_res
        if not (ui <= u < ui1 and vj <= v < vj1):
            if not (0.0 <= u < umax and 0.0 <= v < vmax_idx):
                budget.steps += (len(values) - first) // width
                raise LeftMap(f'the path left the map at NED ({x:.3f}, {y:.3f})')
            i, j = int(u), int(v)
            ui, vj = float(i), float(j)
            ui1, vj1 = ui + 1.0, vj + 1.0
            terms, cell_level = cell_terms(i, j)
        a, b = u - ui, v - vj
        rn = re = 0.0
        room = 1e9  # distance left before the nearest obstacle's stopping margin, and its gradient
        for eA, eB, eC, eD, nA, nB, nC, nD, gA, gB, gC, gD, eta0 in terms:
            eta = eA + a * (eB + b * eD) + b * eC
            if eta > eta0:
                continue
            gn = nA + a * (nB + b * nD) + b * nC
            ge = gA + a * (gB + b * gD) + b * gC
            norm = sqrt(gn * gn + ge * ge)
            if norm > 0.5:
                gn /= norm
                ge /= norm
            if eta - 0.25 * eta0 < room:
                room, ngn, nge = eta - 0.25 * eta0, gn, ge
            if eta < 1e-6:
                eta = 1e-6
            inv = 1.0 / eta
            mag = kr * inv * inv * (inv - 1.0 / eta0)
            if gamma3:
                mag *= inv - 1.0 / eta0
            rn += mag * gn
            re += mag * ge
        level = cell_level
        glevel = 0 if e2 <= d_min2 else (1 if e2 <= d_avg2 else 2)
        if glevel < level:
            level = glevel
        dt = times[level]
        # Total force (2.3) with the attractive force (2.1), capped.
        s = ka if e2 <= 1.0 else ka / sqrt(e2)
        fx, fy, fz = s * ex + rn, s * ey + re, s * ez
        f2 = fx * fx + fy * fy + fz * fz
        if f2 < max_ft2 and e2 > near_goal2:
            outcome = Segment.STUCK
            break
        # Braking bounds (the velocity follows the force at most at maxAcc): never approach the nearest
        # obstacle faster than one can stop, at maxAcc / 2, a quarter of its range before it; never move
        # faster than one can stop at the goal. Inactive at the mission's speeds.
        if room < 1e9:
            approach = -(fx * ngn + fy * nge)
            if approach > 0.0 and approach * approach > brake2 * room:
                excess = approach - (sqrt(brake2 * room) if room > 0.0 else 0.0)
                fx, fy = fx + excess * ngn, fy + excess * nge
                f2 = fx * fx + fy * fy + fz * fz
        if f2 * f2 > brake2 * brake2 * e2:
            c = sqrt(brake2 * sqrt(e2) / f2)
            fx, fy, fz = fx * c, fy * c, fz * c
            f2 = fx * fx + fy * fy + fz * fz
        cap = caps[level]
        if cap > 0 and f2 > cap * cap:
            c = cap / sqrt(f2)
            fx, fy, fz = fx * c, fy * c, fz * c
        fw = ka * eyaw if -1.0 <= eyaw <= 1.0 else copysign(ka, eyaw)
        if fw > wcap:
            fw = wcap
        elif fw < -wcap:
            fw = -wcap
        # Acceleration-limited velocity update (see the module docstring).
        lim = lims[level]
        dvx, dvy, dvz = fx - vx, fy - vy, fz - vz
        dv2 = dvx * dvx + dvy * dvy + dvz * dvz
        if dv2 > lim * lim:
            c = lim / sqrt(dv2)
            dvx, dvy, dvz = dvx * c, dvy * c, dvz * c
        zlim = zlims[level]
        if dvz > zlim or dvz < -zlim:
            c = zlim / abs(dvz)
            dvx, dvy, dvz = dvx * c, dvy * c, dvz * c
        dw = fw - wz
        if dw > lim:
            dw = lim
        elif dw < -lim:
            dw = -lim
        x += dt * (vx + 0.5 * dvx)
        y += dt * (vy + 0.5 * dvy)
        z += dt * (vz + 0.5 * dvz)
        yaw += dt * (wz + 0.5 * dw)
        vx += dvx
        vy += dvy
        vz += dvz
        wz += dw
        extend((dt, x, y, z, yaw, vx, vy, vz, wz))
        # Once per second of trajectory: the progress check (one second that brings the goal less than
        # navMaxDisp closer is a local minimum) and the bounds of the request (at most 500 steps late).
        t_since += dt
        if t_since >= 1.0:
            e = sqrt(e2)
            if e_check - e < max_disp and e > p_eps:
                outcome = Segment.STUCK
                break
            t_since, e_check = 0.0, e
            budget.steps += (len(values) - first) // width
            first = len(values)
            outcome = budget.exhausted()
    budget.steps += (len(values) - first) // width
    return (x, y, z, yaw, vx, vy, vz, wz), outcome


def _speed_caps(cfg: PlannerConfig) -> list[float]:
    """Speed cap [m/s] per sample-time level: maxVel_p and qDiff/T (the least set; 0 = none)."""
    times = cfg.sample_times
    caps = []
    for level, qdiff in enumerate((cfg.qDiffMin, _mean_set(cfg.qDiffMin, cfg.qDiffMax), cfg.qDiffMax)):
        limits = [v for v in (cfg.maxVel_p, qdiff / times[level] if qdiff > 0 else 0.0) if v > 0]
        caps.append(min(limits) if limits else 0.0)
    return caps


def _mean_set(a: float, b: float) -> float:
    """Mean of the positive values among ``a`` and ``b`` (0 when neither is set)."""
    values = [v for v in (a, b) if v > 0]
    return sum(values) / len(values) if values else 0.0


