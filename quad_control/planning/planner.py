"""APPlanner2D core (chapter 2): waypoints -> trajectory by artificial potentials with local-minimum escapes.

``APPlanner2D.plan`` connects the requested poses q_0 .. q_{N-1} (world NED position and yaw) segment by
segment. Each segment starts from the state where the previous one actually ended (zero velocity, no jump),
integrates the potentials (:func:`~quad_control.planning.run_potentials`) until the position error
norm is within p_eps and the absolute wrapped yaw error within o_eps, escapes local minima with the navigation
function (:mod:`quad_control.planning.escape`), brakes the residual velocity and hovers steadyTime[i]. The map
(world ENU) is analysed once per distinct content (MapAnalyzer, distance fields), so repeated requests on the
same map, or with an empty map, skip that work. The result always carries a status and a reason; a failed plan
carries no trajectory to fly.
"""
import dataclasses
import enum
import hashlib
import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from quad_control.frames import wrap_angle
from quad_control.mapping.analyzer import MapAnalyzer
from quad_control.planning.distance import DistanceFields
from quad_control.planning.escape import EscapeError, plan_escape
from quad_control.planning.field_lookup import FieldLookup, LeftMap
from quad_control.planning.follower import follow_path
from quad_control.planning.integrator import run_potentials
from quad_control.planning.kinematics import Budget, Samples, settle
from quad_control.planning.trajectory import TrajectoryArrays


class PlanStatus(enum.Enum):
    """Outcome of a planning request."""

    REACHED = 'reached'
    ESCAPED = 'reached after escaping a local minimum'
    BAD_REQUEST = 'bad request'
    NO_MAP = 'no map'
    UNREACHABLE = 'unreachable'
    STUCK = 'stuck in a local minimum'
    LEFT_MAP = 'left the map'
    COLLISION = 'too close to an obstacle'
    TIMED_OUT = 'timed out'


@dataclass
class Escape:
    """One local-minimum escape: segment index and NED (north, east) start/end of the escape path [m]."""

    segment: int
    start: tuple
    end: tuple
    polyline: np.ndarray


@dataclass
class PlanResult:
    """What :meth:`APPlanner2D.plan` returns.

    Attributes
    ----------
    status : PlanStatus
    reason : str
        Human-readable explanation (why a request was refused or failed; a summary when reached).
    trajectory : TrajectoryArrays
        The planned trajectory (world NED); empty unless :attr:`ok`.
    escapes : list of Escape
    segment_ends : list of int
        Index of the last point of each segment (before its hover).
    plan_time : float
        Wall time spent [s].
    steps : int
        Integration steps taken.
    """

    status: PlanStatus
    reason: str
    trajectory: TrajectoryArrays = field(default_factory=TrajectoryArrays.empty)
    escapes: list = field(default_factory=list)
    segment_ends: list = field(default_factory=list)
    plan_time: float = 0.0
    steps: int = 0

    @property
    def ok(self):
        return self.status in (PlanStatus.REACHED, PlanStatus.ESCAPED)


class BadRequest(ValueError):
    """A request the planner refuses (message = reason)."""

    def __init__(self, reason, status=PlanStatus.BAD_REQUEST):
        super().__init__(reason)
        self.status = status


class APPlanner2D:
    """The artificial-potential planner on a 2D occupancy map (the report's APPlanner2D node, without ROS).

    Parameters
    ----------
    config : PlannerConfig
    clock : callable
        Monotonic clock [s] for the maxPlanTime bound (injectable).
    """

    def __init__(self, config, clock=time.perf_counter):
        self.config = config
        self.clock = clock
        self.analysis = None
        self._map_key = None
        self._lookup = None
        self._free_components = None
        self._map_extent = 0.0

    @property
    def has_map(self):
        return self.analysis is not None

    def set_map(self, occupancy):
        """Analyse ``occupancy`` (ENU OccupancyMap) unless it equals the map already analysed."""
        data = np.ascontiguousarray(occupancy.data, dtype=np.int8)
        key = (hashlib.sha1(data.tobytes()).hexdigest(), data.shape, float(occupancy.resolution),
               tuple(float(v) for v in occupancy.origin))
        if key == self._map_key:
            return self.analysis
        if data.ndim != 2 or data.shape[0] < 2 or data.shape[1] < 2:
            raise BadRequest(f'map must have at least 2 x 2 cells, got {data.shape}')
        if not occupancy.resolution > 0 or not math.isfinite(occupancy.resolution):
            raise BadRequest(f'map resolution must be positive, got {occupancy.resolution}')
        if abs(occupancy.origin[2]) > 1e-9:
            raise BadRequest(f'map origin yaw must be 0 (rotated maps are not supported), got {occupancy.origin[2]}')
        analysis = MapAnalyzer().analyze(occupancy)
        cfg = self.config
        fields = DistanceFields(analysis, cfg.etaWall, cfg.etaObst)
        self._lookup = FieldLookup(fields, cfg.kr, cfg.gamma)
        # Free space is 4-connected: no passage between two occupied cells that touch at a corner.
        self._free_components, _ = ndimage.label(analysis.labels == 0)
        self.analysis, self._map_key = analysis, key
        self._map_extent = max(data.shape) * float(occupancy.resolution)
        return analysis

    @property
    def fields(self):
        """The :class:`DistanceFields` of the current map (None before a map)."""
        return self._lookup.fields if self._lookup else None

    def plan(self, waypoints, steady_times=(), occupancy=None):
        """Plan a trajectory through ``waypoints``.

        Parameters
        ----------
        waypoints : (N, 4) array
            Poses (x, y, z, yaw) in world NED [m, rad], N >= 2; z <= 0 (NED z = 0 is the ground).
        steady_times : sequence of float
            Hover time [s] after each segment i (missing values are 0; at most N values).
        occupancy : OccupancyMap or None
            The map (world ENU); None or an empty map reuses the last one.

        Returns
        -------
        PlanResult
        """
        start = self.clock()
        try:
            if occupancy is not None and occupancy.data.size:
                self.set_map(occupancy)
            q, steady = self._validate(waypoints, steady_times)
        except BadRequest as err:
            return PlanResult(err.status, str(err), plan_time=self.clock() - start)
        result = self._plan_segments(q, steady)
        result.plan_time = self.clock() - start
        return result

    def _validate(self, waypoints, steady_times):
        if not self.has_map:
            raise BadRequest('no map yet: send a PlanRequest with a map first', PlanStatus.NO_MAP)
        try:
            q = np.asarray(waypoints, dtype=float)
            steady = np.asarray(list(steady_times), dtype=float).reshape(-1)
        except (TypeError, ValueError) as err:
            raise BadRequest(f'waypoints and steady times must be numbers: {err}') from None
        if q.ndim != 2 or q.shape[1] != 4:
            raise BadRequest(f'waypoints must be an (N, 4) array of x, y, z, yaw, got shape {q.shape}')
        if len(q) < 2:
            raise BadRequest(f'a plan needs at least 2 poses, got {len(q)}')
        bad = np.nonzero(~np.all(np.isfinite(q), axis=1))[0]
        if len(bad):
            raise BadRequest(f'pose {int(bad[0])} is not finite: {q[bad[0]].tolist()}')
        if len(steady) > len(q):
            raise BadRequest(f'{len(steady)} steady times for {len(q)} poses (at most one per pose)')
        if not np.all(np.isfinite(steady)) or np.any(steady < 0):
            raise BadRequest(f'steady times must be finite and >= 0, got {steady.tolist()}')
        below = np.nonzero(q[:, 2] > 1e-6)[0]
        if len(below):
            raise BadRequest(f'pose {int(below[0])} is below the ground: NED z = {q[below[0], 2]} > 0')
        self._check_placement(q)
        steady = np.concatenate([steady, np.zeros(len(q) - len(steady))])
        return q, steady

    def _check_placement(self, q):
        """Refuse poses off the map, inside an obstacle, or not connected to pose 0 through free cells."""
        occ = self.analysis.occupancy
        enu = q[:, [1, 0]]
        rc = occ.cell_of(enu)
        # The planner's bilinear lookups need half a cell of margin inside the map.
        lo = np.array([occ.origin[0], occ.origin[1]]) + 0.5 * occ.resolution
        hi = lo + (np.array([occ.width, occ.height]) - 1) * occ.resolution
        for k in range(len(q)):
            if not (np.all(enu[k] >= lo) and np.all(enu[k] < hi)):
                raise BadRequest(f'pose {k} at NED ({q[k, 0]:.3f}, {q[k, 1]:.3f}) is off the map '
                                 f'(ENU x in [{lo[0]:.2f}, {hi[0]:.2f}), y in [{lo[1]:.2f}, {hi[1]:.2f}))')
            if self.analysis.labels[rc[k, 0], rc[k, 1]]:
                raise BadRequest(f'pose {k} at NED ({q[k, 0]:.3f}, {q[k, 1]:.3f}) is inside an obstacle')
        components = self._free_components[rc[:, 0], rc[:, 1]]
        for k in range(1, len(q)):
            if components[k] != components[0]:
                raise BadRequest(f'pose {k} at NED ({q[k, 0]:.3f}, {q[k, 1]:.3f}) cannot be reached from pose 0: '
                                 'no free path connects them', PlanStatus.UNREACHABLE)

    def _plan_segments(self, q, steady):
        cfg = self.config
        samples = Samples()
        budget = Budget(cfg.maxSteps, cfg.maxPlanTime, self.clock)
        state = tuple(float(v) for v in q[0]) + (0.0, 0.0, 0.0, 0.0)
        samples.add(0.0, state)
        escapes, ends = [], []
        for seg in range(len(q) - 1):
            goal = tuple(float(v) for v in q[seg + 1])
            try:
                state, outcome = self._segment(seg, state, goal, samples, budget, escapes)
            except LeftMap as err:
                return PlanResult(PlanStatus.LEFT_MAP, f'segment {seg}: {err}', escapes=escapes, steps=budget.steps)
            if outcome != 'reached':
                status = PlanStatus.TIMED_OUT if 'bound' in outcome else PlanStatus.STUCK
                return PlanResult(status, f'segment {seg} (to NED {np.round(goal, 3).tolist()}): {outcome}',
                                  escapes=escapes, steps=budget.steps)
            ends.append(len(samples) - 1)
            self._hover(state, steady[seg], samples)
        traj = _to_trajectory(samples)
        clearance = self._lookup.fields.clearance_at(traj.position[:, :2])
        worst = int(np.argmin(clearance))
        if clearance[worst] < cfg.minClearance:
            return PlanResult(PlanStatus.COLLISION, f'the planned path passes {clearance[worst]:.3f} m from an '
                              f'obstacle at NED ({traj.position[worst, 0]:.3f}, {traj.position[worst, 1]:.3f}), '
                              f'under minClearance = {cfg.minClearance} m', escapes=escapes, steps=budget.steps)
        status = PlanStatus.ESCAPED if escapes else PlanStatus.REACHED
        reason = (f'{len(q) - 1} segment(s), {len(traj)} points, {traj.duration:.2f} s, '
                  f'{len(escapes)} local-minimum escape(s)')
        return PlanResult(status, reason, traj, escapes, ends, steps=budget.steps)

    def _segment(self, seg, state, goal, samples, budget, escapes):
        """Plan one segment; returns (final state, 'reached' or the failure's reason)."""
        cfg = self.config
        occupied = self.analysis.labels > 0
        starts = []
        while True:
            state, outcome = run_potentials(state, goal, cfg, self._lookup, samples, budget)
            if outcome == 'reached':
                return settle(state, goal[3], cfg, samples, budget, hold_position=False)
            if outcome != 'stuck':
                return state, outcome
            here = np.array(state[:2])
            cell = cfg.navRatio * self.analysis.occupancy.resolution
            # Stalling again where an escape started: the submap was too small to get round the obstacle, so
            # each repetition doubles it, until it covers the whole map.
            repeats = sum(np.linalg.norm(here - s) < 2.0 * cell for s in starts)
            radius = cfg.navFuncRadius * 2.0 ** repeats
            if radius > 2.0 * self._map_extent:
                return state, (f'local minimum at NED ({here[0]:.3f}, {here[1]:.3f}) persists after escapes '
                               'over the whole map (goal too close to an obstacle?)')
            starts.append(here)
            try:
                plan = plan_escape(here, goal[:2], self.analysis.occupancy, occupied,
                                   dataclasses.replace(cfg, navFuncRadius=radius))
            except EscapeError as err:
                return state, f'no escape from the local minimum: {err}'
            state, outcome = follow_path(state, plan.polyline, goal, plan.final, cfg, samples, budget)
            escapes.append(Escape(seg, tuple(here), tuple(state[:2]), plan.polyline))
            if outcome != 'done':
                return state, outcome if 'bound' in outcome else 'the escape path could not be followed'
            error = math.dist(state[:3], goal[:3])
            if plan.final and error <= cfg.p_eps:
                return settle(state, goal[3], cfg, samples, budget, hold_position=True)

    def _hover(self, state, duration, samples):
        """Hover samples (zero velocity) for ``duration`` [s], spaced at most sampleTimeMax."""
        if duration <= 0:
            return
        n = int(math.ceil(duration / self.config.sample_times[2] - 1e-9))
        dt = duration / n
        for _ in range(n):
            samples.add(dt, state)


def _to_trajectory(samples):
    """TrajectoryArrays from the samples; a_k = (v_{k+1} - v_k) / dt_{k+1}, and 0 on the last point."""
    cols = samples.as_arrays()
    dt = cols['dt'].copy()
    position = np.stack([cols['x'], cols['y'], cols['z']], axis=1)
    velocity = np.stack([cols['vx'], cols['vy'], cols['vz']], axis=1)
    yaw_rate = cols['wz'].copy()
    acceleration = np.zeros_like(velocity)
    yaw_acc = np.zeros_like(yaw_rate)
    if len(dt) > 1:
        acceleration[:-1] = np.diff(velocity, axis=0) / dt[1:, None]
        yaw_acc[:-1] = np.diff(yaw_rate) / dt[1:]
    return TrajectoryArrays(dt=dt, position=position, yaw=wrap_angle(cols['yaw']), velocity=velocity,
                            yaw_rate=yaw_rate, acceleration=acceleration, yaw_acceleration=yaw_acc)
