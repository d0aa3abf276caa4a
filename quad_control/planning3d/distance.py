"""Exact Euclidean 3D distance fields, with gradients, of each obstacle of a voxel map (eta_i of Eq. (2.2) in 3D).

An obstacle is the union of its occupied voxels, each a cube of edge ``resolution``. For every voxel centre of
a window around the obstacle (its bounding box grown by twice its range of influence), the Euclidean distance
transform with ``return_indices`` (scipy.ndimage) gives the nearest occupied voxel; the distance from the
centre to that voxel's *cube* is eta, and ``(p - nearest point) / eta`` its unit gradient. Between voxel
centres both are interpolated trilinearly, so evaluating an obstacle costs the same whatever its size. Fields
are stored in float32 (a 20 x 20 x 5 m wall at 0.1 m holds 2 million voxels); axes are (north, east, up).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy import ndimage
from scipy.spatial import cKDTree

from quad_control.planning3d.voxels import Obstacle3D, VoxelMap
from quad_control.types import FloatArray

FAR = 1e3
"""Clearance [m] recorded beyond every obstacle's window."""
MAX_OBSTACLES = 62
"""Obstacles per map: the per-cell active sets are bits of an int64."""


@dataclass
class ObstacleField3D:
    """Distance field of one obstacle on a window of voxel centres.

    Attributes
    ----------
    label : int
    eta0 : float
        Range of influence [m] (etaWall or etaObst).
    start : (int, int, int)
        Grid index of the window's first voxel.
    stack : (4, h, w, d) float32
        eta [m] (0 on the obstacle), then the unit gradient's (north, east, up) components (0 on the obstacle).
    """

    label: int
    eta0: float
    start: tuple[int, int, int]
    stack: npt.NDArray[np.float32]


class DistanceFields3D:
    """Per-obstacle 3D distance fields of a :class:`VoxelMap`, and per-cell lookups for the integration loop.

    Parameters
    ----------
    vmap : VoxelMap
    eta_wall, eta_obst : float
        Ranges of influence [m] of the wall and of the other obstacles.

    Attributes
    ----------
    fields : list of ObstacleField3D
    active : (nn, ne, nu) int64
        Bit m set where obstacle m's range of influence reaches one of the eight voxel centres spanning the
        trilinear cell whose lowest corner is that centre.
    level : (nn, ne, nu) int8
        Sample-time level of section 2.1 from the obstacles: 0 inside a range of influence, 1 within twice it,
        2 beyond.
    clearance : (nn, ne, nu) float32
        Distance [m] from each voxel centre to the nearest obstacle (``FAR`` beyond every window).
    """

    def __init__(self, vmap: VoxelMap, eta_wall: float, eta_obst: float) -> None:
        if len(vmap.obstacles) > MAX_OBSTACLES:
            raise ValueError(f'at most {MAX_OBSTACLES} obstacles are supported, the map has {len(vmap.obstacles)}')
        self.vmap = vmap
        self.resolution = vmap.resolution
        self.shape = vmap.shape
        # Grid coordinates of voxel (0, 0, 0)'s centre, (north, east, up) [m].
        self.origin = vmap.lower + 0.5 * self.resolution
        self.active = np.zeros(self.shape, dtype=np.int64)
        self.level = np.full(self.shape, 2, dtype=np.int8)
        self.clearance = np.full(self.shape, FAR, dtype=np.float32)
        self.fields = []
        for m, obstacle in enumerate(vmap.obstacles):
            field = self._field(obstacle, eta_wall if obstacle.is_wall else eta_obst)
            self.fields.append(field)
            self._mark(m, field)
        self._tree: cKDTree | None = None

    def _field(self, obstacle: Obstacle3D, eta0: float) -> ObstacleField3D:
        res = self.resolution
        margin = int(np.ceil(2.0 * eta0 / res)) + 2
        window = tuple(slice(max(b.start - margin, 0), min(b.stop + margin, n))
                       for b, n in zip(obstacle.box, self.shape, strict=True))
        mask = self.vmap.labels[window] == obstacle.label
        nearest = ndimage.distance_transform_edt(~mask, return_distances=False, return_indices=True)
        stack = np.empty((4,) + mask.shape, dtype=np.float32)
        for axis in range(3):
            # Offset [voxels] from the nearest voxel's centre (an integer d), shrunk by half a voxel towards it:
            # the offset from its cube, d - sign(d) / 2. float32 throughout: this is the map's costliest loop.
            here = np.arange(mask.shape[axis], dtype=np.int32).reshape([-1 if a == axis else 1 for a in range(3)])
            d = stack[1 + axis]
            np.subtract(here, nearest[axis], out=d, casting='unsafe')
            d -= np.float32(0.5) * np.sign(d)
        del nearest
        eta = stack[0]
        np.sqrt(stack[1] * stack[1] + stack[2] * stack[2] + stack[3] * stack[3], out=eta)
        # On the obstacle the offsets are 0, so any positive divisor leaves a zero gradient there.
        stack[1:] /= np.maximum(eta, np.float32(1e-6))
        eta *= np.float32(res)
        start = (window[0].start, window[1].start, window[2].start)
        return ObstacleField3D(obstacle.label, float(eta0), start, stack)

    def _mark(self, m: int, field: ObstacleField3D) -> None:
        eta = field.stack[0]
        # A trilinear cell spans centres (i, j, k)..(i+1, j+1, k+1): the least of its eight corners decides.
        corner = eta.copy()
        for axis in range(3):
            head = [slice(None)] * 3
            tail = [slice(None)] * 3
            head[axis], tail[axis] = slice(None, -1), slice(1, None)
            corner[tuple(head)] = np.minimum(corner[tuple(head)], corner[tuple(tail)])
        h, w, d = eta.shape
        i, j, k = field.start
        window = (slice(i, i + h), slice(j, j + w), slice(k, k + d))
        inside = corner <= field.eta0
        self.active[window] |= np.where(inside, np.int64(1) << m, np.int64(0))
        level = np.where(inside, 0, np.where(corner <= 2.0 * field.eta0, 1, 2)).astype(np.int8)
        np.minimum(self.level[window], level, out=self.level[window])
        np.minimum(self.clearance[window], eta, out=self.clearance[window])

    def grid_coordinates(self, ned: npt.ArrayLike) -> FloatArray:
        """(N, 3) fractional voxel-centre coordinates of NED points (N, 3)."""
        p = np.atleast_2d(np.asarray(ned, dtype=float)) * np.array([1.0, 1.0, -1.0])
        return (p - self.origin) / self.resolution

    def clearance_at(self, ned: npt.ArrayLike) -> FloatArray:
        """Distance [m] from NED points (N, 3) to the nearest obstacle, trilinear between voxel centres.

        Points off the lattice of voxel centres count as 0 (no clearance can be vouched for there).
        """
        u = self.grid_coordinates(ned)
        shape = np.array(self.shape)
        inside = np.all((u >= 0) & (u <= shape - 1), axis=1)
        value = _trilinear(self.clearance[None], u)[:, 0]
        return np.where(inside, value, 0.0)

    def sample(self, ned: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Distances and gradients of every obstacle at NED points, trilinear.

        Returns
        -------
        eta : (N, K) array
            Distance [m] to each of the K obstacles; ``inf`` outside an obstacle's window.
        gradient : (N, K, 3) array
            Unit gradients, world NED (north, east, down) components; 0 outside the windows.
        """
        u = self.grid_coordinates(ned)
        n, k = len(u), len(self.fields)
        eta = np.full((n, k), np.inf)
        gradient = np.zeros((n, k, 3))
        for m, field in enumerate(self.fields):
            v = u - np.array(field.start)
            inside = np.all((v >= 0) & (v <= np.array(field.stack.shape[1:]) - 1), axis=1)
            values = _trilinear(field.stack, v)
            eta[inside, m] = values[inside, 0]
            gradient[inside, m] = values[inside, 1:] * np.array([1.0, 1.0, -1.0])
        return eta, gradient

    def exact_clearance(self, ned: npt.ArrayLike, k_nearest: int = 8) -> FloatArray:
        """Exact distance [m] from NED points (N, 3) to the nearest occupied voxel's cube (0 inside one)."""
        p = np.atleast_2d(np.asarray(ned, dtype=float))
        if not self.fields:
            return np.full(len(p), np.inf)
        if self._tree is None:
            self._centres = self.vmap.centres(np.argwhere(self.vmap.occupied))
            self._tree = cKDTree(self._centres)
        kk = min(k_nearest, len(self._centres))
        _, idx = self._tree.query(p, k=kk)
        idx = idx.reshape(len(p), kk)
        offset = np.maximum(np.abs(p[:, None, :] - self._centres[idx]) - 0.5 * self.resolution, 0.0)
        return np.asarray(np.min(np.linalg.norm(offset, axis=-1), axis=1))


def _trilinear(stack: npt.NDArray[np.floating[Any]], u: FloatArray) -> FloatArray:
    """(N, C) trilinear samples of the (C, h, w, d) ``stack`` at fractional indices u (N, 3), clamped inside."""
    shape = np.array(stack.shape[1:])
    i0 = np.clip(np.floor(u).astype(np.int64), 0, np.maximum(shape - 2, 0))
    f = np.clip(u - i0, 0.0, 1.0)
    out = np.zeros((len(u), stack.shape[0]))
    for corner in range(8):
        bits = np.array([corner & 1, corner >> 1 & 1, corner >> 2 & 1])
        idx = np.minimum(i0 + bits, shape - 1)
        weight = np.prod(np.where(bits, f, 1.0 - f), axis=1)
        out += weight[:, None] * stack[:, idx[:, 0], idx[:, 1], idx[:, 2]].T
    return out
