"""The potentials loop (2.1)-(2.3) in 3D: acceleration-limited Euler integration until reached or stuck.

The same loop as :func:`quad_control.planning.integrator.run_potentials` (same attraction, caps, braking
bounds, sample-time levels, stall and progress checks, budget), with the repulsion of Eq. (2.2) taken in 3D:
eta_i(q) is the distance from q to obstacle i's voxels and grad eta_i its 3D unit gradient (trilinear per-cell
terms of :class:`~quad_control.planning3d.lookup.FieldLookup3D`), plus two planes, the floor at minAltitude and
the ceiling at maxAltitude, repelling along the vertical with their own ranges (etaFloor, etaCeiling). A
plane's range is cut, per segment, to the goal's height above the floor (below the ceiling), so that a goal
near the ground (a landing) is still an equilibrium of (2.3). Flat scalar Python: numpy's per-call overhead on
3-vectors would cost more than the arithmetic.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from quad_control.planning.field_lookup import LeftMap
from quad_control.planning.integrator import _speed_caps
from quad_control.planning.kinematics import COLUMNS, Budget, Samples, State
from quad_control.planning.outcome import Segment
from quad_control.planning3d.config import Planner3DConfig
from quad_control.planning3d.lookup import FieldLookup3D, Terms


@dataclass(frozen=True)
class Planes:
    """Floor and ceiling of one segment: heights [m] above the ground and ranges of influence [m] (0 = off)."""

    floor: float
    floor_eta0: float
    ceiling: float
    ceiling_eta0: float

    @classmethod
    def for_goal(cls, cfg: Planner3DConfig, goal_down: float) -> Planes:
        """The planes of a segment whose goal is at NED z = ``goal_down``."""
        height = -goal_down
        return cls(cfg.minAltitude, max(min(cfg.etaFloor, height - cfg.minAltitude), 0.0),
                   cfg.maxAltitude, max(min(cfg.etaCeiling, cfg.maxAltitude - height), 0.0))


def plane_force(height: float, planes: Planes, kr: float, gamma: float) -> float:
    """Upward repulsion [m/s] of the floor and the ceiling at ``height`` [m] (Eq. (2.2) with a vertical gradient)."""
    force = 0.0
    for eta, eta0, sign in ((height - planes.floor, planes.floor_eta0, 1.0),
                            (planes.ceiling - height, planes.ceiling_eta0, -1.0)):
        if eta0 > 0.0 and eta <= eta0:
            eta = max(eta, 1e-6)
            force += sign * kr / (eta * eta) * (1.0 / eta - 1.0 / eta0) ** (gamma - 1.0)
    return force


def run_potentials3d(state: State, goal: tuple[float, float, float, float], cfg: Planner3DConfig,  # noqa: C901
                     lookup: FieldLookup3D, planes: Planes, samples: Samples,
                     budget: Budget) -> tuple[State, Segment]:
    """Integrate the 3D potentials (2.1)-(2.3) from ``state`` towards ``goal`` until reached or stuck.

    Parameters
    ----------
    state : tuple of 8 floats
        (x, y, z, yaw, vx, vy, vz, wz), world NED [m, rad, m/s, rad/s].
    goal : tuple of 4 floats
        (x, y, z, yaw) world NED.
    cfg : Planner3DConfig
    lookup : FieldLookup3D
    planes : Planes
        Floor and ceiling of this segment.
    samples : Samples
        Receives one sample per step.
    budget : Budget

    Returns
    -------
    (state, outcome) : :attr:`Segment.REACHED`, :attr:`Segment.STUCK` or the budget's :class:`Segment`.

    Raises
    ------
    LeftMap
        When the path leaves the voxel map's lattice.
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
    north0, east0, up0, inv_res = lookup.north0, lookup.east0, lookup.up0, lookup.inv_res
    nn, ne, nu = lookup.shape
    cell_terms = lookup.cell_terms
    kr, gamma = lookup.kr, lookup.gamma
    gamma3 = gamma == 3.0
    sqrt, copysign, pi, two_pi = math.sqrt, math.copysign, math.pi, 2.0 * math.pi
    values = samples.values
    extend = values.extend
    x, y, z, yaw, vx, vy, vz, wz = (float(v) for v in state)
    lims = [amax * t for t in times]
    zlims = [azmax * t for t in times]
    brake2 = amax
    wcap = wmax if wmax > 0 else math.inf
    cell = (-1, -1, -1)
    terms: tuple[Terms, ...] = ()
    cell_level = 2
    plane_active = planes.floor_eta0 > 0.0 or planes.ceiling_eta0 > 0.0
    t_since = 0.0
    e_check = math.dist((x, y, z), (gx, gy, gz))
    first, width = len(values), len(COLUMNS)
    ngn = nge = ngd = 0.0
    outcome = None
    while outcome is None:
        ex, ey, ez = gx - x, gy - y, gz - z
        e2 = ex * ex + ey * ey + ez * ez
        eyaw = gyaw - yaw
        if not -pi < eyaw <= pi:
            eyaw = pi - (pi - eyaw) % two_pi
        if e2 <= p_eps2 and -o_eps <= eyaw <= o_eps:
            outcome = Segment.REACHED
            break
        # Repulsion (2.2) in 3D: trilinear distance fields of the obstacles active in this cell.
        u = (x - north0) * inv_res
        v = (y - east0) * inv_res
        w = (-z - up0) * inv_res
        if -0.5 <= w < 0.0:  # between the ground and the lowest voxel centres: their values hold
            w = 0.0
        if not (0.0 <= u < nn - 1 and 0.0 <= v < ne - 1 and 0.0 <= w < nu - 1):
            budget.steps += (len(values) - first) // width
            raise LeftMap(f'the path left the voxel map at NED ({x:.3f}, {y:.3f}, {z:.3f})')
        i, j, k = int(u), int(v), int(w)
        if (i, j, k) != cell:
            cell = (i, j, k)
            terms, cell_level = cell_terms(i, j, k)
        a, b, c = u - i, v - j, w - k
        rn = re = ru = 0.0
        room = 1e9
        for t in terms:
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
        if plane_active:
            ru += plane_force(-z, planes, kr, gamma)
        level = cell_level
        glevel = 0 if e2 <= d_min2 else (1 if e2 <= d_avg2 else 2)
        if glevel < level:
            level = glevel
        dt = times[level]
        # Total force (2.3) with the attractive force (2.1); NED z is down, so the upward repulsion subtracts.
        s = ka if e2 <= 1.0 else ka / sqrt(e2)
        fx, fy, fz = s * ex + rn, s * ey + re, s * ez - ru
        f2 = fx * fx + fy * fy + fz * fz
        if f2 < max_ft2 and e2 > near_goal2:
            outcome = Segment.STUCK
            break
        # Braking bounds, as in 2D: never approach the nearest obstacle faster than one can stop before a
        # quarter of its range, never move faster than one can stop at the goal.
        if room < 1e9:
            approach = -(fx * ngn + fy * nge + fz * ngd)
            if approach > 0.0 and approach * approach > brake2 * room:
                excess = approach - (sqrt(brake2 * room) if room > 0.0 else 0.0)
                fx, fy, fz = fx + excess * ngn, fy + excess * nge, fz + excess * ngd
                f2 = fx * fx + fy * fy + fz * fz
        if f2 * f2 > brake2 * brake2 * e2:
            scale = sqrt(brake2 * sqrt(e2) / f2)
            fx, fy, fz = fx * scale, fy * scale, fz * scale
            f2 = fx * fx + fy * fy + fz * fz
        cap = caps[level]
        if cap > 0 and f2 > cap * cap:
            scale = cap / sqrt(f2)
            fx, fy, fz = fx * scale, fy * scale, fz * scale
        fw = ka * eyaw if -1.0 <= eyaw <= 1.0 else copysign(ka, eyaw)
        if fw > wcap:
            fw = wcap
        elif fw < -wcap:
            fw = -wcap
        lim = lims[level]
        dvx, dvy, dvz = fx - vx, fy - vy, fz - vz
        dv2 = dvx * dvx + dvy * dvy + dvz * dvz
        if dv2 > lim * lim:
            scale = lim / sqrt(dv2)
            dvx, dvy, dvz = dvx * scale, dvy * scale, dvz * scale
        zlim = zlims[level]
        if dvz > zlim or dvz < -zlim:
            scale = zlim / abs(dvz)
            dvx, dvy, dvz = dvx * scale, dvy * scale, dvz * scale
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


__all__ = ['LeftMap', 'Planes', 'plane_force', 'run_potentials3d']
