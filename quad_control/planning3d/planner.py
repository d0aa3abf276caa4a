"""APPlanner3D core: waypoints -> trajectory by artificial potentials over a 3D voxel map (octomap).

The 2D planner's structure (:class:`~quad_control.planning.planner.APPlanner2D`, whose request checks,
statuses, budget and hover it inherits), with the obstacles in three dimensions: the map is the .bt written by
buildOcto as a voxel grid (:mod:`quad_control.planning3d.octree`), its obstacles the 26-connected occupied
regions (:mod:`quad_control.planning3d.voxels`), each with an exact 3D distance field and gradient computed
once per map (:mod:`quad_control.planning3d.distance`); segments integrate the potentials (2.1)-(2.3) in 3D
with the floor and the ceiling as planes, and escape local minima by a 3D navigation function
(:mod:`quad_control.planning3d.escape`). The inner loop is the 2D planner's: the segment loop
(``APPlanner2D._segment``, through the hooks ``_potentials``, ``_escape_path``, ...), the potentials loop
(:func:`quad_control.planning.integrator.run_potentials`, 3D fields), the escape follower
(:func:`quad_control.planning.follower.follow_path`, 3D polylines) and the jerk-limited kinematics
(:mod:`quad_control.planning.kinematics`): the same speed, acceleration and jerk bounds. The request's 2D
map, if any, is not used: the voxel map is the world's octomap.
"""
from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from quad_control.mapping.occupancy import OccupancyMap
from quad_control.planning.integrator import run_potentials
from quad_control.planning.kinematics import Budget, Samples, State
from quad_control.planning.outcome import Segment
from quad_control.planning.planner import APPlanner2D, BadRequest, PlanResult, PlanStatus
from quad_control.planning.trajectory import TrajectoryArrays
from quad_control.planning3d.config import Planner3DConfig
from quad_control.planning3d.distance import DistanceFields3D
from quad_control.planning3d.escape import plan_escape3d
from quad_control.planning3d.lookup import FieldLookup3D, Planes
from quad_control.planning3d.octree import OctreeVoxels, read_voxels
from quad_control.planning3d.voxels import VoxelMap, voxel_map
from quad_control.types import FloatArray

__all__ = ['APPlanner3D', 'Escape3D', 'PlanResult', 'PlanStatus']


@dataclass
class Escape3D:
    """One 3D local-minimum escape: segment, NED start/end [m], the polyline (M, 3) and its flight time [s]."""

    segment: int
    start: tuple[float, float, float]
    end: tuple[float, float, float]
    polyline: FloatArray
    duration: float


@dataclass
class MapTimings:
    """Wall time [s] of each phase of loading a voxel map."""

    read: float = 0.0
    label: float = 0.0
    fields: float = 0.0
    extra: dict[str, float] = field(default_factory=dict)

    @property
    def total(self) -> float:
        return self.read + self.label + self.fields


class APPlanner3D(APPlanner2D):
    """The artificial-potential planner over a 3D voxel map.

    Parameters
    ----------
    config : Planner3DConfig
    clock : callable
        Monotonic clock [s] (maxPlanTime bound; injectable).
    vehicle_radius : float or None
        Rotor-tip radius [m]; None reads it from the vehicle model. The clearance bound, in 3D, is
        ``max(minClearance, vehicle_radius + clearanceMargin)`` from the centre to any occupied voxel.
    """

    config: Planner3DConfig

    def __init__(self, config: Planner3DConfig, clock: Callable[[], float] = time.perf_counter,
                 vehicle_radius: float | None = None) -> None:
        super().__init__(config, clock, vehicle_radius)
        self.vmap: VoxelMap | None = None
        self.fields3d: DistanceFields3D | None = None
        self.lookup3d: FieldLookup3D | None = None
        self._free3d: npt.NDArray[np.int32] | None = None
        self.timings = MapTimings()

    @property
    def has_map(self) -> bool:
        return self.fields3d is not None

    def load_octomap(self, path: str | None = None) -> VoxelMap:
        """Read the .bt at ``path`` (default: the config's octomap_file or world) and analyse it.

        Raises :class:`quad_control.mapping.projection.OctreeReadError` naming the file.
        """
        start = self.clock()
        voxels = read_voxels(path or self.config.octomap_path)
        read = self.clock() - start
        vmap = self.set_voxels(voxels)
        self.timings.read = read
        return vmap

    def set_voxels(self, voxels: OctreeVoxels) -> VoxelMap:
        """Label the obstacles of ``voxels`` and compute their distance fields (once per map)."""
        cfg = self.config
        t0 = self.clock()
        vmap = voxel_map(voxels, cfg.unknownIsOccupied)
        t1 = self.clock()
        try:
            fields = DistanceFields3D(vmap, cfg.etaWall, cfg.etaObst)
        except ValueError as err:
            raise BadRequest(f'voxel map refused: {err}') from None
        # Free space is 6-connected (no passage between voxels that touch at an edge or a corner only) and lies
        # between the floor and the ceiling: a way over a wall's top above maxAltitude is no way.
        heights = vmap.lower[2] + (np.arange(vmap.shape[2]) + 0.5) * vmap.resolution
        half = 0.5 * vmap.resolution
        between = (heights >= cfg.minAltitude - half) & (heights <= cfg.maxAltitude + half)
        self._free3d, _ = ndimage.label(~vmap.occupied & between[None, None, :])
        t2 = self.clock()
        self.vmap, self.fields3d = vmap, fields
        self.lookup3d = FieldLookup3D(fields, cfg.kr, cfg.gamma)
        self.timings = MapTimings(0.0, t1 - t0, t2 - t1)
        self._map_extent = float(max(vmap.shape) * vmap.resolution)
        return vmap

    def set_map(self, occupancy: OccupancyMap) -> None:  # type: ignore[override]
        """The 2D map of a request is not used (the voxel map is the world's octomap)."""

    def plan(self, waypoints: npt.ArrayLike, steady_times: Sequence[float] | npt.ArrayLike = (),
             occupancy: OccupancyMap | None = None) -> PlanResult:
        """Plan a trajectory through ``waypoints`` (N, 4) NED poses, as :meth:`APPlanner2D.plan`, in 3D.

        ``occupancy`` is accepted for the interface's sake and ignored. Poses must lie between minAltitude
        and maxAltitude above the ground, inside the voxel map, at least the clearance bound from every
        occupied voxel and connected to pose 0 through free voxels.
        """
        return super().plan(waypoints, steady_times, None)

    def _check_placement(self, q: FloatArray) -> None:
        """Refuse poses off the voxel map, below the floor, inside or near an obstacle, or not connected."""
        assert self.vmap is not None and self.fields3d is not None and self._free3d is not None
        vmap, cfg = self.vmap, self.config
        low = np.nonzero(-q[:, 2] < cfg.minAltitude - 1e-6)[0]
        if len(low):
            k = int(low[0])
            raise BadRequest(f'pose {k} is below the floor: height {-q[k, 2]:.3f} m < minAltitude '
                             f'{cfg.minAltitude} m')
        grid = q[:, :3] * np.array([1.0, 1.0, -1.0])
        lo = vmap.lower + 0.5 * vmap.resolution
        hi = vmap.upper - 0.5 * vmap.resolution
        # A pose on the ground (height 0) lies on the lowest voxels' lower face: allowed at height >= lower.
        lo = np.array([lo[0], lo[1], vmap.lower[2]])
        for k in range(len(q)):
            if not (np.all(grid[k] >= lo) and np.all(grid[k] < hi)):
                raise BadRequest(f'pose {k} at NED {np.round(q[k, :3], 3).tolist()} is off the voxel map '
                                 f'(north, east, height in {np.round(lo, 2).tolist()} .. {np.round(hi, 2).tolist()})')
        index = np.minimum(vmap.index_of(q[:, :3]), np.array(vmap.shape) - 1)
        index = np.maximum(index, 0)
        for k in range(len(q)):
            if vmap.occupied[tuple(index[k])]:
                raise BadRequest(f'pose {k} at NED {np.round(q[k, :3], 3).tolist()} is inside an obstacle')
        clearance = self.fields3d.exact_clearance(q[:, :3])
        near = np.nonzero(clearance < self.clearance_bound)[0]
        if len(near):
            k = int(near[0])
            raise BadRequest(f'pose {k} at NED {np.round(q[k, :3], 3).tolist()} is {clearance[k]:.3f} m from '
                             f'an obstacle, under the clearance bound {self._bound_text()}')
        components = self._free3d[index[:, 0], index[:, 1], index[:, 2]]
        for k in range(1, len(q)):
            if components[k] != components[0]:
                raise BadRequest(f'pose {k} at NED {np.round(q[k, :3], 3).tolist()} cannot be reached from '
                                 'pose 0: no free path connects them', PlanStatus.UNREACHABLE)

    def clearance3d(self, points: FloatArray) -> FloatArray:
        """Distance [m] from NED points (N, 3) to the nearest occupied voxel: exact wherever it matters.

        The trilinear clearance differs from the exact distance by at most a voxel diagonal, so only the
        points it puts within bound + 2 voxels are measured exactly.
        """
        assert self.fields3d is not None
        f = self.fields3d
        clearance = f.clearance_at(points)
        candidates = np.nonzero(clearance < self.clearance_bound + 2.0 * f.resolution)[0]
        if len(candidates):
            clearance[candidates] = f.exact_clearance(points[candidates])
        return clearance

    _dims = 3
    """Coordinates of an escape's start: NED (north, east, down)."""

    def _check_plan(self, traj: TrajectoryArrays) -> tuple[str, str]:
        """Refuse a path nearer an occupied voxel than the clearance bound; the detail is its least clearance."""
        clearance = self.clearance3d(traj.position)
        worst = int(np.argmin(clearance))
        if clearance[worst] < self.clearance_bound:
            return (f'the planned path passes {clearance[worst]:.3f} m from an obstacle at NED '
                    f'{np.round(traj.position[worst], 3).tolist()}, under the clearance bound {self._bound_text()}'), ''
        return '', f', least clearance {float(clearance[worst]):.3f} m'

    def _escapes_text(self, escapes: list[Any]) -> str:
        if not escapes:
            return ''
        return ' (' + '; '.join(f'segment {e.segment} at NED {np.round(e.start, 2).tolist()}, {e.duration:.1f} s'
                                for e in escapes) + ')'

    def _potentials(self, state: State, goal: tuple[float, float, float, float], samples: Samples,
                    budget: Budget) -> tuple[State, Segment]:
        """The 3D potentials (2.1)-(2.3), the floor and the ceiling cut to the goal's height."""
        assert self.lookup3d is not None
        return run_potentials(state, goal, self.config, self.lookup3d, samples, budget,
                              Planes.for_goal(self.config, goal[2]))

    def _escape_cell(self) -> float:
        assert self.fields3d is not None
        return max(self.config.navResolution3D, self.fields3d.resolution)

    def _escape_path(self, here: FloatArray, goal: tuple[float, float, float, float],
                     radius: float) -> tuple[FloatArray, bool]:
        """(polyline (M, 3) NED, final) of the 3D escape from ``here`` (3,)."""
        assert self.fields3d is not None
        plan = plan_escape3d(here, goal[:3], self.fields3d, self.config, radius)
        return plan.polyline, plan.final

    def _escape_entry(self, seg: int, here: FloatArray, state: State,  # type: ignore[override]
                      polyline: FloatArray, duration: float) -> Escape3D:
        return Escape3D(seg, (float(here[0]), float(here[1]), float(here[2])), (state[0], state[1], state[2]),
                        polyline, duration)
