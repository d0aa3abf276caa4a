"""Escape from a 3D local minimum (section 2.2 in 3D): a cubic submap, its navigation function, a polyline.

When the potentials stall, a cube of half side navFuncRadius centred on the UAV is cut from the voxel map at
cells of navResolution3D. A cell is blocked when one of its voxels is nearer than navEta to an obstacle (the
obstacles grown by navEta), or when its centre lies below the floor or above the ceiling by the same growth
(cut to the goal's own height, so that a goal near the ground stays in free space). The navigation function
(:class:`~quad_control.planning3d.navigation.NavigationFunc3D`) is built towards the goal's cell when the goal
lies in the submap and is reachable, otherwise towards the reachable face cell nearest the goal (the report's
rule in 3D); its descending path is shortened by line of sight on the same grid and starts at the UAV's
actual position. When the growth closes the UAV's own cell it is halved until it does not (down to none).
Coordinates are world NED [m].
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from quad_control.planning.escape import EscapeError, growth_steps, select_growth
from quad_control.planning3d.config import Planner3DConfig
from quad_control.planning3d.distance import DistanceFields3D
from quad_control.planning3d.navigation import NavigationFunc3D
from quad_control.types import BoolArray, FloatArray, IntArray

__all__ = ['EscapeError', 'EscapePlan3D', 'plan_escape3d']

UP = np.array([1.0, 1.0, -1.0])
"""(north, east, up) <-> NED."""


@dataclass
class EscapePlan3D:
    """A 3D escape path.

    Attributes
    ----------
    polyline : (M, 3) float
        NED vertices [m] from the UAV's position to the exit point.
    final : bool
        The exit point is the segment's goal.
    free : (a, b, c) bool
        The submap's free cells (axes north, east, up).
    lower : (3,) float
        (north, east, up) [m] of the submap's lowest corner.
    cell : float
        Cell edge [m].
    path_cells : (K, 3) int
        Cells of the descending path.
    """

    polyline: FloatArray
    final: bool
    free: BoolArray
    lower: FloatArray
    cell: float
    path_cells: IntArray


def plan_escape3d(position: npt.ArrayLike, goal: npt.ArrayLike, fields: DistanceFields3D, cfg: Planner3DConfig,
                  radius: float) -> EscapePlan3D:
    """Plan the escape from a local minimum at NED ``position`` towards NED ``goal`` (both (3,)).

    ``radius`` is the submap's half side [m] (navFuncRadius, doubled by the caller on repeated stalls).
    Raises :class:`EscapeError` when the UAV cannot get any closer to the goal through the submap.
    """
    vmap = fields.vmap
    res = vmap.resolution
    position = np.asarray(position, dtype=float)
    goal = np.asarray(goal, dtype=float)
    ratio = max(int(round(cfg.navResolution3D / res)), 1)
    cell = res * ratio
    p = np.asarray(position, dtype=float) * UP
    g = np.asarray(goal, dtype=float) * UP
    shape = np.array(vmap.shape)
    # The submap is aligned so that the UAV lies nearest the centre of its cell (to a voxel): a path that
    # stays level, or straight, then has its vertices at the UAV's own height and line instead of up to half
    # a cell off it (each such offset is a climb or a sidestep of the trajectory).
    n_half = max(int(np.ceil(radius / cell)), 1)
    lo = np.round((p - vmap.lower) / res - ratio * (n_half + 0.5)).astype(np.int64)
    lo = np.where(lo < 0, lo + ratio * ((-lo + ratio - 1) // ratio), lo)  # inside the map, same alignment
    counts = np.minimum(2 * n_half + 1, (shape - lo) // ratio)
    if np.any(counts < 1):
        raise EscapeError(f'the UAV at NED {np.round(position, 3).tolist()} is at the edge of the voxel map')
    lower = vmap.lower + lo * res
    edge = np.stack([lo == 0, lo + (counts + 1) * ratio > shape])  # (2, 3): low / high faces on the map edge
    sv = np.floor((p - lower) / cell).astype(int)
    start = (int(sv[0]), int(sv[1]), int(sv[2]))
    if not all(0 <= s < n for s, n in zip(start, counts, strict=True)):
        raise EscapeError(f'the UAV at NED {np.round(position, 3).tolist()} is outside its escape submap')
    goal_cell = tuple(int(v) for v in np.floor((g - lower) / cell))
    fine = tuple(slice(int(lo[a]), int(lo[a] + counts[a] * ratio)) for a in range(3))
    clearance = fields.clearance[fine].reshape(counts[0], ratio, counts[1], ratio, counts[2], ratio)
    least = clearance.min(axis=(1, 3, 5))
    heights = lower[2] + (np.arange(counts[2]) + 0.5) * cell
    goal_height = float(g[2])

    def blocked_of(grow: float) -> BoolArray:
        floor_grow = min(grow, max(goal_height - cfg.minAltitude, 0.0))
        ceiling_grow = min(grow, max(cfg.maxAltitude - goal_height, 0.0))
        outside = (heights < cfg.minAltitude + floor_grow) | (heights > cfg.maxAltitude - ceiling_grow)
        return (least < max(grow, 1e-9)) | outside[None, None, :]

    inside = all(0 <= c < n for c, n in zip(goal_cell, counts, strict=True))
    # 6-connected (scipy's default): the navigation function moves diagonally only when the move's whole
    # bounding box is free, which makes its reachable set exactly the face-connected component (with the
    # 26-connected one a target joined to the start only past an edge or a corner could not be reached: the
    # property test's seed 498363 raised 'cell (8, 7, 8) cannot reach the goal').
    free, target, final = select_growth(
        growth_steps(cfg.navEta, res), blocked_of, start, inside,
        lambda reachable: _target(reachable, goal_cell, g, lower, cell, edge),
        EscapeError(f'the UAV at NED {np.round(position, 3).tolist()} is inside an obstacle'))
    if target == start:
        if not final:
            raise EscapeError(f'no cell of the escape submap around NED {np.round(position, 3).tolist()} is '
                              f'closer to the goal {np.round(goal, 3).tolist()}')
        return EscapePlan3D(np.vstack([position, goal]), True, free, lower, cell,
                            np.array([start]))
    cells = NavigationFunc3D(free, target).path(start)
    centres = (lower + (cells + 0.5) * cell) * UP
    points = np.vstack([position, centres[1:-1], goal if final else centres[-1]])
    return EscapePlan3D(_shortcut(points, free, lower, cell), final, free, lower, cell, cells)


def _target(reachable: BoolArray, goal_cell: tuple[int, ...], goal: FloatArray, lower: FloatArray, cell: float,
            edge: BoolArray) -> tuple[tuple[int, int, int], bool]:
    """The navigation function's goal cell and whether it holds the segment's goal; ``edge`` (2, 3) tells which
    faces of the submap lie on the map's own edge (a face cell there leads nowhere)."""
    shape = reachable.shape
    inside = all(0 <= c < n for c, n in zip(goal_cell, shape, strict=True))
    if inside and reachable[goal_cell]:
        return (int(goal_cell[0]), int(goal_cell[1]), int(goal_cell[2])), True
    candidates = reachable.copy()
    if not inside:
        border = np.zeros_like(candidates)
        for axis in range(3):
            for side, index in ((0, 0), (1, -1)):
                if not edge[side, axis]:
                    sl = [slice(None)] * 3
                    sl[axis] = slice(index, index + 1) if index == 0 else slice(-1, None)
                    border[tuple(sl)] = True
        candidates &= border
    idx = np.argwhere(candidates)
    if not len(idx):
        raise EscapeError('no reachable cell on the faces of the escape submap')
    centres = lower + (idx + 0.5) * cell
    k = int(np.argmin(np.linalg.norm(centres - goal, axis=1)))
    return (int(idx[k, 0]), int(idx[k, 1]), int(idx[k, 2])), False


def _shortcut(points: FloatArray, free: BoolArray, lower: FloatArray, cell: float) -> FloatArray:
    """Greedy line-of-sight simplification of a NED polyline (M, 3) over the ``free`` grid (keeps both ends)."""
    grid = points * UP
    kept, i, last = [0], 0, len(points) - 1
    shape = np.array(free.shape)
    while i < last:  # bounded: i grows by at least one
        later = grid[i + 1:]
        n = int(np.ceil(np.max(np.linalg.norm(later - grid[i], axis=1)) / (0.25 * cell))) + 2
        t = np.linspace(0.0, 1.0, n)[None, :, None]
        samples = grid[i][None, None, :] + t * (later[:, None, :] - grid[i][None, None, :])
        c = np.floor((samples - lower) / cell).astype(np.int64)
        ok = np.all((c >= 0) & (c < shape), axis=-1)
        c = np.clip(c, 0, shape - 1)
        clear = np.all(ok & free[c[..., 0], c[..., 1], c[..., 2]], axis=1)
        clear[0] = True  # consecutive path vertices are neighbouring free cells
        i = i + 1 + int(np.nonzero(clear)[0].max())
        kept.append(i)
    return points[kept]
