"""Is the rest of a trajectory still safe on a map that has grown? (The explorer's test at every map update.)

The replanning policy of an unknown world (docs/ROS_API.md, Explorer): for the *route*, unknown cells are free
(the planner runs with ``unknownIsOccupied`` false, so it plans through unexplored space); for the *clearance
near the UAV*, unknown is occupied: the samples within ``near_distance`` of path length ahead of the UAV must lie
in known-free cells (except within ``clearance`` of the UAV itself, which its own sensor cannot see). Every
remaining sample must keep ``clearance`` from every occupied cell (value > 50, the planner's rule) and stay on
the map. Positions are world NED; the map is world ENU (x east = NED y, y north = NED x).
"""
from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from quad_control.mapping.occupancy import UNKNOWN, OccupancyMap
from quad_control.types import BoolArray, FloatArray, IntArray, Points

OCCUPIED_ABOVE = 50
"""A cell is occupied when its value exceeds this (as the planner takes it)."""


class Hazard(enum.Enum):
    """Why the rest of a trajectory is unsafe."""

    NONE = 'safe'
    OBSTACLE = 'too close to an occupied cell'
    UNKNOWN_AHEAD = 'unknown cell close ahead'
    OFF_MAP = 'leaves the map'


@dataclass(frozen=True)
class Verdict:
    """The outcome of :func:`check_remaining`.

    Attributes
    ----------
    hazard : :attr:`Hazard.NONE` when safe.
    index : the first unsafe sample (index into the whole trajectory), or None.
    clearance : least distance [m] of the remaining samples to an occupied cell (inf: none on the map).
    """

    hazard: Hazard
    index: int | None
    clearance: float

    @property
    def safe(self) -> bool:
        return self.hazard is Hazard.NONE

    def describe(self, positions: Points) -> str:
        """One line for the log."""
        if self.safe:
            return f'safe (clearance {self.clearance:.2f} m)'
        where = np.round(positions[self.index], 2).tolist() if self.index is not None else '?'
        return f'{self.hazard.value} at sample {self.index}, NED {where} (clearance {self.clearance:.2f} m)'


class ClearanceField:
    """Distances [m] from every cell centre to the nearest occupied cell's edge, for one map (computed once)."""

    def __init__(self, occupancy: OccupancyMap) -> None:
        self.map = occupancy
        occupied = occupancy.data > OCCUPIED_ABOVE
        res = occupancy.resolution
        if occupied.any():
            # Centre-to-centre distance minus half a cell: the distance to the occupied cell's near edge.
            self.distance = ndimage.distance_transform_edt(~occupied) * res - 0.5 * res
        else:
            self.distance = np.full(occupied.shape, np.inf)
        self.unknown = occupancy.data == UNKNOWN

    def cells(self, positions_ned: Points) -> tuple[IntArray, IntArray, BoolArray]:
        """(rows, cols, on_map) of NED positions (N, 3)."""
        ox, oy = self.map.origin[0], self.map.origin[1]
        res = self.map.resolution
        col = np.floor((positions_ned[:, 1] - ox) / res).astype(np.int64)
        row = np.floor((positions_ned[:, 0] - oy) / res).astype(np.int64)
        height, width = self.map.data.shape
        on_map = (col >= 0) & (col < width) & (row >= 0) & (row < height)
        return np.clip(row, 0, height - 1), np.clip(col, 0, width - 1), on_map


def check_remaining(positions: Points, start: int, field: ClearanceField, clearance: float,
                    near_distance: float, uav: FloatArray | None = None) -> Verdict:
    """Test the samples ``positions[start:]`` (N, 3) world NED of a trajectory against a map.

    Parameters
    ----------
    positions : (N, 3) the trajectory's positions, world NED [m].
    start : the sample the UAV is at now.
    field : the map's :class:`ClearanceField`.
    clearance : [m] least distance to an occupied cell (the vehicle's radius and a margin).
    near_distance : [m] path length ahead of ``start`` over which unknown cells are unsafe.
    uav : (3,) the UAV's position NED [m] (default: ``positions[start]``); unknown cells within ``clearance``
        of it are not held against the trajectory (the sensor's blind spot).

    Returns
    -------
    :class:`Verdict`: the first hazard along the remaining samples, in path order.
    """
    start = int(np.clip(start, 0, len(positions) - 1))
    rest = np.asarray(positions, dtype=float)[start:]
    rows, cols, on_map = field.cells(rest)
    distance = np.where(on_map, field.distance[rows, cols], -np.inf)
    least = float(distance[on_map].min()) if on_map.any() else float('inf')
    steps = np.linalg.norm(np.diff(rest[:, :2], axis=0), axis=1)
    along = np.concatenate([[0.0], np.cumsum(steps)])
    here = rest[0] if uav is None else np.asarray(uav, dtype=float)
    own = np.linalg.norm(rest[:, :2] - here[:2], axis=1) <= clearance
    unknown_ahead = on_map & field.unknown[rows, cols] & (along <= near_distance) & ~own
    hazards = ((~on_map, Hazard.OFF_MAP), (on_map & (distance < clearance), Hazard.OBSTACLE),
               (unknown_ahead, Hazard.UNKNOWN_AHEAD))
    first, found = len(rest), Hazard.NONE
    for mask, hazard in hazards:
        hits = np.flatnonzero(mask)
        if hits.size and hits[0] < first:
            first, found = int(hits[0]), hazard
    if found is Hazard.NONE:
        return Verdict(Hazard.NONE, None, least)
    return Verdict(found, start + first, least)


def progress_index(cumulative_time: FloatArray, elapsed: float) -> int:
    """The sample due at ``elapsed`` [s] after the trajectory started (``cumulative_time`` = cumsum of the
    samples' dt, (N,))."""
    due = int(np.searchsorted(cumulative_time, elapsed, side='right'))
    return min(len(cumulative_time) - 1, due)
