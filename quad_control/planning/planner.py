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
from __future__ import annotations

import dataclasses
import enum
import hashlib
import math
import time
from typing import Any
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from quad_control.frames import wrap_angle
from quad_control.mapping.analyzer import MapAnalysis, MapAnalyzer
from quad_control.mapping.occupancy import OccupancyMap
from quad_control.planning.config import PlannerConfig
from quad_control.planning.distance import DistanceFields, exact_clearance
from quad_control.planning.escape import EscapeError, plan_escape
from quad_control.planning.field_lookup import FieldLookup, LeftMap
from quad_control.planning.follower import follow_path
from quad_control.planning.integrator import run_potentials
from quad_control.planning.kinematics import Budget, Samples, State, at_rest, settle
from quad_control.planning.outcome import Segment
from quad_control.planning.trajectory import TrajectoryArrays

FloatArray = npt.NDArray[np.float64]

YAW_LIMIT = 2.0 * math.pi
"""Largest |yaw| [rad] of a requested pose: every heading has a value in [-2 pi, 2 pi], and far larger values
lose the precision a yaw error needs (yaw 1e300 never converges)."""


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
    """One local-minimum escape: segment index, NED (north, east) start/end of the escape path [m], its polyline
    (M, 2) and its flight time [s]."""

    segment: int
    start: tuple[float, float]
    end: tuple[float, float]
    polyline: FloatArray
    duration: float = 0.0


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
    escapes: list[Escape] = field(default_factory=list)
    segment_ends: list[int] = field(default_factory=list)
    plan_time: float = 0.0
    steps: int = 0

    @property
    def ok(self) -> bool:
        return self.status in (PlanStatus.REACHED, PlanStatus.ESCAPED)


class BadRequest(ValueError):
    """A request the planner refuses (message = reason)."""

    def __init__(self, reason: str, status: PlanStatus = PlanStatus.BAD_REQUEST) -> None:
        super().__init__(reason)
        self.status = status


class APPlanner2D:
    """The artificial-potential planner on a 2D occupancy map (the report's APPlanner2D node, without ROS).

    Parameters
    ----------
    config : PlannerConfig
    clock : callable
        Monotonic clock [s] for the maxPlanTime bound (injectable).
    vehicle_radius : float or None
        Horizontal extent of the vehicle [m] (rotor tips from the centre); None reads it from the vehicle model
        (:attr:`quad_control.vehicle.VehicleModel.radius`, the URDF). The clearance bound is
        ``max(minClearance, vehicle_radius + clearanceMargin)``.
    """

    def __init__(self, config: PlannerConfig, clock: Callable[[], float] = time.perf_counter,
                 vehicle_radius: float | None = None) -> None:
        if vehicle_radius is None:
            from quad_control.vehicle import load_vehicle
            vehicle_radius = load_vehicle().radius
        if not (math.isfinite(vehicle_radius) and vehicle_radius >= 0):
            raise ValueError(f'vehicle radius must be finite and >= 0, got {vehicle_radius}')
        self.config = config
        self.clock = clock
        self.vehicle_radius = float(vehicle_radius)
        self.clearance_bound = max(config.minClearance, self.vehicle_radius + config.clearanceMargin)
        """Least distance [m] from the planned centre to an occupied cell, for waypoints and plans alike."""
        self.analysis: MapAnalysis | None = None
        self._map_key: tuple[Any, ...] | None = None
        self._lookup: FieldLookup | None = None
        self._free_components: npt.NDArray[np.int32] | None = None
        self._map_extent = 0.0

    @property
    def has_map(self) -> bool:
        return self.analysis is not None

    def set_map(self, occupancy: OccupancyMap) -> MapAnalysis:
        """Analyse ``occupancy`` (ENU OccupancyMap) unless it equals the map already analysed.

        With ``unknownIsOccupied`` the unknown cells (-1) are analysed as occupied (100).
        """
        data = np.ascontiguousarray(occupancy.data, dtype=np.int8)
        key = (hashlib.sha1(data.tobytes()).hexdigest(), data.shape, float(occupancy.resolution),
               tuple(float(v) for v in occupancy.origin))
        if key == self._map_key and self.analysis is not None:
            return self.analysis
        if data.ndim != 2 or data.shape[0] < 2 or data.shape[1] < 2:
            raise BadRequest(f'map must have at least 2 x 2 cells, got {data.shape}')
        if not occupancy.resolution > 0 or not math.isfinite(occupancy.resolution):
            raise BadRequest(f'map resolution must be positive, got {occupancy.resolution}')
        if not all(math.isfinite(float(v)) for v in occupancy.origin):
            raise BadRequest(f'map origin must be finite, got {tuple(occupancy.origin)}')
        if abs(occupancy.origin[2]) > 1e-9:
            raise BadRequest(f'map origin yaw must be 0 (rotated maps are not supported), got {occupancy.origin[2]}')
        cfg = self.config
        if cfg.unknownIsOccupied and np.any(data < 0):
            occupancy = dataclasses.replace(occupancy, data=np.where(data < 0, np.int8(100), data))
        analysis = MapAnalyzer().analyze(occupancy)
        try:
            fields = DistanceFields(analysis, cfg.etaWall, cfg.etaObst)
        except ValueError as err:  # too many obstacles for the per-cell bit sets
            raise BadRequest(f'map refused: {err}') from None
        self._lookup = FieldLookup(fields, cfg.kr, cfg.gamma)
        # Free space is 4-connected: no passage between two occupied cells that touch at a corner.
        self._free_components, _ = ndimage.label(analysis.labels == 0)
        self.analysis, self._map_key = analysis, key
        self._map_extent = max(data.shape) * float(occupancy.resolution)
        return analysis

    @property
    def fields(self) -> DistanceFields | None:
        """The :class:`DistanceFields` of the current map (None before a map)."""
        return self._lookup.fields if self._lookup else None

    def plan(self, waypoints: npt.ArrayLike, steady_times: Sequence[float] | npt.ArrayLike = (),
             occupancy: OccupancyMap | None = None) -> PlanResult:
        """Plan a trajectory through ``waypoints``.

        Parameters
        ----------
        waypoints : (N, 4) array
            Poses (x, y, z, yaw) in world NED [m, rad], N >= 2; -maxAltitude <= z <= 0 (NED z = 0 is the
            ground), |yaw| <= 2 pi, each at least the clearance bound from every occupied cell.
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

    def check(self, waypoints: npt.ArrayLike, steady_times: Sequence[float] | npt.ArrayLike = (),
              occupancy: OccupancyMap | None = None) -> None:
        """Raise :class:`BadRequest` (with its status) for a request that :meth:`plan` would refuse, without
        planning it (the Manager checks a mission and a goal against the map before anything flies)."""
        if occupancy is not None and occupancy.data.size:
            self.set_map(occupancy)
        self._validate(waypoints, steady_times)

    def _validate(self, waypoints: npt.ArrayLike,
                  steady_times: Sequence[float] | npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        if not self.has_map:
            raise BadRequest('no map yet: send a PlanRequest with a map first', PlanStatus.NO_MAP)
        try:
            q = np.asarray(waypoints, dtype=float)
            steady = np.asarray(list(np.ravel(steady_times)), dtype=float).reshape(-1)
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
        above = np.nonzero(q[:, 2] < -self.config.maxAltitude)[0]
        if len(above):
            raise BadRequest(f'pose {int(above[0])} is above the ceiling: NED z = {q[above[0], 2]} < '
                             f'-maxAltitude = {-self.config.maxAltitude} m')
        turned = np.nonzero(np.abs(q[:, 3]) > YAW_LIMIT)[0]
        if len(turned):
            raise BadRequest(f'pose {int(turned[0])} has yaw {q[turned[0], 3]} rad outside [-2 pi, 2 pi]')
        steady = np.concatenate([steady, np.zeros(len(q) - len(steady))])
        self._check_size(q, steady)
        self._check_placement(q)
        return q, steady

    def _check_size(self, q: FloatArray, steady: FloatArray) -> None:
        """Refuse a request whose plan would exceed maxPoints, from a lower bound on its points.

        Hover samples are exact (spaced at most sampleTimeMax); a segment of length d takes at least
        max(d / maxVel_p, 2 sqrt(d / maxAcc)) seconds (accelerating then braking), sampled at most sampleTimeMax.
        """
        cfg = self.config
        t_max = cfg.sample_times[2]
        hover = int(np.sum(np.ceil(steady[:len(q) - 1] / t_max - 1e-9)))
        d = np.linalg.norm(np.diff(q[:, :3], axis=0), axis=1)
        travel_time = 2.0 * np.sqrt(d / cfg.maxAcc)
        if cfg.maxVel_p > 0:
            travel_time = np.maximum(travel_time, d / cfg.maxVel_p)
        travel = int(np.sum(np.floor(travel_time / t_max)))
        if 1 + hover + travel > cfg.maxPoints:
            raise BadRequest(f'the plan would hold at least {1 + hover + travel} points ({hover} hovering, '
                             f'{travel} travelling), over maxPoints = {cfg.maxPoints}')

    def _check_placement(self, q: FloatArray) -> None:
        """Refuse poses off the map, inside or too near an obstacle, or not connected to pose 0 through free cells."""
        assert self.analysis is not None and self._free_components is not None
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
        if self.analysis.obstacles:
            clearance = self._clearance(q[:, :2])
            near = np.nonzero(clearance < self.clearance_bound)[0]
            if len(near):
                k = int(near[0])
                raise BadRequest(f'pose {k} at NED ({q[k, 0]:.3f}, {q[k, 1]:.3f}) is {clearance[k]:.3f} m from an '
                                 f'obstacle, under the clearance bound {self._bound_text()}')
        components = self._free_components[rc[:, 0], rc[:, 1]]
        for k in range(1, len(q)):
            if components[k] != components[0]:
                raise BadRequest(f'pose {k} at NED ({q[k, 0]:.3f}, {q[k, 1]:.3f}) cannot be reached from pose 0: '
                                 'no free path connects them', PlanStatus.UNREACHABLE)

    def _bound_text(self) -> str:
        cfg = self.config
        return (f'{self.clearance_bound:.3f} m (vehicle radius {self.vehicle_radius:.3f} m + clearanceMargin '
                f'{cfg.clearanceMargin} m, at least minClearance {cfg.minClearance} m)')

    def _plan_segments(self, q: FloatArray, steady: FloatArray) -> PlanResult:
        """Plan every segment from pose 0 at rest (APPlanner3D shares this, through the hooks below)."""
        cfg = self.config
        samples = Samples()
        budget = Budget(cfg.maxSteps, cfg.maxPlanTime, self.clock)
        state: State = at_rest(q[0, 0], q[0, 1], q[0, 2], q[0, 3])
        samples.add(0.0, state)
        escapes: list[Any] = []
        ends: list[int] = []
        for seg in range(len(q) - 1):
            goal = (float(q[seg + 1, 0]), float(q[seg + 1, 1]), float(q[seg + 1, 2]), float(q[seg + 1, 3]))
            where = f'segment {seg} (to NED {np.round(goal, 3).tolist()})'
            try:
                state, outcome, detail = self._segment(seg, state, goal, samples, budget, escapes)
            except LeftMap as err:
                return PlanResult(PlanStatus.LEFT_MAP, f'segment {seg}: {err}', escapes=escapes, steps=budget.steps)
            if outcome is not Segment.REACHED:
                status = PlanStatus.TIMED_OUT if outcome.bounded else PlanStatus.STUCK
                text = outcome.value + (f' ({detail})' if detail else '')
                if outcome is Segment.STEP_BOUND:
                    text += f' (maxSteps = {budget.max_steps})'
                return PlanResult(status, f'{where}: {text}', escapes=escapes, steps=budget.steps)
            ends.append(len(samples) - 1)
            self._hover(state, float(steady[seg]), samples)
            if len(samples) > cfg.maxPoints:
                return PlanResult(PlanStatus.TIMED_OUT, f'{where}: the plan holds {len(samples)} points, over '
                                  f'maxPoints = {cfg.maxPoints}', escapes=escapes, steps=budget.steps)
        traj = _to_trajectory(samples)
        refusal, detail = self._check_plan(traj)
        if refusal:
            return PlanResult(PlanStatus.COLLISION, refusal, escapes=escapes, steps=budget.steps)
        status = PlanStatus.ESCAPED if escapes else PlanStatus.REACHED
        reason = (f'{len(q) - 1} segment(s), {len(traj)} points, {traj.duration:.2f} s{detail}, '
                  f'{len(escapes)} local-minimum escape(s)' + self._escapes_text(escapes))
        return PlanResult(status, reason, traj, escapes, ends, steps=budget.steps)

    def _check_plan(self, traj: TrajectoryArrays) -> tuple[str, str]:
        """(refusal, detail): why the planned path is refused ('' when it is not: its clearance bound), and a
        detail for the summary."""
        worst, distance = self._closest_approach(traj.position[:, :2])
        if distance < self.clearance_bound:
            return (f'the planned path passes {distance:.3f} m from an obstacle at NED ({traj.position[worst, 0]:.3f}, '
                    f'{traj.position[worst, 1]:.3f}), under the clearance bound {self._bound_text()}'), ''
        return '', ''

    def _escapes_text(self, escapes: list[Any]) -> str:
        """What the summary says of the escapes beyond their number (nothing in 2D)."""
        return ''

    def _clearance(self, points: FloatArray) -> FloatArray:
        """Distance [m] from NED points (N, 2) to the nearest occupied cell: exact wherever it matters.

        The bilinear clearance field differs from the exact distance by at most a cell diagonal (the distance
        is 1-Lipschitz), so only the points it puts within bound + 1.5 cells are measured exactly (the others
        keep the field's value, which is beyond the bound either way).
        """
        assert self._lookup is not None and self.analysis is not None
        clearance = self._lookup.fields.clearance_at(points)
        if not self.analysis.obstacles:
            return np.full(len(points), math.inf)
        candidates = np.nonzero(clearance < self.clearance_bound + 1.5 * self._lookup.fields.resolution)[0]
        if len(candidates):
            clearance[candidates] = exact_clearance(points[candidates], self.analysis).min(axis=1)
        return clearance

    def _closest_approach(self, points: FloatArray) -> tuple[int, float]:
        """(index, distance [m]) of the point (N, 2) NED nearest an occupied cell (see :meth:`_clearance`)."""
        clearance = self._clearance(points)
        k = int(np.argmin(clearance))
        return k, float(clearance[k])

    def _segment(self, seg: int, state: State, goal: tuple[float, float, float, float], samples: Samples,
                 budget: Budget, escapes: list[Any]) -> tuple[State, Segment, str]:
        """Plan one segment; returns (final state, its :class:`Segment` outcome, a detail for a failure).

        The potentials (:meth:`_potentials`) until reached; a stall escapes along a navigation-function path
        (:meth:`_escape_path`, flown by :func:`~quad_control.planning.follower.follow_path`) and hands back to
        the potentials. APPlanner3D overrides the hooks, not this loop.
        """
        cfg = self.config
        dims = self._dims
        starts: list[FloatArray] = []
        cell = self._escape_cell()
        for _ in range(10_000):  # bounded: each pass ends, escapes (the radius doubles on repeats) or fails
            state, outcome = self._potentials(state, goal, samples, budget)
            if outcome is Segment.REACHED:
                return settle(state, goal[3], cfg, samples, budget, hold_position=False) + ('',)
            if outcome is not Segment.STUCK:
                return state, outcome, ''
            here = np.array(state[:dims])
            # Stalling again where an escape started: the submap was too small to get round the obstacle, so
            # each repetition doubles it, until it covers the whole map.
            repeats = sum(bool(np.linalg.norm(here - s) < 2.0 * cell) for s in starts)
            radius = cfg.navFuncRadius * 2.0 ** repeats
            if radius > 2.0 * self._map_extent:
                return state, Segment.MINIMUM_PERSISTS, (f'at NED {_point_text(here)}; goal too close to an '
                                                         'obstacle?')
            starts.append(here)
            try:
                polyline, final = self._escape_path(here, goal, radius)
            except EscapeError as err:
                return state, Segment.NO_ESCAPE, str(err)
            first = len(samples)
            state, outcome = follow_path(state, polyline, goal, final, cfg, samples, budget)
            duration = float(np.sum(samples.column('dt', first)))
            escapes.append(self._escape_entry(seg, here, state, polyline, duration))
            if outcome is not Segment.DONE:
                return state, outcome, ''
            if final and math.dist(state[:3], goal[:3]) <= cfg.p_eps:
                return settle(state, goal[3], cfg, samples, budget, hold_position=True) + ('',)
        return state, Segment.MINIMUM_PERSISTS, 'escape bound reached'

    _dims = 2
    """Coordinates of an escape's start: (north, east) in 2D."""

    def _potentials(self, state: State, goal: tuple[float, float, float, float], samples: Samples,
                    budget: Budget) -> tuple[State, Segment]:
        """The potentials (2.1)-(2.3) from ``state`` until reached or stuck (the 2D map's fields)."""
        assert self._lookup is not None
        return run_potentials(state, goal, self.config, self._lookup, samples, budget)

    def _escape_cell(self) -> float:
        """Cell edge [m] of the escape submap (two stalls nearer than two cells are the same minimum)."""
        assert self.analysis is not None
        return self.config.navRatio * self.analysis.occupancy.resolution

    def _escape_path(self, here: FloatArray, goal: tuple[float, float, float, float],
                     radius: float) -> tuple[FloatArray, bool]:
        """(polyline (M, 2) NED, final) of the escape from ``here`` (2,) with a submap of half side ``radius``."""
        assert self.analysis is not None
        plan = plan_escape(here, goal[:2], self.analysis.occupancy, self.analysis.labels > 0,
                           dataclasses.replace(self.config, navFuncRadius=radius))
        return plan.polyline, plan.final

    def _escape_entry(self, seg: int, here: FloatArray, state: State, polyline: FloatArray,
                      duration: float) -> Escape:
        return Escape(seg, (float(here[0]), float(here[1])), (state[0], state[1]), polyline, duration)

    def _hover(self, state: State, duration: float, samples: Samples) -> None:
        """Hover samples (zero velocity) for ``duration`` [s], spaced at most sampleTimeMax."""
        if duration <= 0:
            return
        n = int(math.ceil(duration / self.config.sample_times[2] - 1e-9))
        dt = duration / n
        for _ in range(n):
            samples.add(dt, state)


def _point_text(point: FloatArray) -> str:
    """A NED point (2,) or (3,) as the messages write it: (north, east[, down]) to the mm."""
    return '(' + ', '.join(f'{float(v):.3f}' for v in point) + ')'


def _to_trajectory(samples: Samples) -> TrajectoryArrays:
    """TrajectoryArrays from the samples (their accelerations are those at the sample times: the acceleration
    is piecewise linear, a_{k+1} - a_k = dt_{k+1} j_k)."""
    cols = samples.as_arrays()
    dt = cols['dt'].copy()
    position = np.stack([cols['x'], cols['y'], cols['z']], axis=1)
    velocity = np.stack([cols['vx'], cols['vy'], cols['vz']], axis=1)
    acceleration = np.stack([cols['ax'], cols['ay'], cols['az']], axis=1)
    return TrajectoryArrays(dt=dt, position=position, yaw=wrap_angle(cols['yaw']), velocity=velocity,
                            yaw_rate=cols['wz'].copy(), acceleration=acceleration,
                            yaw_acceleration=cols['aw'].copy())
