"""Exact Euclidean distance fields, with gradients, of each obstacle of an analysed map (eta_i of Eq. (2.2)).

An obstacle is the union of its occupied cells, each a square of side ``resolution``. For every cell centre of
a window around the obstacle (the obstacle's bounding box grown by twice its range of influence), the
Euclidean distance transform with ``return_indices`` gives the nearest occupied cell; the distance from the
centre to that cell's *square* (not its centre) is eta, and ``(p - nearest point) / eta`` is its unit gradient.
Between cell centres both are interpolated bilinearly, so evaluating an obstacle costs the same whatever its
size. Axes are the planner's: world NED (north, east), i.e. grid (row, col) since the map is ENU with row =
y = north and col = x = east.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy import ndimage
from scipy.spatial import cKDTree

from quad_control.mapping.analyzer import MapAnalysis, Obstacle
from quad_control.planning.arrays import FloatArray, IntArray

FAR = 1e3
"""Clearance [m] recorded beyond every obstacle's window (finite, so that interpolation stays finite)."""


@dataclass
class ObstacleField:
    """Distance field of one obstacle on a window of cell centres.

    Attributes
    ----------
    label : int
        Obstacle label (see :class:`quad_control.mapping.analyzer.MapAnalysis`).
    eta0 : float
        Range of influence [m] (etaWall or etaObst).
    row0, col0 : int
        Grid indices of the window's first cell centre.
    eta : (h, w) float
        Distance [m] from each cell centre to the obstacle's squares (0 on its own cells).
    gradient : (h, w, 2) float
        Unit gradient of eta, (north, east) components; 0 on the obstacle.
    """

    label: int
    eta0: float
    row0: int
    col0: int
    eta: FloatArray
    gradient: FloatArray


class DistanceFields:
    """Distance fields of every obstacle of a map, plus per-cell lookups for the planner's integration loop.

    Parameters
    ----------
    analysis : MapAnalysis
        Labelled map (world ENU grid).
    eta_wall, eta_obst : float
        Ranges of influence [m] of the wall and of the other obstacles.

    Attributes
    ----------
    fields : list of ObstacleField
    resolution : float
        Cell size [m].
    north0, east0 : float
        NED (north, east) of the centre of grid cell (0, 0) [m].
    shape : (int, int)
        Grid (rows, cols).
    active : (H, W) int64
        Bit k set where obstacle k's range of influence reaches one of the four cell centres spanning the
        bilinear cell whose lower corner is that centre.
    level : (H, W) int8
        Sample-time level of section 2.1 from the obstacles: 0 inside a range of influence, 1 within twice it,
        2 beyond.
    clearance : (H, W) float
        Distance [m] from each cell centre to the nearest obstacle (``FAR`` beyond every window).
    """

    def __init__(self, analysis: MapAnalysis, eta_wall: float, eta_obst: float) -> None:
        occupancy = analysis.occupancy
        if abs(occupancy.origin[2]) > 1e-9:
            raise ValueError(f'maps with a rotated origin are not supported (origin yaw {occupancy.origin[2]})')
        if len(analysis.obstacles) > 62:
            raise ValueError(f'at most 62 obstacles are supported, the map has {len(analysis.obstacles)}')
        self.resolution = float(occupancy.resolution)
        self.east0 = occupancy.origin[0] + 0.5 * self.resolution
        self.north0 = occupancy.origin[1] + 0.5 * self.resolution
        self.shape = analysis.labels.shape
        self.fields = [self._field(analysis.labels, ob, eta_wall if ob.is_wall else eta_obst)
                       for ob in analysis.obstacles]
        self.active = np.zeros(self.shape, dtype=np.int64)
        self.level = np.full(self.shape, 2, dtype=np.int8)
        self.clearance = np.full(self.shape, FAR)
        for k, field in enumerate(self.fields):
            self._mark(k, field)

    def _field(self, labels: IntArray, obstacle: Obstacle, eta0: float) -> ObstacleField:
        res = self.resolution
        margin = int(np.ceil(2.0 * eta0 / res)) + 2
        rows, cols = labels.shape
        r0, r1 = max(obstacle.rows.start - margin, 0), min(obstacle.rows.stop + margin, rows)
        c0, c1 = max(obstacle.cols.start - margin, 0), min(obstacle.cols.stop + margin, cols)
        mask = labels[r0:r1, c0:c1] == obstacle.label
        _, (near_r, near_c) = ndimage.distance_transform_edt(~mask, return_indices=True)
        rr, cc = np.indices(mask.shape)
        # Offset from the nearest cell's centre, shrunk by half a cell per axis = offset from its square.
        dn = (rr - near_r).astype(float) * res
        de = (cc - near_c).astype(float) * res
        dn = np.sign(dn) * np.maximum(np.abs(dn) - 0.5 * res, 0.0)
        de = np.sign(de) * np.maximum(np.abs(de) - 0.5 * res, 0.0)
        eta = np.hypot(dn, de)
        safe = np.where(eta > 0, eta, 1.0)
        gradient = np.stack([np.where(eta > 0, dn / safe, 0.0), np.where(eta > 0, de / safe, 0.0)], axis=-1)
        return ObstacleField(obstacle.label, float(eta0), r0, c0, eta, gradient)

    def _mark(self, k: int, field: ObstacleField) -> None:
        eta = field.eta
        h, w = eta.shape
        # A bilinear cell spans centres (i, j)..(i+1, j+1): the least of its four corner distances decides.
        corner = eta.copy()
        corner[:-1, :] = np.minimum(corner[:-1, :], eta[1:, :])
        corner[:, :-1] = np.minimum(corner[:, :-1], corner[:, 1:])
        window = (slice(field.row0, field.row0 + h), slice(field.col0, field.col0 + w))
        self.active[window] |= np.where(corner <= field.eta0, np.int64(1) << k, np.int64(0))
        level = np.where(corner <= field.eta0, 0, np.where(corner <= 2.0 * field.eta0, 1, 2)).astype(np.int8)
        self.level[window] = np.minimum(self.level[window], level)
        self.clearance[window] = np.minimum(self.clearance[window], eta)

    def clearance_at(self, points_like: npt.ArrayLike) -> FloatArray:
        """Distance [m] from NED points (N, 2) to the nearest obstacle, bilinear between cell centres.

        Points off the map's cell-centre lattice count as ``0`` (no clearance can be vouched for there).
        """
        points: FloatArray = np.atleast_2d(np.asarray(points_like, dtype=float))
        u = (points[:, 0] - self.north0) / self.resolution
        v = (points[:, 1] - self.east0) / self.resolution
        h, w = self.shape
        inside = (u >= 0) & (u <= h - 1) & (v >= 0) & (v <= w - 1)
        i = np.clip(np.floor(u).astype(int), 0, h - 2)
        j = np.clip(np.floor(v).astype(int), 0, w - 2)
        a, b = u - i, v - j
        g = self.clearance
        value = ((1 - a) * (1 - b) * g[i, j] + (1 - a) * b * g[i, j + 1] + a * (1 - b) * g[i + 1, j]
                 + a * b * g[i + 1, j + 1])
        return np.where(inside, value, 0.0)

    def sample(self, points_like: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Distances and gradients of every obstacle at NED points, by bilinear interpolation.

        Parameters
        ----------
        points : (N, 2) array
            World NED (north, east) [m].

        Returns
        -------
        eta : (N, K) array
            Distance [m] to each of the K obstacles; ``inf`` outside an obstacle's window (beyond twice its
            range of influence).
        gradient : (N, K, 2) array
            Unit gradients (north, east); 0 outside the windows.
        """
        points: FloatArray = np.atleast_2d(np.asarray(points_like, dtype=float))
        n, k = len(points), len(self.fields)
        eta = np.full((n, k), np.inf)
        gradient = np.zeros((n, k, 2))
        for m, field in enumerate(self.fields):
            u = (points[:, 0] - self.north0) / self.resolution - field.row0
            v = (points[:, 1] - self.east0) / self.resolution - field.col0
            h, w = field.eta.shape
            inside = (u >= 0) & (u <= h - 1) & (v >= 0) & (v <= w - 1)
            i = np.clip(np.floor(u).astype(int), 0, h - 2)
            j = np.clip(np.floor(v).astype(int), 0, w - 2)
            a, b = (u - i)[:, None], (v - j)[:, None]

            def bilinear(grid: FloatArray, i: IntArray = i, j: IntArray = j, a: FloatArray = a, b: FloatArray = b,
                         shape: tuple[int, int] = (h, w)) -> FloatArray:
                g = grid.reshape(*shape, -1)
                return ((1 - a) * (1 - b) * g[i, j] + (1 - a) * b * g[i, j + 1]
                        + a * (1 - b) * g[i + 1, j] + a * b * g[i + 1, j + 1])

            eta[inside, m] = bilinear(field.eta)[inside, 0]
            gradient[inside, m] = bilinear(field.gradient)[inside]
        return eta, gradient


def exact_clearance(points_like: npt.ArrayLike, analysis: MapAnalysis, k_nearest: int = 4) -> FloatArray:
    """Exact distance from NED points to each obstacle's occupied squares (for checks and summaries).

    Parameters
    ----------
    points : (N, 2) array
        World NED (north, east) [m].
    analysis : MapAnalysis
    k_nearest : int
        Number of nearest cell centres whose squares are measured (the nearest square is among them).

    Returns
    -------
    (N, K) array
        Distance [m] from each point to each obstacle (0 inside it).
    """
    points: FloatArray = np.atleast_2d(np.asarray(points_like, dtype=float))
    occ = analysis.occupancy
    res = occ.resolution
    out = np.empty((len(points), len(analysis.obstacles)))
    for m, obstacle in enumerate(analysis.obstacles):
        rows, cols = np.nonzero(analysis.labels == obstacle.label)
        centres = np.stack([occ.origin[1] + (rows + 0.5) * res, occ.origin[0] + (cols + 0.5) * res], axis=1)
        kk = min(k_nearest, len(centres))
        _, idx = cKDTree(centres).query(points, k=kk)
        idx = idx.reshape(len(points), kk)
        offset = np.maximum(np.abs(points[:, None, :] - centres[idx]) - 0.5 * res, 0.0)
        out[:, m] = np.min(np.linalg.norm(offset, axis=-1), axis=1)
    return out
