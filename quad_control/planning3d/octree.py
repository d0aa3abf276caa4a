"""An OctoMap binary tree (.bt) read straight into a voxel grid: occupied, free and unknown voxels.

octomap-python's leaf iterator costs about 10 us per leaf in Python (1.8 s for the arena's 170,000 leaves),
more than the whole first plan may take, so the node stream of the .bt is decoded here: after the header each
node is two bytes, two bits per child i = 0..7 (bit 2i set alone: a free leaf; bit 2i + 1 alone: an occupied
leaf; both: an inner node whose own two bytes follow, depth first; neither: unknown), child i taking the
upper half of its parent along ENU x when bit 0 of i is set, along y for bit 1, along z for bit 2 (OctoMap's
``computeChildKey``). The tree is 16 levels deep; a key k of the finest level spans ENU coordinates
``[(k - 32768) res, (k - 32767) res)``. The leaves are then painted into a dense grid by summed volumes, so the
cost is one Python step per tree node (not per leaf voxel) plus numpy work per voxel.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from quad_control.mapping.projection import OctreeReadError, _check_header
from quad_control.types import BoolArray, FloatArray, IntArray

TREE_DEPTH = 16
KEY_CENTRE = 1 << (TREE_DEPTH - 1)
"""Key of the finest voxel whose lower corner is the origin (OctoMap's tree_max_val)."""
MAX_VOXELS = 60_000_000
"""Refuse grids with more voxels than this (about 0.5 GB of distance fields)."""


@dataclass(frozen=True)
class OctreeVoxels:
    """A .bt as a dense grid of its finest voxels, axes ENU (x, y, z).

    Attributes
    ----------
    occupied, known : (nx, ny, nz) bool
        Occupied voxels; voxels covered by a leaf of either kind (the others are unknown).
    resolution : float
        Voxel edge [m].
    lower : (3,) float
        ENU corner [m] of voxel (0, 0, 0) (its lowest x, y, z).
    """

    occupied: BoolArray
    known: BoolArray
    resolution: float
    lower: FloatArray


def _header(data: bytes, path: str) -> tuple[float, int]:
    """(resolution, offset of the node stream) from a .bt's text header."""
    offset, resolution = 0, math.nan
    for _ in range(64):
        end = data.find(b'\n', offset)
        if end < 0:
            break
        line = data[offset:end].strip()
        offset = end + 1
        if line.startswith(b'res '):
            resolution = float(line.split()[1])
        if line == b'data':
            if not (math.isfinite(resolution) and resolution > 0):
                raise OctreeReadError(f'{path}: .bt header has no positive "res" line')
            return resolution, offset
    raise OctreeReadError(f'{path}: .bt header has no "data" line')


def _inner_children(code: int) -> tuple[int, ...]:
    """Indices, in reverse order, of the children of a node's 16-bit ``code`` that are inner nodes."""
    return tuple(i for i in range(7, -1, -1) if code >> (2 * i) & 3 == 3)


def decode_leaves(stream: bytes, offset: int = 0, path: str = '.bt') -> tuple[IntArray, IntArray, BoolArray]:
    """Leaves of a .bt node stream: (L, 3) lowest finest-level keys (x, y, z), (L,) sizes in voxels, (L,) occupied.

    The Python loop visits the inner nodes only (recording each node's corner, size and code); the leaves are
    expanded from the codes with numpy. Raises :class:`OctreeReadError` when the stream ends inside a node (a
    truncated file) or a node lies below the finest level.
    """
    table: dict[int, tuple[int, ...]] = {}
    nodes: list[tuple[int, int, int, int, int]] = []
    stack = [(0, 0, 0, 1 << TREE_DEPTH)]
    end = len(stream)
    pos = offset
    while stack:  # bounded: each pass consumes two bytes of the stream
        x, y, z, size = stack.pop()
        if pos + 2 > end:
            raise OctreeReadError(f'{path}: tree data truncated at byte {pos}')
        if size < 2:
            raise OctreeReadError(f'{path}: an inner node below the finest level (corrupt tree data)')
        code = stream[pos] | stream[pos + 1] << 8
        pos += 2
        nodes.append((x, y, z, size, code))
        inner = table.get(code)
        if inner is None:
            inner = table[code] = _inner_children(code)
        half = size >> 1
        for i in inner:
            stack.append((x + half * (i & 1), y + half * (i >> 1 & 1), z + half * (i >> 2 & 1), half))
    table_nodes = np.array(nodes, dtype=np.int64).reshape(-1, 5)
    child = np.arange(8)
    status = table_nodes[:, 4:5] >> (2 * child) & 3
    node, index = np.nonzero((status == 1) | (status == 2))
    half = table_nodes[node, 3] >> 1
    bits = np.stack([index & 1, index >> 1 & 1, index >> 2 & 1], axis=1)
    keys = table_nodes[node, :3] + half[:, None] * bits
    return keys, half, status[node, index] == 2


def _paint(shape: tuple[int, int, int], lo: IntArray, size: IntArray, occupied: BoolArray) -> npt.NDArray[np.int8]:
    """(nx, ny, nz) int8 grid: 0 unknown, 1 free, 2 occupied, from the leaves ``lo .. lo + size`` (indices).

    Finest leaves (most of them) are written by one fancy-index assignment; a pruned leaf by one slice
    assignment each (at most one Python step per pruned leaf, whatever its size).
    """
    grid = np.zeros(shape, dtype=np.int8)
    value = np.where(occupied, 2, 1).astype(np.int8)
    fine = size == 1
    grid[lo[fine, 0], lo[fine, 1], lo[fine, 2]] = value[fine]
    for (x, y, z), n, v in zip(lo[~fine].tolist(), size[~fine].tolist(), value[~fine].tolist(), strict=True):
        grid[x:x + n, y:y + n, z:z + n] = v
    return grid


def read_voxels(path: str) -> OctreeVoxels:
    """Read the .bt at ``path`` into an :class:`OctreeVoxels` covering all its leaves.

    Raises
    ------
    OctreeReadError
        Missing file, not an OcTree .bt, truncated data, or a grid over :data:`MAX_VOXELS`.
    """
    _check_header(path)
    with open(path, 'rb') as stream:
        data = stream.read()
    resolution, offset = _header(data, path)
    keys, sizes, occupied = decode_leaves(data, offset, path)
    if not len(sizes):
        raise OctreeReadError(f'{path}: the octree has no leaves')
    base = keys.min(axis=0)
    shape = tuple(int(v) for v in (keys + sizes[:, None]).max(axis=0) - base)
    if math.prod(shape) > MAX_VOXELS:
        raise OctreeReadError(f'{path}: {shape[0]} x {shape[1]} x {shape[2]} voxels exceed {MAX_VOXELS}')
    grid = _paint((shape[0], shape[1], shape[2]), keys - base, sizes, occupied)
    return OctreeVoxels(occupied=grid == 2, known=grid > 0, resolution=resolution,
                        lower=(base - KEY_CENTRE).astype(float) * resolution)
