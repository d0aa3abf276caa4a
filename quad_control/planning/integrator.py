"""The potentials loop (2.1)-(2.3), in 2D and 3D: jerk-limited Euler integration until reached or stuck.

One loop serves both planners. APPlanner2D's repulsion comes from the bilinear per-cell terms of
:class:`~quad_control.planning.field_lookup.FieldLookup` (obstacles of the occupancy grid, gradients in the
horizontal plane); APPlanner3D's from the trilinear terms of
:class:`~quad_control.planning3d.lookup.FieldLookup3D` (obstacles of the voxel map, 3D gradients) plus the
floor and the ceiling (:class:`~quad_control.planning3d.lookup.Planes`). Everything after the repulsion (the
attraction, the caps, the braking bounds, the sample-time levels, the jerk-limited step, the stall and
progress checks, the budget) is the same code for both.

Why it is written as it is (the package's one fast path of this kind): this loop runs once per integration
step (tens of thousands per mission), so it is flat scalar Python over cached per-cell terms, with
:meth:`FieldLookup.repulsion`, ``kinematics.yaw_force`` and ``kinematics.step`` inlined: numpy's per-call
overhead on 3-vectors, or one function call per step, would cost more than the arithmetic. Its plain
reference is :func:`quad_control.planning.kinematics.step` with the lookups' ``repulsion``; unit tests check
that the loop takes the same steps (test_planning_distance.py in 2D, test_planning3d_forces.py in 3D).
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

from quad_control.frames import wrap_angle
from quad_control.planning.config import PlannerConfig
from quad_control.planning.field_lookup import FieldLookup, LeftMap, Terms
from quad_control.planning.kinematics import COLUMNS, SNAP, Budget, Samples, State, speed_guard, track_scalar
from quad_control.planning.outcome import Segment

if TYPE_CHECKING:
    from quad_control.planning3d.lookup import FieldLookup3D, Planes


def run_potentials(state: State, goal: tuple[float, float, float, float], cfg: PlannerConfig,  # noqa: C901 - fast
                   lookup: FieldLookup | FieldLookup3D, samples: Samples, budget: Budget,
                   planes: Planes | None = None) -> tuple[State, Segment]:
    """Integrate the potentials (2.1)-(2.3) from ``state`` towards ``goal`` until reached or stuck.

    The body inlines the lookup's ``repulsion``, ``kinematics.yaw_force`` and ``kinematics.step`` (module
    docstring); only the rare corrections of :func:`~quad_control.planning.kinematics.speed_guard` and
    :func:`~quad_control.planning.kinematics.track_scalar` are calls.

    Parameters
    ----------
    state : tuple of 12 floats
        (x, y, z, yaw, vx, vy, vz, wz, ax, ay, az, aw), world NED [m, rad, m/s, rad/s, m/s^2, rad/s^2].
    goal : tuple of 4 floats
        (x, y, z, yaw) world NED.
    cfg : PlannerConfig
    lookup : FieldLookup or FieldLookup3D
        The distance fields: 2D (repulsion in the horizontal plane) or 3D (``lookup.dims``).
    samples : Samples
        Receives one sample per step.
    budget : Budget
    planes : Planes or None
        The floor and the ceiling of this segment (3D only; Eq. (2.2) along the vertical).

    Returns
    -------
    (state, outcome) : the last state and :attr:`Segment.REACHED`, :attr:`Segment.STUCK` or the budget's
    :class:`Segment`.

    Raises
    ------
    LeftMap
        When the path leaves the map's lattice.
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
    three_d = lookup.dims == 3
    north0, east0, inv_res = lookup.north0, lookup.east0, lookup.inv_res
    up0 = lookup.up0 if three_d else 0.0  # type: ignore[union-attr]
    umax, vmax_idx, wmax_idx = (float(n - 1) for n in lookup.lattice)
    cell_terms = lookup.cell_terms
    # An empty cell: the first step looks its cell up.
    ui, ui1, vj, vj1, wk, wk1 = 1.0, 0.0, 1.0, 0.0, 1.0, 0.0
    terms: tuple[Terms, ...] = ()
    floor_h, floor_eta0, ceiling_h, ceiling_eta0 = ((planes.floor, planes.floor_eta0, planes.ceiling,
                                                     planes.ceiling_eta0) if planes else (0.0, 0.0, 0.0, 0.0))
    plane_active = floor_eta0 > 0.0 or ceiling_eta0 > 0.0
    gamma_1 = lookup.gamma - 1.0
    cell_level = 2
    kr, gamma3 = lookup.kr, lookup.gamma == 3.0
    sqrt, floor, pi = math.sqrt, math.floor, math.pi
    extend = samples.values.extend
    x, y, z, yaw, vx, vy, vz, wz, ax, ay, az, aw = (float(v) for v in state)  # numpy scalars: ~10x slower
    jerk = cfg.maxJerk
    jdts = [jerk * t for t in times]
    jdt2s = [jerk * t * t for t in times]
    amax2 = amax * amax
    quarter_jerk = 0.25 * jerk
    dbs = [0.05 * jerk * t * t for t in times]
    big_jdt = [jerk * t > min(amax, azmax) for t in times]
    sixths = [t * t / 6.0 for t in times]
    # Braking at maxAcc / 2 after a ramp at maxJerk stops from v within v^2 / (2 b) + v b / (2 jerk): v <=
    # sqrt(2 b d + c^2) - c with c = b^2 / (2 jerk) stops within d.
    brake2 = amax  # 2 b
    brake_c = 0.125 * amax * amax / jerk
    brake_c2 = brake_c * brake_c
    ngn = nge = ngd = 0.0
    snap2 = SNAP * SNAP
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
        # Repulsion (2.2): the distance fields of the obstacles active in this cell; ``room`` is the distance
        # left before the nearest obstacle's stopping margin, (ngn, nge, ngd) its unit gradient (NED).
        u = (x - north0) * inv_res
        v = (y - east0) * inv_res
        rn = re = rd = 0.0
        room = 1e9
        if three_d:
            w = (-z - up0) * inv_res
            if -0.5 <= w < 0.0:  # between the ground and the lowest voxel centres: their values hold
                w = 0.0
            if not (ui <= u < ui1 and vj <= v < vj1 and wk <= w < wk1):
                if not (0.0 <= u < umax and 0.0 <= v < vmax_idx and 0.0 <= w < wmax_idx):
                    budget.steps += (len(values) - first) // width
                    raise LeftMap(f'the path left the voxel map at NED ({x:.3f}, {y:.3f}, {z:.3f})')
                i, j, k = int(u), int(v), int(w)
                ui, vj, wk = float(i), float(j), float(k)
                ui1, vj1, wk1 = ui + 1.0, vj + 1.0, wk + 1.0
                terms, cell_level = cell_terms(i, j, k)  # type: ignore[call-arg]
            a, b, c = u - ui, v - vj, w - wk
            ru = 0.0
            for t in terms:  # trilinear: FieldLookup3D.repulsion
                eta = t[0] + a * (t[1] + b * (t[4] + c * t[7]) + c * t[5]) + b * (t[2] + c * t[6]) + c * t[3]
                eta0 = t[32]
                if eta > eta0:
                    continue
                gn = t[8] + a * (t[9] + b * (t[12] + c * t[15]) + c * t[13]) + b * (t[10] + c * t[14]) + c * t[11]
                ge = t[16] + a * (t[17] + b * (t[20] + c * t[23]) + c * t[21]) + b * (t[18] + c * t[22]) + c * t[19]
                gu = t[24] + a * (t[25] + b * (t[28] + c * t[31]) + c * t[29]) + b * (t[26] + c * t[30]) + c * t[27]
                norm = sqrt(gn * gn + ge * ge + gu * gu)
                if norm > 0.5:
                    gn /= norm
                    ge /= norm
                    gu /= norm
                if eta - 0.25 * eta0 < room:
                    room, ngn, nge, ngd = eta - 0.25 * eta0, gn, ge, -gu
                if eta < 1e-6:
                    eta = 1e-6
                inv = 1.0 / eta
                mag = kr * inv * inv * (inv - 1.0 / eta0)
                if gamma3:
                    mag *= inv - 1.0 / eta0
                rn += mag * gn
                re += mag * ge
                ru += mag * gu
            if plane_active:  # Planes / plane_force: the floor pushes up, the ceiling down
                height = -z
                eta = height - floor_h
                if floor_eta0 > 0.0 and eta <= floor_eta0:
                    if eta < 1e-6:
                        eta = 1e-6
                    ru += kr / (eta * eta) * (1.0 / eta - 1.0 / floor_eta0) ** gamma_1
                eta = ceiling_h - height
                if ceiling_eta0 > 0.0 and eta <= ceiling_eta0:
                    if eta < 1e-6:
                        eta = 1e-6
                    ru -= kr / (eta * eta) * (1.0 / eta - 1.0 / ceiling_eta0) ** gamma_1
            rd = -ru
        else:
            if not (ui <= u < ui1 and vj <= v < vj1):
                if not (0.0 <= u < umax and 0.0 <= v < vmax_idx):
                    budget.steps += (len(values) - first) // width
                    raise LeftMap(f'the path left the map at NED ({x:.3f}, {y:.3f})')
                i, j = int(u), int(v)
                ui, vj = float(i), float(j)
                ui1, vj1 = ui + 1.0, vj + 1.0
                terms, cell_level = cell_terms(i, j)  # type: ignore[call-arg]
            a, b = u - ui, v - vj
            for eA, eB, eC, eD, nA, nB, nC, nD, gA, gB, gC, gD, eta0 in terms:  # bilinear: FieldLookup.repulsion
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
        fx, fy, fz = s * ex + rn, s * ey + re, s * ez + rd
        f2 = fx * fx + fy * fy + fz * fz
        if f2 < max_ft2 and e2 > near_goal2:
            outcome = Segment.STUCK
            break
        # Braking bounds (the velocity follows the force at most at maxAcc and maxJerk): never approach the
        # nearest obstacle faster than one can stop, at maxAcc / 2, a quarter of its range before it; never
        # move faster than one can stop at the goal. Inactive at the mission's speeds.
        if room < 1e9:
            approach = -(fx * ngn + fy * nge + fz * ngd)
            # approach > sqrt(2 b room + c^2) - c, squared without a root
            if approach > 0.0 and (approach + brake_c) ** 2 > brake2 * room + brake_c2:
                allowed = sqrt(brake2 * room + brake_c2) - brake_c if room > 0.0 else 0.0
                excess = approach - allowed
                fx, fy, fz = fx + excess * ngn, fy + excess * nge, fz + excess * ngd
                f2 = fx * fx + fy * fy + fz * fz
        bound2 = f2 + f2 + brake_c2  # >= f2 + 2 c |f|: the exact test below runs only where it may bind
        if bound2 * bound2 > brake2 * brake2 * e2:
            allowed = sqrt(brake2 * sqrt(e2) + brake_c2) - brake_c
            if f2 > allowed * allowed:
                c = allowed / sqrt(f2)
                fx, fy, fz = fx * c, fy * c, fz * c
                f2 = fx * fx + fy * fy + fz * fz
        cap = caps[level]
        if cap > 0 and f2 > cap * cap:
            c = cap / sqrt(f2)
            fx, fy, fz = fx * c, fy * c, fz * c
        fw = ka * eyaw if -1.0 <= eyaw <= 1.0 else (ka if eyaw > 0.0 else -ka)
        if fw > wcap:
            fw = wcap
        elif fw < -wcap:
            fw = -wcap
        # Jerk-limited velocity update (kinematics.step and kinematics.track, inlined).
        h = 0.5 * dt
        jdt = jdts[level]
        jdtsq = jdt * jdt
        rx, ry, rz = fx - vx - h * ax, fy - vy - h * ay, fz - vz - h * az
        r2 = rx * rx + ry * ry + rz * rz
        aa = ax * ax + ay * ay + az * az
        if r2 <= snap2 and aa <= jdtsq:
            nx = ny = nz = 0.0
            vx1, vy1, vz1 = fx, fy, fz
        else:
            # kinematics.track and its speed-cap shaping (kinematics._toward_cap), inlined operation for
            # operation (the same floats).
            jdt2 = jdt2s[level]
            clip = True
            if r2 <= jdt2 * jdt2:
                tx, ty, tz = rx / dt, ry / dt, rz / dt
                clip = big_jdt[level]  # |t| <= jerk dt: within maxAcc and maxVerticalAcc unless jdt is not
            else:
                r = sqrt(r2)
                q = r / jdt2
                n = floor(0.5 * (sqrt(1.0 + 8.0 * q) - 1.0))
                c = (n + (2.0 * q - n * (n + 1)) / (2.0 * (n + 1))) * jerk * dt / r
                tx, ty, tz = rx * c, ry * c, rz * c
            plain = True
            speed = sqrt(vx * vx + vy * vy + vz * vz) if cap > 0.0 else 0.0
            turn2 = quarter_jerk * speed
            if speed > 0.0:
                # Plainly inside the shaped set: both accelerations within the transverse bound, and their
                # radial parts <= 0, or (cruising at the cap) both within the dead-beat braking acceleration
                # gap / dt, gap * speed = (cap - speed) speed - h a.v <= db speed (db <= brake_jerk dt^2).
                tv, av = tx * vx + ty * vy + tz * vz, ax * vx + ay * vy + az * vz
                gs = (cap - speed) * speed - h * av
                plain = (aa <= turn2 and tx * tx + ty * ty + tz * tz <= turn2
                         and ((tv <= 0.0 and av <= 0.0) or (0.0 < gs <= dbs[level] * speed and dt * tv <= gs
                                                            and dt * av <= gs)))
            if not plain:  # the exact test of kinematics._toward_cap
                ux, uy, uz = vx / speed, vy / speed, vz / speed
                t_r = tx * ux + ty * uy + tz * uz
                a_r = ax * ux + ay * uy + az * uz
                gap = cap - speed - 0.5 * dt * a_r
                across_a2 = aa - a_r * a_r
                brake_jerk = 0.5 * jerk - across_a2 / speed
                if brake_jerk < 0.05 * jerk:
                    brake_jerk = 0.05 * jerk
                if gap > 0.0:
                    q = gap / (brake_jerk * dt * dt)
                    if q <= 1.0:
                        allowed = gap / dt
                    else:
                        n = floor(0.5 * (sqrt(1.0 + 8.0 * q) - 1.0))
                        allowed = (n + (2.0 * q - n * (n + 1)) / (2.0 * (n + 1))) * brake_jerk * dt
                else:
                    allowed = gap / dt
                margin = allowed - brake_jerk * dt
                plain = (((t_r <= margin and a_r <= margin) or (t_r <= 0.0 and a_r <= 0.0)
                          or (0.0 < gap <= brake_jerk * dt * dt and t_r <= allowed and a_r <= allowed))
                         and across_a2 <= turn2 and tx * tx + ty * ty + tz * tz - t_r * t_r <= turn2)
            if plain:
                if clip:
                    t2 = tx * tx + ty * ty + tz * tz
                    if t2 > amax2:
                        c = amax / sqrt(t2)
                        tx, ty, tz = tx * c, ty * c, tz * c
                    if tz > azmax or tz < -azmax:
                        c = azmax / abs(tz)
                        tx, ty, tz = tx * c, ty * c, tz * c
                dx, dy, dz = tx - ax, ty - ay, tz - az
                d2 = dx * dx + dy * dy + dz * dz
                if d2 > jdtsq:
                    c = jdt / sqrt(d2)
                    dx, dy, dz = dx * c, dy * c, dz * c
                nx, ny, nz = ax + dx, ay + dy, az + dz
            else:
                along = t_r
                if t_r > allowed:
                    t_r = allowed
                px, py, pz = tx - along * ux, ty - along * uy, tz - along * uz
                across2 = px * px + py * py + pz * pz
                if across2 > turn2:
                    c = sqrt(turn2 / across2)
                    px, py, pz = px * c, py * c, pz * c
                d_r = t_r - a_r
                qx, qy, qz = px - (ax - a_r * ux), py - (ay - a_r * uy), pz - (az - a_r * uz)
                qn = sqrt(qx * qx + qy * qy + qz * qz)
                if a_r < 0.0 and across_a2 > turn2:  # shrinking the transverse part first
                    if qn > jdt:
                        c = jdt / qn
                        qx, qy, qz = qx * c, qy * c, qz * c
                        qn = jdt
                    room = jdt * jdt - qn * qn
                    room = sqrt(room) if room > 0.0 else 0.0
                    if d_r > room:
                        d_r = room
                    elif d_r < -room:
                        d_r = -room
                else:
                    if d_r > jdt:
                        d_r = jdt
                    elif d_r < -jdt:
                        d_r = -jdt
                    room = jdt * jdt - d_r * d_r
                    room = sqrt(room) if room > 0.0 else 0.0
                    if qn > room:
                        c = room / qn
                        qx, qy, qz = qx * c, qy * c, qz * c
                nx, ny, nz = ax + d_r * ux + qx, ay + d_r * uy + qy, az + d_r * uz + qz
                nn = sqrt(nx * nx + ny * ny + nz * nz)
                if nn > amax:
                    nx, ny, nz = nx * amax / nn, ny * amax / nn, nz * amax / nn
                if nz > azmax or nz < -azmax:
                    nz = azmax if nz > 0.0 else -azmax
            vx1, vy1, vz1 = vx + h * (ax + nx), vy + h * (ay + ny), vz + h * (az + nz)
            if cap > 0 and vx1 * vx1 + vy1 * vy1 + vz1 * vz1 > cap * cap:
                nx, ny, nz = speed_guard((vx, vy, vz), (ax, ay, az), (nx, ny, nz), dt, cap, amax, azmax, jerk)
                vx1, vy1, vz1 = vx + h * (ax + nx), vy + h * (ay + ny), vz + h * (az + nz)
        rw = fw - wz - h * aw
        if -SNAP <= rw <= SNAP and -jdt <= aw <= jdt:
            nw, wz1 = 0.0, fw
        else:  # kinematics.track_scalar, inlined; its rate bound (a call) only where the rate would pass it
            r = rw if rw > 0.0 else -rw
            q = r / jdt2s[level]
            if q <= 1.0:
                m = r / dt
            else:
                n = floor(0.5 * (sqrt(1.0 + 8.0 * q) - 1.0))
                m = (n + (2.0 * q - n * (n + 1)) / (2.0 * (n + 1))) * jerk * dt
            if m > amax:
                m = amax
            dw = (m if rw > 0.0 else -m) - aw
            if dw > jdt:
                dw = jdt
            elif dw < -jdt:
                dw = -jdt
            nw = aw + dw
            wz1 = wz + h * (aw + nw)
            if wz1 > wcap or wz1 < -wcap:
                nw = track_scalar(wz, aw, fw, dt, amax, jerk, wmax)
                wz1 = wz + h * (aw + nw)
        sixth = sixths[level]
        x += dt * vx + sixth * (ax + ax + nx)
        y += dt * vy + sixth * (ay + ay + ny)
        z += dt * vz + sixth * (az + az + nz)
        yaw += dt * wz + sixth * (aw + aw + nw)
        vx, vy, vz, wz = vx1, vy1, vz1, wz1
        ax, ay, az, aw = nx, ny, nz, nw
        extend((dt, x, y, z, yaw, vx, vy, vz, wz, ax, ay, az, aw))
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
    return (x, y, z, yaw, vx, vy, vz, wz, ax, ay, az, aw), outcome


def _speed_caps(cfg: PlannerConfig) -> list[float]:
    """Speed cap [m/s] per sample-time level: maxVel_p and the qDiff bound (the least set; 0 = none).

    Under constant jerk a step of length T moves T (v_k + v_{k+1}) / 2 - T^2 (a_{k+1} - a_k) / 12, at most
    T cap + maxJerk T^3 / 12 when both speeds are within the cap: the cap qDiff / T - maxJerk T^2 / 12 keeps
    the step within qDiff. That holds for qDiff >= maxJerk T^3 / 6 (1.7e-6 m at T = 0.01 s and the default
    maxJerk); under it the cap is qDiff / (2 T), which bounds the step by qDiff / 2 + maxJerk T^3 / 12.
    """
    times = cfg.sample_times
    caps = []
    for level, qdiff in enumerate((cfg.qDiffMin, _mean_set(cfg.qDiffMin, cfg.qDiffMax), cfg.qDiffMax)):
        t = times[level]
        by_step = max(qdiff / t - cfg.maxJerk * t * t / 12.0, 0.5 * qdiff / t) if qdiff > 0 else 0.0
        limits = [v for v in (cfg.maxVel_p, by_step) if v > 0]
        caps.append(min(limits) if limits else 0.0)
    return caps


def _mean_set(a: float, b: float) -> float:
    """Mean of the positive values among ``a`` and ``b`` (0 when neither is set)."""
    values = [v for v in (a, b) if v > 0]
    return sum(values) / len(values) if values else 0.0


