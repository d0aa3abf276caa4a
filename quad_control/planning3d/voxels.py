"""The planner's voxel map and its 3D obstacles: 26-connected occupied regions, the outer wall first.

Axes are the planner's, world NED horizontally and height upwards: index (i, j, k) = (north, east, up), so
that a NED point (x, y, z) lies at grid coordinates ((x, y, -z) - lower) / resolution. The .bt is in world
ENU (x east, y north, z up): its grid is transposed once on loading.

Obstacles are the connected components of the occupied voxels with 26-connectivity (voxels touching at an
edge or a corner belong to one obstacle: the UAV cannot pass between them either). The outer wall is chosen
by MapAnalyzer's rule (quad_control.mapping.analyzer) carried to 3D: the first obstacle met scanning the map
as its image is read, from the highest north row down, each row from west to east, and, the third key, from
the ground up. On a world whose projection MapAnalyzer reads, that is the obstacle holding the 2D wall's
first cell (in the arena, the U-shaped wall).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from quad_control.planning3d.octree import OctreeVoxels
from quad_control.types import BoolArray, FloatArray, IntArray

CONNECTIVITY = np.ones((3, 3, 3), dtype=bool)
"""26-connectivity of the obstacles."""


@dataclass
class Obstacle3D:
    """One connected occupied region of a :class:`VoxelMap`.

    Attributes
    ----------
    label : int
        Its value in :attr:`VoxelMap.labels` (1 = the first met by the scan).
    is_wall : bool
        The outer wall (range of influence etaWall).
    voxels : int
        Number of occupied voxels.
    box : tuple of 3 slices
        Bounding box (north, east, up) in grid indices.
    """

    label: int
    is_wall: bool
    voxels: int
    box: tuple[slice, slice, slice]


@dataclass
class VoxelMap:
    """A voxel map in the planner's axes, with its obstacles labelled.

    Attributes
    ----------
    occupied : (nn, ne, nu) bool
        Occupied voxels (unknown ones included when the planner counts unknown space as occupied).
    resolution : float
        Voxel edge [m].
    lower : (3,) float
        (north, east, up) [m] of the lowest corner of voxel (0, 0, 0).
    labels : (nn, ne, nu) int32
        0 on free voxels, the obstacle's label on occupied ones.
    obstacles : list of Obstacle3D
        In scan order; ``obstacles[0]`` is the wall when any voxel is occupied.
    """

    occupied: BoolArray
    resolution: float
    lower: FloatArray
    labels: IntArray
    obstacles: list[Obstacle3D]

    @property
    def shape(self) -> tuple[int, int, int]:
        n, e, u = self.occupied.shape
        return int(n), int(e), int(u)

    @property
    def upper(self) -> FloatArray:
        """(north, east, up) [m] of the highest corner of the grid."""
        return self.lower + np.array(self.shape) * self.resolution

    def index_of(self, ned: FloatArray) -> IntArray:
        """(N, 3) voxel indices of NED points (N, 3) (not clipped: may lie outside the grid)."""
        grid = np.asarray(ned, dtype=float).reshape(-1, 3) * np.array([1.0, 1.0, -1.0])
        return np.floor((grid - self.lower) / self.resolution).astype(np.int64)

    def centres(self, index: IntArray) -> FloatArray:
        """(N, 3) NED centres [m] of voxels (N, 3)."""
        grid = self.lower + (np.asarray(index, dtype=float) + 0.5) * self.resolution
        return grid * np.array([1.0, 1.0, -1.0])


def voxel_map(voxels: OctreeVoxels, unknown_is_occupied: bool = True) -> VoxelMap:
    """The planner's :class:`VoxelMap` of a .bt's voxels (ENU -> (north, east, up)), obstacles labelled."""
    occupied = voxels.occupied | ~voxels.known if unknown_is_occupied else voxels.occupied
    occupied = np.ascontiguousarray(occupied.transpose(1, 0, 2))
    lower = np.array([voxels.lower[1], voxels.lower[0], voxels.lower[2]], dtype=float)
    labels, obstacles = label_obstacles(occupied)
    return VoxelMap(occupied, float(voxels.resolution), lower, labels, obstacles)


def label_obstacles(occupied: BoolArray) -> tuple[IntArray, list[Obstacle3D]]:
    """26-connected obstacles of an (nn, ne, nu) occupancy, labelled in scan order (see the module docstring).

    Returns
    -------
    labels : (nn, ne, nu) int32
    obstacles : list of Obstacle3D (``[0]`` is the wall)
    """
    raw, count = ndimage.label(occupied[::-1], structure=CONNECTIVITY)
    flat = raw.ravel()
    # First occurrence of each label in raster order, over the occupied voxels only (a few % of the grid).
    values, first = np.unique(flat[np.flatnonzero(flat)], return_index=True)
    order = values[np.argsort(first, kind='stable')]
    relabel = np.zeros(count + 1, dtype=np.int32)
    relabel[order] = np.arange(1, len(order) + 1, dtype=np.int32)
    labels = np.ascontiguousarray(relabel[raw][::-1])
    sizes = np.bincount(labels.ravel(), minlength=len(order) + 1)
    boxes = ndimage.find_objects(labels)
    obstacles = []
    for k in range(1, len(order) + 1):
        box = boxes[k - 1]
        assert box is not None
        obstacles.append(Obstacle3D(k, k == 1, int(sizes[k]), (box[0], box[1], box[2])))
    return labels, obstacles
