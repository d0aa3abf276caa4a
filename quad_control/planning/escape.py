"""Escape from a local minimum (section 2.2): submap, navigation function, and a smoothable escape polyline.

When the potentials stall, a square submap of half side navFuncRadius centred on the UAV is cut from the
occupancy grid at navRatio times its resolution. A submap cell is blocked when any grid cell inside it is
closer than navEta to an occupied cell (the obstacles grown by navEta). The navigation function
(:class:`NavigationFunc`) is built towards the goal's cell when the goal lies in the submap and is reachable,
otherwise towards the reachable border cell nearest the goal (the report). Its descending cell path is
shortened by line of sight on the same blocked grid, giving a polyline from the UAV's actual position (not
the centre of its cell: no jump) that :func:`quad_control.planning.follower.follow_path` flies with bounded
acceleration. Coordinates are world NED (north, east) [m]; the grid is ENU with row = north, col = east.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from quad_control.mapping.occupancy import OccupancyMap
from quad_control.planning.arrays import BoolArray, FloatArray, IntArray
from quad_control.planning.config import PlannerConfig
from quad_control.planning.navigation import NavigationFunc


class EscapeError(RuntimeError):
    """No escape path exists from this local minimum (the message says why)."""


@dataclass
class EscapePlan:
    """An escape path.

    Attributes
    ----------
    polyline : (M, 2) float
        NED (north, east) vertices [m] from the UAV's position to the exit point.
    final : bool
        The exit point is the segment's goal itself.
    free : (h, w) bool
        The submap's free cells (row = north).
    origin : (float, float)
        NED (north, east) of the submap's lower-left corner [m].
    cell : float
        Submap cell size [m].
    path_cells : (K, 2) int
        Cells of the navigation function's descending path.
    """

    polyline: FloatArray
    final: bool
    free: BoolArray
    origin: tuple[float, float]
    cell: float
    path_cells: IntArray


def _blocked_grid(occupied: BoolArray, res: float, r_lo: int, c_lo: int, rows: int, cols: int, ratio: int,
                  grow: float) -> BoolArray:
    """(rows, cols) bool: submap cells with a grid cell nearer than ``grow`` [m] to an occupied square."""
    h, w = occupied.shape
    margin = int(np.ceil(grow / res)) + 1
    r0, r1 = max(r_lo - margin, 0), min(r_lo + rows * ratio + margin, h)
    c0, c1 = max(c_lo - margin, 0), min(c_lo + cols * ratio + margin, w)
    crop = occupied[r0:r1, c0:c1]
    # Centre-to-centre distance minus half a cell = distance to the nearest occupied square (axis-aligned).
    dist = ndimage.distance_transform_edt(~crop) * res - 0.5 * res
    near = np.where(crop, True, dist < grow)
    fine = near[r_lo - r0:r_lo - r0 + rows * ratio, c_lo - c0:c_lo - c0 + cols * ratio]
    return fine.reshape(rows, ratio, cols, ratio).any(axis=(1, 3))


def plan_escape(position: npt.ArrayLike, goal: npt.ArrayLike, occupancy: OccupancyMap, occupied: BoolArray,
                cfg: PlannerConfig) -> EscapePlan:
    """Plan the escape from a local minimum at ``position`` towards ``goal``.

    Parameters
    ----------
    position, goal : (2,) array
        NED (north, east) [m] of the UAV and of the segment's goal.
    occupancy : OccupancyMap
        The map (ENU grid, for its geometry).
    occupied : (H, W) bool
        Occupied cells of the map.
    cfg : PlannerConfig
        navFuncRadius, navRatio, navEta are used.

    Returns
    -------
    EscapePlan

    Raises
    ------
    EscapeError
        When the UAV cannot get any closer to the goal through the submap.
    """
    res = float(occupancy.resolution)
    ratio = int(cfg.navRatio)
    cell = res * ratio
    north0, east0 = occupancy.origin[1], occupancy.origin[0]
    h, w = occupied.shape
    position = np.asarray(position, dtype=float)
    goal = np.asarray(goal, dtype=float)
    r_lo = max(int(np.floor((position[0] - cfg.navFuncRadius - north0) / res)), 0)
    c_lo = max(int(np.floor((position[1] - cfg.navFuncRadius - east0) / res)), 0)
    n_side = max(int(np.ceil(2.0 * cfg.navFuncRadius / cell)), 3)
    rows, cols = min(n_side, (h - r_lo) // ratio), min(n_side, (w - c_lo) // ratio)
    origin = (north0 + r_lo * res, east0 + c_lo * res)
    map_edge = (r_lo == 0, r_lo + (rows + 1) * ratio > h, c_lo == 0, c_lo + (cols + 1) * ratio > w)

    def cell_of(p: FloatArray) -> tuple[int, int]:
        return int(np.floor((p[0] - origin[0]) / cell)), int(np.floor((p[1] - origin[1]) / cell))

    start = cell_of(position)
    if not (0 <= start[0] < rows and 0 <= start[1] < cols):
        raise EscapeError(f'the UAV at NED {position.round(3).tolist()} is outside its escape submap')
    goal_cell = cell_of(goal)
    inside = 0 <= goal_cell[0] < rows and 0 <= goal_cell[1] < cols
    # 4-connected: the navigation function moves diagonally only past a free side cell, which makes its
    # reachable set exactly the 4-connected component.
    free, target, final = select_growth(
        growth_steps(cfg.navEta, res), lambda grow: _blocked_grid(occupied, res, r_lo, c_lo, rows, cols, ratio, grow),
        start, inside, lambda reachable: _target(reachable, goal_cell, goal, origin, cell, map_edge),
        EscapeError(f'the UAV at NED {position.round(3).tolist()} is inside an obstacle'))
    if target == start:
        if not final:
            raise EscapeError(f'no cell of the escape submap around NED {position.round(3).tolist()} is closer '
                              f'to the goal {goal.round(3).tolist()}')
        # The goal shares the UAV's cell: a straight approach inside one free cell.
        polyline = np.vstack([position, goal])
        return EscapePlan(polyline=polyline, final=True, free=free, origin=origin, cell=cell,
                          path_cells=np.array([start]))
    cells = NavigationFunc(free, target).path(start)
    centres = np.stack([origin[0] + (cells[:, 0] + 0.5) * cell, origin[1] + (cells[:, 1] + 0.5) * cell], axis=1)
    points = np.vstack([position, centres[1:-1], goal if final else centres[-1]])
    polyline = _shortcut(points, free, origin, cell)
    return EscapePlan(polyline=polyline, final=final, free=free, origin=origin, cell=cell, path_cells=cells)


def select_growth(growths: list[float], blocked_of: Callable[[float], BoolArray], start: tuple[int, ...],
                  goal_inside: bool, target_of: Callable[[BoolArray], tuple[tuple[int, ...], bool]],
                  problem: EscapeError) -> tuple[BoolArray, Any, bool]:
    """(free cells, target cell, final) of the obstacle growth an escape plans with, 2D or 3D.

    The obstacles are grown by navEta (``growths``, largest first; ``blocked_of(grow)`` the blocked cells);
    when that closes the UAV's own cell the growth is halved until it does not (down to none). When the goal
    lies in the submap (``goal_inside``) but cannot be reached, a smaller growth is accepted only if it opens
    the way to the goal; otherwise the largest feasible growth is kept, so that the escape does not hug an
    obstacle for nothing. ``target_of(reachable)`` gives the navigation function's target in the component of
    the start (face-connected: the cells the navigation functions reach, 2D and 3D) or raises EscapeError;
    the last such error, or ``problem``, is raised when no growth leaves an exit.
    """
    fallback = None
    for grow in growths:
        blocked = blocked_of(grow)
        if blocked[start]:
            continue
        free = ~blocked
        components, _ = ndimage.label(free)
        try:
            target, final = target_of(components == components[start])
        except EscapeError as err:
            problem = err  # no exit at this growth: a smaller one may open one
            continue
        fallback = fallback or (free, target, final)
        if final or not goal_inside:
            return free, target, final
    if fallback is None:
        raise problem
    return fallback


def growth_steps(grow: float, res: float) -> list[float]:
    """The obstacle growths an escape tries, largest first: navEta, then halved while above a quarter cell (or
    voxel), then 0."""
    values = []
    while grow > 0.25 * res:
        values.append(grow)
        grow *= 0.5
    return values + [0.0]


def _target(reachable: BoolArray, goal_cell: tuple[int, int], goal: FloatArray, origin: tuple[float, float],
            cell: float, map_edge: tuple[bool, bool, bool, bool]) -> tuple[tuple[int, int], bool]:
    """The navigation function's goal cell and whether it holds the segment's goal.

    ``map_edge`` (bottom, top, left, right) tells which sides of the submap lie on the map's own edge: a
    border cell there leads nowhere, so it is no exit.
    """
    rows, cols = reachable.shape
    inside = 0 <= goal_cell[0] < rows and 0 <= goal_cell[1] < cols
    if inside and reachable[goal_cell]:
        return goal_cell, True
    candidates = reachable.copy()
    if not inside:
        # The report: the border cell nearest the goal (among those the UAV can reach).
        border = np.zeros_like(candidates)
        for side, edge in zip((np.s_[0, :], np.s_[-1, :], np.s_[:, 0], np.s_[:, -1]), map_edge, strict=True):
            if not edge:
                border[side] = True
        candidates &= border
    rr, cc = np.nonzero(candidates)
    if len(rr) == 0:
        raise EscapeError('no reachable cell on the border of the escape submap')
    centres = np.stack([origin[0] + (rr + 0.5) * cell, origin[1] + (cc + 0.5) * cell], axis=1)
    k = int(np.argmin(np.linalg.norm(centres - goal, axis=1)))
    return (int(rr[k]), int(cc[k])), False


def _shortcut(points: FloatArray, free: BoolArray, origin: tuple[float, float], cell: float) -> FloatArray:
    """Greedy line-of-sight simplification of a polyline (M, 2) over the ``free`` grid (keeps both ends)."""
    kept = [0]
    i = 0
    last = len(points) - 1
    while i < last:
        later = points[i + 1:]
        n = int(np.ceil(np.max(np.linalg.norm(later - points[i], axis=1)) / (0.25 * cell))) + 2
        t = np.linspace(0.0, 1.0, n)[None, :, None]
        samples = points[i][None, None, :] + t * (later[:, None, :] - points[i][None, None, :])
        r = np.floor((samples[..., 0] - origin[0]) / cell).astype(int)
        c = np.floor((samples[..., 1] - origin[1]) / cell).astype(int)
        ok = (r >= 0) & (r < free.shape[0]) & (c >= 0) & (c < free.shape[1])
        clear = np.all(ok & free[np.clip(r, 0, free.shape[0] - 1), np.clip(c, 0, free.shape[1] - 1)], axis=1)
        clear[0] = True  # consecutive path vertices are neighbouring free cells
        i = i + 1 + int(np.nonzero(clear)[0].max())
        kept.append(i)
    return points[kept]
