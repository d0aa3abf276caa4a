"""2D occupancy map from an OctoMap: the leaves within a height band projected onto the ground.

This replaces octomap_server's ``projected_map`` (report section 1.3): a map cell is occupied when an occupied
leaf whose height lies in ``[min_z, max_z]`` covers it, free when only free leaves in the band cover it, and
unknown otherwise. Pruned leaves (larger than the resolution) count with their whole footprint and with every
finest-level height they contain. By default the map has the octree's resolution and covers the octree's
extent: for an octree built by :mod:`quad_control.mapping.octomap_builder`, exactly its bounding box's leaves.
"""
import os
import shutil
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from quad_control import PACKAGE_DIR
from quad_control.config import Config, param
from quad_control.mapping.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyMap, save_map
from quad_control.mapping.octomap_builder import default_octomap_path
from quad_control.types import BoolArray, FloatArray, Points, Series

MAPS_DIR = os.path.join(PACKAGE_DIR, 'worlds', 'maps')
MAX_CELLS = 100_000_000
"""Refuse maps with more cells than this (a resolution typed in the wrong unit would exhaust memory)."""
BT_HEADER = b'# Octomap OcTree binary file'
"""First line of every OctoMap binary tree file."""
_SNAP = 1e-6
"""Fraction of a cell within which a leaf edge counts as lying on a cell boundary."""


class OctreeReadError(ValueError):
    """A .bt file is missing, unreadable or not an OctoMap binary tree (the message names the file)."""


@dataclass(frozen=True)
class ProjectionConfig(Config):
    """Parameters of ``build_map`` (private ROS parameters of the same names; world ENU, metres).

    Zero (the default) for ``resolution``, ``width`` or ``height``, and an unset origin, take the octree's
    resolution and extent.
    """

    world: str = param('arena', doc='World name: selects worlds/octo/<world>.bt and worlds/maps/<world>.{pgm,yaml} '
                                    'by default.')
    octomap: str = param('', doc='Path of the .bt to read; empty = worlds/octo/<world>.bt.')
    output: str = param('', doc='Map basename (no extension); empty = worlds/maps/<world>.')
    occupancy_min_z: float = param(0.1, unit='m', doc='Lowest leaf height projected (above the ground layer).')
    occupancy_max_z: float = param(4.9, unit='m', doc='Highest leaf height projected.')
    resolution: float = param(0.0, ge=0, unit='m', doc="Map cell size; 0 = the octree's leaf size.")
    origin_x: float = param(0.0, unit='m', doc="x of the map's lower-left corner (used only when set).")
    origin_y: float = param(0.0, unit='m', doc="y of the map's lower-left corner (used only when set).")
    width: int = param(0, ge=0, doc="Cells along x; 0 = up to the octree's extent.")
    height: int = param(0, ge=0, doc="Cells along y; 0 = up to the octree's extent.")

    def check(self) -> None:
        if self.occupancy_min_z > self.occupancy_max_z:
            self.fail('occupancy_min_z', f'({self.occupancy_min_z} m) exceeds occupancy_max_z '
                                         f'({self.occupancy_max_z} m)')


@dataclass(frozen=True)
class OctreeLeaves:
    """The leaves of an octree as arrays.

    Attributes
    ----------
    centres : (L, 3) world ENU centres [m].
    sizes : (L,) edge lengths [m] (the resolution, or a power-of-two multiple for pruned leaves).
    occupied : (L,) bool.
    resolution : finest leaf size [m].
    """

    centres: Points
    sizes: Series
    occupied: BoolArray
    resolution: float

    @property
    def lower(self) -> Points:
        """(L, 3) lowest corners [m]."""
        return self.centres - self.sizes[:, None] / 2

    @property
    def upper(self) -> Points:
        """(L, 3) highest corners [m]."""
        return self.centres + self.sizes[:, None] / 2


def _check_header(path: str) -> None:
    """Raise :class:`OctreeReadError` unless ``path`` is a readable file that starts like an OcTree .bt."""
    if not os.path.isfile(path):
        raise OctreeReadError(f'octomap {path} does not exist or is not a file')
    try:
        with open(path, 'rb') as stream:
            head = stream.read(4096)
    except OSError as err:
        raise OctreeReadError(f'cannot read octomap {path}: {err}') from None
    if not head.startswith(BT_HEADER):
        raise OctreeReadError(f'{path} is not an OctoMap binary tree (.bt): its first line is not {BT_HEADER!r}')
    lines = head.split(b'\n')
    if b'id OcTree' not in lines or b'data' not in lines:
        raise OctreeReadError(f'{path}: .bt header lacks "id OcTree" or "data" (another tree type?)')


def read_octree(path: str) -> Any:
    """Load a .bt with octomap-python; raise :class:`OctreeReadError` if it is absent, not a .bt or truncated."""
    import octomap

    _check_header(path)
    tree = octomap.OcTree(0.1)  # readBinary takes the resolution from the file
    if not tree.readBinary(os.fsencode(path)):
        raise OctreeReadError(f'octomap could not read {path} (truncated or corrupt tree data)')
    return tree


def octree_leaves(tree: Any) -> OctreeLeaves:
    """All leaves of an ``octomap.OcTree`` as :class:`OctreeLeaves`."""
    centres, sizes, occupied = [], [], []
    for leaf in tree.begin_leafs():
        centres.append(leaf.getCoordinate())
        sizes.append(leaf.getSize())
        occupied.append(tree.isNodeOccupied(leaf))
    resolution = float(tree.getResolution())
    # The binding gives float32 coordinates; leaves lie on the resolution's grid, so snap them back onto it
    # (in units of the resolution, a leaf of 2^k cells has its lower corner on an integer).
    cells = np.round(np.array(sizes, dtype=float) / resolution)
    corner = np.round(np.array(centres, dtype=float).reshape(-1, 3) / resolution - cells[:, None] / 2)
    return OctreeLeaves((corner + cells[:, None] / 2) * resolution, cells * resolution,
                        np.array(occupied, dtype=bool), resolution)


def default_extent(leaves: OctreeLeaves, resolution: float) -> tuple[tuple[float, float], int, int]:
    """(origin (x, y), width, height) of the smallest grid of ``resolution`` with its cell edges on
    multiples of ``resolution`` that covers every leaf ([m], [m], cells, cells)."""
    if not leaves.sizes.size:
        raise OctreeReadError('the octree has no leaves: its extent (the default map size) is undefined')
    lo = np.floor(leaves.lower[:, :2].min(axis=0) / resolution + _SNAP)
    hi = np.ceil(leaves.upper[:, :2].max(axis=0) / resolution - _SNAP)
    width, height = (int(v) for v in hi - lo)
    x, y = (lo * resolution).tolist()
    return (x, y), width, height


def _in_band(leaves: OctreeLeaves, min_z: float, max_z: float) -> BoolArray:
    """(L,) bool: the leaf contains a finest-level leaf whose centre height lies in [min_z, max_z]."""
    half_inner = (leaves.sizes - leaves.resolution) / 2
    lowest = leaves.centres[:, 2] - half_inner
    highest = leaves.centres[:, 2] + half_inner
    return (lowest <= max_z + _SNAP * leaves.resolution) & (highest >= min_z - _SNAP * leaves.resolution)


def _cover(shape: tuple[int, int], origin: Sequence[float], resolution: float, lower: FloatArray,
           upper: FloatArray) -> BoolArray:
    """(H, W) bool: the cells overlapped by the open rectangles ``lower..upper`` (K, 2) [m] (x, y).

    Summed-area painting: +1/-1 at the rectangles' corners, then cumulative sums, so the cost is
    O(K + H W) whatever the rectangles' sizes.
    """
    height, width = shape
    col0 = np.floor((lower[:, 0] - origin[0]) / resolution + _SNAP).astype(np.int64)
    row0 = np.floor((lower[:, 1] - origin[1]) / resolution + _SNAP).astype(np.int64)
    col1 = np.ceil((upper[:, 0] - origin[0]) / resolution - _SNAP).astype(np.int64)
    row1 = np.ceil((upper[:, 1] - origin[1]) / resolution - _SNAP).astype(np.int64)
    col0, row0 = np.clip(col0, 0, width), np.clip(row0, 0, height)
    col1, row1 = np.clip(col1, 0, width), np.clip(row1, 0, height)
    keep = (col1 > col0) & (row1 > row0)
    col0, row0, col1, row1 = col0[keep], row0[keep], col1[keep], row1[keep]
    corners = np.zeros((height + 1, width + 1), dtype=np.int64)
    np.add.at(corners, (row0, col0), 1)
    np.add.at(corners, (row0, col1), -1)
    np.add.at(corners, (row1, col0), -1)
    np.add.at(corners, (row1, col1), 1)
    return corners.cumsum(axis=0).cumsum(axis=1)[:height, :width] > 0


def project_leaves(leaves: OctreeLeaves, min_z: float, max_z: float, resolution: float | None = None,
                   origin: Sequence[float] | None = None, width: int | None = None,
                   height: int | None = None) -> OccupancyMap:
    """Project the leaves with heights in ``[min_z, max_z]`` onto the ground (world ENU, z up).

    Parameters
    ----------
    leaves : :class:`OctreeLeaves`.
    min_z, max_z : height band [m], ``min_z <= max_z``.
    resolution : cell size [m]; None = the octree's.
    origin : (x, y) of cell (0, 0)'s lower-left corner [m]; None = the octree's extent's.
    width, height : cells along x and y; None = up to the octree's extent.

    Returns
    -------
    :class:`OccupancyMap` with row 0 at the lowest y: 100 occupied, 0 free, -1 unknown.
    """
    if not (np.isfinite(min_z) and np.isfinite(max_z)) or min_z > max_z:
        raise ValueError(f'height band [{min_z}, {max_z}] m is inverted or not finite')
    resolution = leaves.resolution if resolution is None else float(resolution)
    if not (np.isfinite(resolution) and resolution > 0):
        raise ValueError(f'map resolution must be positive, got {resolution}')
    if origin is None or width is None or height is None:
        # Unset sizes reach the octree's far edge from the (given or default) origin.
        auto_origin, auto_width, auto_height = default_extent(leaves, resolution)
        far = np.array(auto_origin) + resolution * np.array([auto_width, auto_height])
        origin = auto_origin if origin is None else origin
        fill = np.ceil((far - np.asarray(origin, dtype=float)) / resolution - _SNAP).astype(int)
        width = int(fill[0]) if width is None else width
        height = int(fill[1]) if height is None else height
    if width <= 0 or height <= 0:
        raise ValueError(f'map size must be positive, got {width} x {height} cells')
    if width * height > MAX_CELLS:
        raise ValueError(f'map of {width} x {height} cells exceeds {MAX_CELLS}: use a coarser resolution')
    band = _in_band(leaves, min_z, max_z)
    lower, upper = leaves.lower[:, :2], leaves.upper[:, :2]
    shape = (int(height), int(width))
    occupied = _cover(shape, origin, resolution, lower[band & leaves.occupied], upper[band & leaves.occupied])
    free = _cover(shape, origin, resolution, lower[band & ~leaves.occupied], upper[band & ~leaves.occupied])
    data = np.full(shape, UNKNOWN, dtype=np.int8)
    data[free] = FREE
    data[occupied] = OCCUPIED
    return OccupancyMap(data=data, resolution=resolution, origin=(float(origin[0]), float(origin[1]), 0.0))


def project_octree(path: str, min_z: float = 0.1, max_z: float = 4.9, **grid: Any) -> OccupancyMap:
    """Read the .bt at ``path`` and :func:`project_leaves` it (``grid``: resolution, origin, width, height)."""
    return project_leaves(octree_leaves(read_octree(path)), min_z, max_z, **grid)


def write_map(occupancy: OccupancyMap, basename: str) -> str:
    """:func:`save_map` ``basename.{pgm,yaml}`` all or nothing: both files are written in a temporary folder
    beside them, then renamed into place (the image first, so a YAML never names a missing image)."""
    folder = os.path.dirname(os.path.abspath(basename))
    name = os.path.basename(basename)
    if not name:
        raise ValueError(f'map output {basename!r} has no file name')
    os.makedirs(folder, exist_ok=True)
    staging = tempfile.mkdtemp(dir=folder, prefix=f'.{name}.')
    try:
        save_map(occupancy, os.path.join(staging, name))
        for extension in ('.pgm', '.yaml'):
            os.replace(os.path.join(staging, name + extension), os.path.join(folder, name + extension))
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return os.path.join(folder, name + '.yaml')


def build_map(config: ProjectionConfig, use_origin: bool = False,
              log: Callable[[str], None] | None = None) -> tuple[str, OccupancyMap]:
    """``build_map``: .bt -> map_server map. Returns ``(yaml path, OccupancyMap)``; nothing written on error.

    ``use_origin`` tells whether ``config.origin_x/origin_y`` were given (otherwise the octree's extent sets
    the origin); zero resolution, width or height take the octree's too.

    Raises
    ------
    OctreeReadError : missing or unreadable .bt.
    ValueError : bad band, resolution or size.
    """
    log = log or (lambda message: None)
    name = os.path.splitext(os.path.basename(config.world))[0]
    octomap_path = config.octomap or default_octomap_path(config.world)
    basename = config.output or os.path.join(MAPS_DIR, name)
    leaves = octree_leaves(read_octree(octomap_path))
    log(f'read {octomap_path}: {leaves.sizes.size} leaves ({int(leaves.occupied.sum())} occupied), '
        f'resolution {leaves.resolution} m')
    occupancy = project_leaves(leaves, config.occupancy_min_z, config.occupancy_max_z,
                               resolution=config.resolution or None,
                               origin=(config.origin_x, config.origin_y) if use_origin else None,
                               width=config.width or None, height=config.height or None)
    log(f'projected [{config.occupancy_min_z}, {config.occupancy_max_z}] m: {occupancy.width} x '
        f'{occupancy.height} cells of {occupancy.resolution} m from {occupancy.origin[:2]}, '
        f'{int(occupancy.occupied().sum())} occupied, {int((occupancy.data == UNKNOWN).sum())} unknown')
    if not occupancy.occupied().any():
        log('warning: no occupied leaf in the height band, the map is empty')
    try:
        path = write_map(occupancy, basename)
    except OSError as err:
        raise ValueError(f'cannot write map {basename}.{{pgm,yaml}}: {err}') from None
    log(f'wrote {path}')
    return path, occupancy
