"""The planner's integration loops: potentials (2.1)-(2.3) and escape-path following, acceleration-limited.

The report integrates q_dot = f_t(q) with Euler steps of the variable sample time of section 2.1. Here the
force is the *desired* velocity and the sampled velocity follows it with an acceleration of norm at most
``maxAcc`` (and |a_z| <= maxVerticalAcc): v_{k+1} = v_k + sat(f_t(q_k) - v_k), q_{k+1} = q_k + T (v_k + v_{k+1}) / 2.
Far from saturation this is the report's Euler step; at a segment's start (v from 0 to maxVel_p) and along the
escape path's corners it keeps the commanded acceleration bounded. Because each interval has a constant
acceleration, positions, velocities and accelerations of the samples agree exactly (a_k = (v_{k+1} - v_k) / T).

The loops run once per integration step (tens of thousands per mission), so they are written as flat scalar
Python over precomputed lists (see :class:`FieldLookup`): numpy's per-call overhead on 2-vectors would cost
more than the arithmetic. All positions are world NED [m], yaw [rad] unwrapped inside a segment.
"""
import math
import time
from array import array

import numpy as np


COLUMNS = ('dt', 'x', 'y', 'z', 'yaw', 'vx', 'vy', 'vz', 'wz')


def wrap(angle):
    """Scalar angle [rad] wrapped to (-pi, pi] (math only: this runs once per step)."""
    return math.pi - (math.pi - angle) % (2.0 * math.pi)


class LeftMap(Exception):
    """The integration left the map (the message says where)."""


class Samples:
    """Growing trajectory samples, interleaved in one ``array('d')`` (one ``extend`` per step is the cheapest
    way to grow them): per sample dt, NED position (x, y, z), yaw, velocity (vx, vy, vz), yaw rate."""

    def __init__(self):
        self.values = array('d')

    def __len__(self):
        return len(self.values) // len(COLUMNS)

    def add(self, dt, state):
        """Append one sample: ``state`` = (x, y, z, yaw, vx, vy, vz, wz)."""
        self.values.append(dt)
        self.values.extend(state)

    def column(self, name):
        """(N,) copy of one column."""
        return self.as_arrays()[name].copy()

    def as_arrays(self):
        """Dict of (N,) numpy views, one per column."""
        table = np.frombuffer(self.values, dtype=float).reshape(-1, len(COLUMNS))
        return {name: table[:, k] for k, name in enumerate(COLUMNS)}


class Budget:
    """Bounds of one request: integration steps and wall time (``clock`` injected for tests)."""

    def __init__(self, max_steps, max_time, clock=time.perf_counter):
        self.max_steps = int(max_steps)
        self.clock = clock
        self.deadline = clock() + max_time
        self.steps = 0

    def exhausted(self):
        """None while within bounds, else the reason."""
        if self.steps >= self.max_steps:
            return f'step bound maxSteps = {self.max_steps} reached'
        if self.clock() > self.deadline:
            return 'time bound maxPlanTime reached'
        return None


class FieldLookup:
    """Per-cell bilinear terms of the distance fields, for the integration loop.

    Nothing is converted up front (a map's fields hold millions of values): the loop asks for the terms of a
    lattice cell when it enters it, and they are cached as Python floats.

    Parameters
    ----------
    fields : DistanceFields
        Per-obstacle distance fields of the map.
    kr, gamma : float
        Repulsive gain and exponent of Eq. (2.2).
    """

    def __init__(self, fields, kr, gamma):
        self.fields = fields
        self.kr = float(kr)
        self.gamma = float(gamma)
        self.rows, self.cols = fields.shape
        self.north0, self.east0 = fields.north0, fields.east0
        self.inv_res = 1.0 / fields.resolution
        # (3, h, w): eta, gradient north, gradient east of each obstacle's window.
        self.obstacles = [(np.concatenate([f.eta[None], np.moveaxis(f.gradient, -1, 0)]), f.row0, f.col0, f.eta0)
                          for f in fields.fields]
        self._combos = {0: ()}
        self._cells = {}

    def combo(self, bits):
        """The obstacle entries whose bits are set in ``bits`` (cached: few distinct sets occur)."""
        entry = self._combos.get(bits)
        if entry is None:
            entry = tuple(ob for k, ob in enumerate(self.obstacles) if bits >> k & 1)
            self._combos[bits] = entry
        return entry

    def cell_terms(self, i, j):
        """Bilinear coefficients of the obstacles active in lattice cell (i, j), and its sample-time level.

        Each obstacle gives (A, B, C, D) for eta, gradient north and gradient east, so that inside the cell
        ``value = A + a (B + b D) + b C`` with (a, b) the fractional offsets along (north, east), followed by
        eta0. Cached per cell: the integration loop recomputes them only when it enters a new cell.
        """
        cell = i * self.cols + j
        terms = self._cells.get(cell)
        if terms is None:
            entries = []
            for stack, r0, c0, eta0 in self.combo(int(self.fields.active[i, j])):
                block = stack[:, i - r0:i - r0 + 2, j - c0:j - c0 + 2]
                f00, f01, f10, f11 = block[:, 0, 0], block[:, 0, 1], block[:, 1, 0], block[:, 1, 1]
                coeffs = np.stack([f00, f10 - f00, f01 - f00, f11 - f10 - f01 + f00], axis=1)
                entries.append(tuple(coeffs.ravel().tolist()) + (eta0,))
            terms = (tuple(entries), int(self.fields.level[i, j]))
            self._cells[cell] = terms
        return terms

    def repulsion(self, north, east):
        """Sum of the repulsive forces (2.2) and the obstacle sample-time level at one NED point.

        Returns
        -------
        (rn, re, level) : the force (north, east) [m/s] and the level (0, 1, 2) of section 2.1.
        """
        u = (north - self.north0) * self.inv_res
        v = (east - self.east0) * self.inv_res
        if not (0.0 <= u < self.rows - 1 and 0.0 <= v < self.cols - 1):
            raise LeftMap(f'the path left the map at NED ({north:.3f}, {east:.3f})')
        i, j = int(u), int(v)
        a, b = u - i, v - j
        terms, level = self.cell_terms(i, j)
        rn = re = 0.0
        for eA, eB, eC, eD, nA, nB, nC, nD, gA, gB, gC, gD, eta0 in terms:
            eta = eA + a * (eB + b * eD) + b * eC
            if eta > eta0:
                continue
            gn = nA + a * (nB + b * nD) + b * nC
            ge = gA + a * (gB + b * gD) + b * gC
            norm = math.sqrt(gn * gn + ge * ge)
            if norm > 0.5:  # the exact gradient is a unit vector; interpolation only shortens it
                gn /= norm
                ge /= norm
            eta = max(eta, 1e-6)
            mag = self.kr / (eta * eta) * (1.0 / eta - 1.0 / eta0) ** (self.gamma - 1.0)
            rn += mag * gn
            re += mag * ge
        return rn, re, level


def _limited(dvx, dvy, dvz, amax, azmax, dt):
    """Velocity change scaled to |dv| <= amax dt, then |dvz| <= azmax dt (both scalings keep direction)."""
    lim = amax * dt
    dv = math.sqrt(dvx * dvx + dvy * dvy + dvz * dvz)
    if dv > lim:
        s = lim / dv
        dvx, dvy, dvz = dvx * s, dvy * s, dvz * s
    zlim = azmax * dt
    if abs(dvz) > zlim:
        s = zlim / abs(dvz)
        dvx, dvy, dvz = dvx * s, dvy * s, dvz * s
    return dvx, dvy, dvz


def _yaw_force(eyaw, ka, wmax):
    """Attractive yaw rate of Eq. (2.1) on the wrapped yaw error, capped to maxVel_o (0 = none)."""
    f = ka * eyaw if abs(eyaw) <= 1.0 else math.copysign(ka, eyaw)
    if wmax > 0 and abs(f) > wmax:
        f = math.copysign(wmax, f)
    return f


def step(state, vdes, wdes, dt, cfg):
    """One acceleration-limited step towards the desired velocity ``vdes`` (3,) and yaw rate ``wdes``.

    Returns the next state (x, y, z, yaw, vx, vy, vz, wz).
    """
    x, y, z, yaw, vx, vy, vz, wz = state
    dvx, dvy, dvz = _limited(vdes[0] - vx, vdes[1] - vy, vdes[2] - vz, cfg.maxAcc, cfg.maxVerticalAcc, dt)
    dw = wdes - wz
    wlim = cfg.maxAcc * dt
    if abs(dw) > wlim:
        dw = math.copysign(wlim, dw)
    return (x + dt * (vx + 0.5 * dvx), y + dt * (vy + 0.5 * dvy), z + dt * (vz + 0.5 * dvz),
            yaw + dt * (wz + 0.5 * dw), vx + dvx, vy + dvy, vz + dvz, wz + dw)


def run_potentials(state, goal, cfg, lookup, samples, budget):  # noqa: C901 - one flat loop is the fast path
    """Integrate the potentials (2.1)-(2.3) from ``state`` towards ``goal`` until reached or stuck.

    The body inlines :meth:`FieldLookup.repulsion`, :func:`_yaw_force` and :func:`step` (a unit test checks
    that it takes the same steps as they do): function calls would dominate the cost of a step.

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
    (state, outcome) : the last state and 'reached', 'stuck' or the budget's reason.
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
    terms, cell_level = (), 2
    kr, gamma3 = lookup.kr, lookup.gamma == 3.0
    sqrt, copysign, pi, two_pi = math.sqrt, math.copysign, math.pi, 2.0 * math.pi
    extend = samples.values.extend
    x, y, z, yaw, vx, vy, vz, wz = (float(v) for v in state)  # numpy scalars would be ~10x slower
    lims = [amax * t for t in times]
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
            eyaw = pi - (pi - eyaw) % two_pi
        if e2 <= p_eps2 and -o_eps <= eyaw <= o_eps:
            outcome = 'reached'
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
            outcome = 'stuck'
            break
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
                outcome = 'stuck'
                break
            t_since, e_check = 0.0, e
            budget.steps += (len(values) - first) // width
            first = len(values)
            outcome = budget.exhausted()
    budget.steps += (len(values) - first) // width
    return (x, y, z, yaw, vx, vy, vz, wz), outcome


def _speed_caps(cfg):
    """Speed cap [m/s] per sample-time level: maxVel_p and qDiff/T (the least set; 0 = none)."""
    times = cfg.sample_times
    caps = []
    for level, qdiff in enumerate((cfg.qDiffMin, _mean_set(cfg.qDiffMin, cfg.qDiffMax), cfg.qDiffMax)):
        limits = [v for v in (cfg.maxVel_p, qdiff / times[level] if qdiff > 0 else 0.0) if v > 0]
        caps.append(min(limits) if limits else 0.0)
    return caps


def _mean_set(a, b):
    """Mean of the positive values among ``a`` and ``b`` (0 when neither is set)."""
    values = [v for v in (a, b) if v > 0]
    return sum(values) / len(values) if values else 0.0


def follow_path(state, polyline, goal, final, cfg, samples, budget):  # noqa: C901 - flat loop, fast path
    """Follow an escape polyline at navVelocity, acceleration-limited, sampled every navSampleTime.

    The horizontal desired velocity points at a carrot ``lookahead`` ahead along the polyline (so corners are
    rounded within |a| <= maxAcc); z and yaw keep their attractive forces (2.1). With ``final`` the polyline
    ends on the goal and the speed tapers to stop there; otherwise the path is left at its end at cruise speed.

    Parameters
    ----------
    state : tuple of 8 floats
        World NED state (see :func:`run_potentials`).
    polyline : (M, 2) array
        NED (north, east) vertices [m], ``polyline[0]`` near the current position.
    goal : tuple of 4 floats
        The segment's goal (x, y, z, yaw).
    final : bool
        The polyline's last vertex is the goal.

    Returns
    -------
    (state, outcome) : outcome 'done', or the budget's reason, or 'lost' when the end is not reached in time.
    """
    pts = [tuple(map(float, p)) for p in np.asarray(polyline, dtype=float)]
    dt = cfg.nav_sample_time
    speed = cfg.navVelocity
    lookahead = max(2.0 * speed * speed / cfg.maxAcc, 0.05)
    brake_acc = 0.5 * cfg.maxAcc
    tol = max(cfg.navErrTolerance, 0.5 * speed * dt)
    length = sum(math.dist(pts[k], pts[k + 1]) for k in range(len(pts) - 1))
    steps_left = int(10.0 * (length / speed + 2.0 * speed / cfg.maxAcc + 2.0) / dt) + 100
    seg = 0
    gz, gyaw = goal[2], goal[3]
    extend = samples.values.extend
    state = tuple(float(v) for v in state)
    while steps_left > 0:
        steps_left -= 1
        budget.steps += 1
        if budget.steps % 1024 == 0:
            reason = budget.exhausted()
            if reason:
                return state, reason
        x, y = state[0], state[1]
        end = pts[-1]
        d_end = math.hypot(end[0] - x, end[1] - y)
        if d_end <= tol and (not final or math.hypot(state[4], state[5]) <= cfg.maxAcc * dt):
            return state, 'done'
        # Advance along the polyline while the UAV is past the current segment's end.
        while seg < len(pts) - 2:
            ax, ay = pts[seg]
            bx, by = pts[seg + 1]
            sx, sy = bx - ax, by - ay
            if (x - ax) * sx + (y - ay) * sy < sx * sx + sy * sy:
                break
            seg += 1
        cx, cy = _carrot(pts, seg, x, y, lookahead)
        dx, dy = cx - x, cy - y
        dn = math.hypot(dx, dy)
        v = speed
        if final:
            remaining = math.dist((x, y), pts[seg + 1]) + sum(
                math.dist(pts[k], pts[k + 1]) for k in range(seg + 1, len(pts) - 1))
            v = min(speed, math.sqrt(2.0 * brake_acc * remaining), 2.0 * remaining)
        vx, vy = (v * dx / dn, v * dy / dn) if dn > 1e-12 else (0.0, 0.0)
        ez = gz - state[2]
        vz = cfg.ka * ez if abs(ez) <= 1.0 else math.copysign(cfg.ka, ez)
        if cfg.maxVel_p > 0 and abs(vz) > cfg.maxVel_p:
            vz = math.copysign(cfg.maxVel_p, vz)
        wdes = _yaw_force(wrap(gyaw - state[3]), cfg.ka, cfg.maxVel_o)
        state = step(state, (vx, vy, vz), wdes, dt, cfg)
        extend((dt,) + state)
    return state, 'lost'


def _carrot(pts, seg, x, y, lookahead):
    """The point ``lookahead`` along the polyline beyond the projection of (x, y) on segment ``seg``."""
    ax, ay = pts[seg]
    bx, by = pts[seg + 1]
    sx, sy = bx - ax, by - ay
    ll = sx * sx + sy * sy
    t = 0.0 if ll == 0 else min(max(((x - ax) * sx + (y - ay) * sy) / ll, 0.0), 1.0)
    px, py = ax + t * sx, ay + t * sy
    left = lookahead
    while True:
        bx, by = pts[seg + 1]
        d = math.hypot(bx - px, by - py)
        if d >= left or seg + 1 == len(pts) - 1:
            if d <= left:
                return bx, by
            return px + (bx - px) * left / d, py + (by - py) * left / d
        left -= d
        px, py = bx, by
        seg += 1


def settle(state, goal_yaw, cfg, samples, budget, hold_position):
    """Finish a segment: bring velocity and yaw rate to zero (acceleration-limited), finishing the yaw.

    With ``hold_position`` the position stays put (desired velocity zero) while the yaw error is brought within
    o_eps by its attractive force; otherwise only the residual rates are braked. Samples at sampleTimeMin.

    Returns
    -------
    (state, outcome) : outcome 'reached' or the budget's reason.
    """
    dt = cfg.sample_times[0]
    while True:
        budget.steps += 1
        if budget.steps % 1024 == 0:
            reason = budget.exhausted()
            if reason:
                return state, reason
        eyaw = wrap(goal_yaw - state[3])
        yaw_pending = hold_position and abs(eyaw) > cfg.o_eps
        if not yaw_pending and state[4] == state[5] == state[6] == state[7] == 0.0:
            return state, 'reached'
        wdes = _yaw_force(eyaw, cfg.ka, cfg.maxVel_o) if yaw_pending else 0.0
        # Once a rate is within one step's acceleration of zero, the limited step lands exactly on zero.
        state = step(state, (0.0, 0.0, 0.0), wdes, dt, cfg)
        samples.add(dt, state)
