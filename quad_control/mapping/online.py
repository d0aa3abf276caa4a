"""A map built in flight: LIDAR scans integrated into an OctoMap, projected to a 2D occupancy map.

Each scan is inserted with octomap-python's ``insertPointCloud`` (rays from the sensor origin: the voxels a ray
crosses get a miss, the voxel of its return a hit, each voxel updated once per scan, hits first; the sensor
model's probabilities are :class:`MapperConfig`'s). The 2D map follows the rules of
:mod:`quad_control.mapping.projection` (the ``build_map`` tool): a cell is occupied when an occupied leaf with
its height in ``[min_z, max_z]`` covers it, free when only free leaves of the band cover it, unknown (-1) when
no ray has crossed the band above it; the grid is fixed (origin, width, height), so every update has the same
geometry. World ENU, metres.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from quad_control.config import Config, param
from quad_control.mapping.occupancy import OccupancyMap
from quad_control.mapping.projection import OctreeLeaves, project_leaves
from quad_control.types import FloatArray, Points


@dataclass(frozen=True)
class MapperConfig(Config):
    """Private parameters of the OctoMapper node (world ENU; docs/ROS_API.md, OctoMapper)."""

    resolution: float = param(0.1, gt=0, unit='m', doc='OctoMap leaf and 2D cell size.')
    prob_hit: float = param(0.7, gt=0.5, lt=1, doc='Sensor model: occupancy probability of a return\'s voxel.')
    prob_miss: float = param(0.4, gt=0, lt=0.5, doc='Sensor model: occupancy probability of a crossed voxel.')
    clamping_min: float = param(0.1192, gt=0, lt=0.5, doc='Lower clamping of the voxels\' probability.')
    clamping_max: float = param(0.971, gt=0.5, lt=1, doc='Upper clamping of the voxels\' probability.')
    occupancy_threshold: float = param(0.5, gt=0, lt=1, doc='A voxel above this probability is occupied.')
    max_range: float = param(8.0, gt=0, unit='m', doc='Rays are integrated up to this range (farther returns '
                                                       'clear free space up to it and mark nothing).')
    decimation: int = param(1, ge=1, doc='Integrate every n-th point of a scan (the cost is per ray).')
    min_z: float = param(0.1, unit='m', doc='Lowest leaf height projected (as build_map).')
    max_z: float = param(4.9, unit='m', doc='Highest leaf height projected.')
    origin_x: float = param(-10.0, unit='m', doc="x of the 2D map's lower-left corner.")
    origin_y: float = param(-10.0, unit='m', doc="y of the 2D map's lower-left corner.")
    width: int = param(201, ge=1, doc='2D map cells along x.')
    height: int = param(201, ge=1, doc='2D map cells along y.')
    integrate_rate: float = param(5.0, gt=0, unit='Hz, simulated time', doc='Most scans integrated per '
                                                                             'second (the others are skipped: '
                                                                             'the cost is per ray).')
    map_rate: float = param(1.0, gt=0, unit='Hz, simulated time', doc='Rate of /map (after the scan that '
                                                                        'falls due).')
    voxel_rate: float = param(0.5, ge=0, unit='Hz, simulated time', doc='Rate of the voxel MarkerArray; 0: '
                                                                         'never.')
    output_dir: str = param('', doc='Folder of the saved maps (.bt and 2D YAML + PGM) at shutdown and on '
                                    '~save; empty: nothing saved at shutdown, ~save refused.')
    basename: str = param('explored', doc='File name (no extension) of the saved maps.')
    tf_timeout: float = param(1.0, gt=0, unit='s, wall', doc='Longest wait for the sensor pose of a scan.')

    def check(self) -> None:
        if self.min_z > self.max_z:
            self.fail('min_z', f'({self.min_z} m) exceeds max_z ({self.max_z} m)')
        if self.clamping_min >= self.clamping_max:
            self.fail('clamping_min', f'({self.clamping_min}) must be below clamping_max ({self.clamping_max})')


class OnlineMap:
    """The OctoMap being built and its 2D projection."""

    def __init__(self, config: MapperConfig) -> None:
        import octomap

        self.config = config
        tree = octomap.OcTree(config.resolution)
        tree.setProbHit(config.prob_hit)
        tree.setProbMiss(config.prob_miss)
        tree.setClampingThresMin(config.clamping_min)
        tree.setClampingThresMax(config.clamping_max)
        tree.setOccupancyThres(config.occupancy_threshold)
        # Only the 2D map's extent and band (and a cell around) are stored: rays still clear and hit what lies
        # inside, and the projection's leaves are not outnumbered by voxels it never reads.
        low, high = self.bounds()
        tree.setBBXMin(low)
        tree.setBBXMax(high)
        tree.useBBXLimit(True)
        self.tree: Any = tree
        self.scans = 0
        self.rays = 0

    def insert(self, points: Points, origin: FloatArray) -> int:
        """Integrate one scan: returns (M, 3) world ENU [m] from the sensor ``origin`` (3,); every
        ``decimation``-th point. Returns the number of rays integrated."""
        pts = np.ascontiguousarray(np.asarray(points, dtype=float)[::self.config.decimation])
        if pts.size:
            self.tree.insertPointCloud(pts, np.asarray(origin, dtype=float), maxrange=self.config.max_range)
        self.scans += 1
        self.rays += len(pts)
        return len(pts)

    def bounds(self) -> tuple[FloatArray, FloatArray]:
        """(lowest, highest) corners (3,) world ENU [m] of the stored volume: the 2D map's extent, the band and
        one cell around."""
        cfg = self.config
        res = cfg.resolution
        low = np.array([cfg.origin_x - res, cfg.origin_y - res, cfg.min_z - res], dtype=float)
        high = np.array([cfg.origin_x + (cfg.width + 1) * res, cfg.origin_y + (cfg.height + 1) * res,
                         cfg.max_z + res])
        return low, high

    def leaves(self) -> OctreeLeaves:
        """The leaves within the projected band and the 2D map's extent (world ENU)."""
        tree, res = self.tree, self.config.resolution
        low, high = self.bounds()
        centres, sizes, occupied = [], [], []
        for leaf in tree.begin_leafs_bbx(low, high):
            centres.append(leaf.getCoordinate())
            sizes.append(leaf.getSize())
            occupied.append(tree.isNodeOccupied(leaf))
        # Leaves lie on the resolution's grid: snap the binding's float32 coordinates back onto it.
        cells = np.round(np.array(sizes, dtype=float) / res)
        corner = np.round(np.array(centres, dtype=float).reshape(-1, 3) / res - cells[:, None] / 2)
        return OctreeLeaves((corner + cells[:, None] / 2) * res, cells * res, np.array(occupied, dtype=bool), res)

    def project(self) -> OccupancyMap:
        """The 2D map (:func:`~quad_control.mapping.projection.project_leaves` on the fixed grid): 100
        occupied, 0 free, -1 unknown; row 0 at the lowest y."""
        cfg = self.config
        return project_leaves(self.leaves(), cfg.min_z, cfg.max_z, resolution=cfg.resolution,
                              origin=(cfg.origin_x, cfg.origin_y), width=cfg.width, height=cfg.height)

    def occupied_voxels(self) -> tuple[Points, FloatArray]:
        """Centres (V, 3) world ENU [m] and edge lengths (V,) [m] of the occupied leaves."""
        centres, sizes = [], []
        for leaf in self.tree.begin_leafs():
            if self.tree.isNodeOccupied(leaf):
                centres.append(leaf.getCoordinate())
                sizes.append(leaf.getSize())
        return np.array(centres, dtype=float).reshape(-1, 3), np.array(sizes, dtype=float)

    def write_bt(self, path: str) -> None:
        """Write the tree as a .bt (temp file renamed into place: a .bt that exists is complete)."""
        import os
        import tempfile

        folder = os.path.dirname(os.path.abspath(path))
        os.makedirs(folder, exist_ok=True)
        handle, temp = tempfile.mkstemp(dir=folder, prefix='.', suffix='.bt.tmp')
        os.close(handle)
        try:
            if not self.tree.writeBinary(temp.encode()):
                raise OSError(f'octomap could not write {temp}')
            os.chmod(temp, 0o644)
            os.replace(temp, path)
        finally:
            if os.path.exists(temp):
                os.remove(temp)
