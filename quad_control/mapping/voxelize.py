"""Occupancy of a box's leaves by an SDF world's bodies, from batched PyBullet ray casts (report section 1.3).

The original scanned its Gazebo scene with RotorS' ``gazebo_octomap`` plugin; here the world is loaded in a
headless PyBullet client and lines crossing the bounding box are cast along x, y and z, in both directions. Along
a line a convex body is entered where the forward ray hits it and left where the backward ray does, so the
leaves between those two points are its *volume* (not only its surface). Planes are half-spaces that rays only
see as a surface: their leaves are computed exactly instead.

The lines run through each leaf's section on an n x n pattern (``rays_per_leaf``, default 2: at a quarter and
three quarters of the leaf). A leaf is occupied when one of its lines along x, y or z crosses a body within the
leaf: every occupied leaf touches a body, every leaf whose centre lies inside one is occupied, and only a leaf
that a body overlaps by less than 1 / (2 n) of a leaf in two directions (an edge or corner) may stay free.

Leaves follow OctoMap's key grid (voxel ``i`` spans ``[i, i + 1) * leaf`` along each axis); the box covers the
leaves from the key of its lower corner to the key of its upper corner inclusive, as OctoMap's bounding-box
iterators do, so the default 20 x 20 x 5 m box centred at (0, 0, 2.51) gives 201 x 201 x 51 leaves.
"""
import itertools
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from quad_control.types import BoolArray, FloatArray, IntArray, Points
from quad_control.world import Shape, WorldModel, spawn_in_pybullet

Hits = tuple[IntArray, IntArray, Points, Points]
"""Ray hits ``(ray (M,), body (M,), position (M, 3) world ENU [m], normal (M, 3))``."""

MAX_VOXELS = 50_000_000
"""Refuse boxes with more leaves than this (a leaf size typed in the wrong unit would exhaust memory)."""
MAX_RAY_BATCH = 8192
"""Rays per ``rayTestBatch`` call (PyBullet 3.2.7 silently drops the 16384th ray of a full 16384 batch)."""
_SNAP = 1e-6
"""Fraction of a leaf within which a box corner counts as lying on a leaf boundary (absorbs round-off)."""
HIT_TOLERANCE = 2e-3
"""Distance [m] within which a ray hit counts as lying on a leaf boundary. PyBullet's ray casts on curved
shapes (GJK on the cylinder) land up to about 1 mm off the true surface, which would otherwise decide at random
whether a body reaching exactly to a leaf boundary (the arena's 0.25 m pillars on 0.1 m leaves) enters the next
leaf. Capped at a tenth of the leaf."""
_OCTOMAP_KEY_HALF_RANGE = 32768
"""OctoMap's 16-bit keys cover leaf indices -32768 .. 32767 around the origin."""


class OctomapBuildError(ValueError):
    """The bounding box, leaf size, sampling or output of an octomap build is invalid."""


@dataclass(frozen=True)
class BoundingBox:
    """An axis-aligned box in world ENU.

    Attributes
    ----------
    center : (3,) centre [m].
    size : (3,) full extents [m], each > 0.
    """

    center: tuple[float, float, float]
    size: tuple[float, float, float]

    def leaf_range(self, leaf: float) -> tuple[IntArray, IntArray]:
        """Inclusive OctoMap leaf indices ``(lo (3,), hi (3,))`` covered by the box at leaf size ``leaf`` [m].

        Raises :class:`OctomapBuildError` for a non-positive leaf, an empty or inverted box, or a box too large
        for OctoMap's keys or for :data:`MAX_VOXELS`.
        """
        center = np.asarray(self.center, dtype=float)
        size = np.asarray(self.size, dtype=float)
        if not (np.isfinite(leaf) and leaf > 0):
            raise OctomapBuildError(f'leaf size must be a positive number of metres, got {leaf}')
        if center.shape != (3,) or size.shape != (3,) or not np.all(np.isfinite(center) & np.isfinite(size)):
            raise OctomapBuildError(f'bounding box needs finite centre and size (3 each), got {self}')
        if np.any(size <= 0):
            what = 'empty' if np.any(size == 0) else 'inverted'
            raise OctomapBuildError(f'bounding box is {what}: sizes (x, y, z) = {tuple(size)} m must all be > 0')
        lo = np.floor((center - size / 2) / leaf + _SNAP).astype(np.int64)
        hi = np.floor((center + size / 2) / leaf + _SNAP).astype(np.int64)
        if lo.min() < -_OCTOMAP_KEY_HALF_RANGE or hi.max() >= _OCTOMAP_KEY_HALF_RANGE:
            raise OctomapBuildError(f'bounding box exceeds the {2 * _OCTOMAP_KEY_HALF_RANGE} leaves per axis '
                                    f'OctoMap can address at leaf {leaf} m')
        count = int(np.prod(hi - lo + 1))
        if count > MAX_VOXELS:
            raise OctomapBuildError(f'bounding box holds {count} leaves of {leaf} m, more than {MAX_VOXELS}: '
                                    'use a larger leaf size or a smaller box')
        return lo, hi


@dataclass
class VoxelGrid:
    """Occupancy of the leaves of a bounding box.

    Attributes
    ----------
    occupied : (nx, ny, nz) bool, True where a body overlaps the leaf.
    index_lo : (3,) int, OctoMap leaf index of ``occupied[0, 0, 0]``.
    leaf : leaf size [m]; leaf ``(i, j, k)`` spans ``(index_lo + (i, j, k) + [0, 1)) * leaf`` in world ENU.
    """

    occupied: BoolArray
    index_lo: IntArray
    leaf: float

    def centres(self, mask: BoolArray) -> Points:
        """World ENU centres (K, 3) [m] of the leaves where ``mask`` (nx, ny, nz) is True."""
        return (np.argwhere(mask) + self.index_lo + 0.5) * self.leaf


def _cast(client: int, start: Points, end: Points, max_hits: int) -> Hits:
    """Every hit of the rays ``start -> end`` (N, 3) as (ray (M,), body (M,), position (M, 3), normal (M, 3))."""
    import pybullet

    rays: list[IntArray] = [np.zeros(0, dtype=np.int64)]
    bodies: list[IntArray] = [np.zeros(0, dtype=np.int64)]
    positions: list[Points] = [np.zeros((0, 3))]
    normals: list[Points] = [np.zeros((0, 3))]
    pending = np.arange(len(start))
    for number in itertools.count():
        if not pending.size or number >= max_hits:
            break
        results: list[Any] = []
        for first in range(0, pending.size, MAX_RAY_BATCH):
            chosen = pending[first:first + MAX_RAY_BATCH]
            # fractionEpsilon < 0 keeps coincident hits on different bodies (the walls' shared corner faces).
            batch = pybullet.rayTestBatch(start[chosen], end[chosen], numThreads=0,
                                          reportHitNumber=number, fractionEpsilon=-1.0, physicsClientId=client)
            if len(batch) != chosen.size:
                raise RuntimeError(f'PyBullet answered {len(batch)} of {chosen.size} rays')
            results += batch
        body = np.fromiter((r[0] for r in results), dtype=np.int64, count=len(results))
        hit = body >= 0
        rays.append(pending[hit])
        bodies.append(body[hit])
        hits = [results[i] for i in np.flatnonzero(hit)]
        positions.append(np.array([r[3] for r in hits], dtype=float).reshape(-1, 3))
        normals.append(np.array([r[4] for r in hits], dtype=float).reshape(-1, 3))
        pending = pending[hit]  # PyBullet numbers a ray's hits 0, 1, ...: no n-th hit means no later one
    return (np.concatenate(rays), np.concatenate(bodies), np.concatenate(positions), np.concatenate(normals))


def _grouped(keys: IntArray, values: FloatArray, reduce: np.ufunc) -> tuple[IntArray, FloatArray]:
    """(unique keys, ``reduce`` (np.minimum or np.maximum) of ``values`` per key)."""
    unique, inverse = np.unique(keys, return_inverse=True)
    out = np.full(unique.size, np.inf if reduce is np.minimum else -np.inf)
    reduce.at(out, inverse, values)
    return unique, out


def _line_intervals(forward: Hits, backward: Hits, axis: int, n_bodies: int, leaf: float,
                    tolerance: float) -> tuple[IntArray, IntArray, IntArray]:
    """Leaf index ranges ``(line (K,), first (K,), last (K,))`` along ``axis`` filled by each body on each line.

    A body's entry is its nearest forward hit, its exit its farthest backward hit; the leaves overlapping the
    open segment between them are filled. A body seen from one side only (a ray grazing it) fills the single
    leaf just behind the hit surface, against its normal.
    Hits within ``tolerance`` [m] of a leaf boundary count as on it.
    """
    def keyed(hits: Hits) -> tuple[IntArray, FloatArray, FloatArray]:
        ray, body, position, normal = hits
        return ray * n_bodies + body, position[:, axis], normal[:, axis]

    f_key, f_s, f_n = keyed(forward)
    b_key, b_s, b_n = keyed(backward)
    entries, entry_s = _grouped(f_key, f_s, np.minimum)
    exits, exit_s = _grouped(b_key, b_s, np.maximum)
    both, in_f, in_b = np.intersect1d(entries, exits, assume_unique=True, return_indices=True)
    first = np.floor((entry_s[in_f] + tolerance) / leaf).astype(np.int64)
    last = np.ceil((exit_s[in_b] - tolerance) / leaf).astype(np.int64) - 1
    solid = last >= first  # a body only touching a leaf boundary fills nothing
    behind_f = np.floor((f_s - tolerance * np.sign(f_n)) / leaf).astype(np.int64)
    behind_b = np.floor((b_s - tolerance * np.sign(b_n)) / leaf).astype(np.int64)
    lone_f = ~np.isin(f_key, both)
    lone_b = ~np.isin(b_key, both)
    lines = np.concatenate([both[solid], f_key[lone_f], b_key[lone_b]]) // n_bodies
    firsts = np.concatenate([first[solid], behind_f[lone_f], behind_b[lone_b]])
    lasts = np.concatenate([last[solid], behind_f[lone_f], behind_b[lone_b]])
    return lines, firsts, lasts


def _fill(occupied: BoolArray, axis: int, line_index: IntArray, first: IntArray, last: IntArray) -> None:
    """Set ``occupied`` leaves ``first..last`` (box-local, clipped) along ``axis`` on the given lines.

    ``line_index`` (K, 2) holds the box-local indices of each line on the two other axes (increasing order).
    """
    n = occupied.shape[axis]
    first = np.clip(first, 0, None)
    last = np.clip(last, None, n - 1)
    keep = last >= first
    line_index, first, last = line_index[keep], first[keep], last[keep]
    lengths = last - first + 1
    offsets = np.arange(lengths.sum()) - np.repeat(np.cumsum(lengths) - lengths, lengths)
    along = np.repeat(first, lengths) + offsets
    index: list[IntArray | None] = [None, None, None]
    others = [a for a in range(3) if a != axis]
    index[axis] = along
    index[others[0]] = np.repeat(line_index[:, 0], lengths)
    index[others[1]] = np.repeat(line_index[:, 1], lengths)
    occupied[tuple(index)] = True


def _body_bounds(client: int, bodies: Iterable[int]) -> FloatArray:
    """World ENU AABBs (B, 2, 3) [m] of the bodies."""
    import pybullet

    return np.array([pybullet.getAABB(body, physicsClientId=client) for body in bodies],
                    dtype=float).reshape(-1, 2, 3)


def _lines_near_bodies(coordinates: FloatArray, others: list[int], bounds: FloatArray, margin: float) -> BoolArray:
    """(M,) bool: the lines (coordinates (M, 2) on axes ``others``) that pass through a body's AABB grown by
    ``margin`` [m]; the others cannot hit anything and are not cast."""
    near = np.zeros(len(coordinates), dtype=bool)
    for lo, hi in bounds:
        near |= np.all((coordinates >= lo[others] - margin) & (coordinates <= hi[others] + margin), axis=1)
    return near


def _below_planes(planes: Sequence[Shape], shape: tuple[int, ...], index_lo: IntArray, leaf: float,
                  tolerance: float) -> BoolArray:
    """(nx, ny, nz) bool: the leaves reaching more than ``tolerance`` [m] into a plane's solid side.

    A plane (SDF ``<plane>``, PyBullet's static plane) is the half-space behind its normal; rays only ever see
    its surface, so its leaves are computed exactly instead: a leaf is inside when its lowest corner along the
    normal lies behind the plane.
    """
    below = np.zeros(shape, dtype=bool)
    axes = [(np.arange(n) + lo + 0.5) * leaf for n, lo in zip(shape, index_lo, strict=True)]
    for plane in planes:
        normal = plane.rotation @ np.asarray(plane.size, dtype=float)
        normal /= np.linalg.norm(normal)
        offset = normal @ plane.position + np.abs(normal).sum() * leaf / 2 - tolerance
        # n . centre is separable: sum the three axes' terms by broadcasting instead of forming every centre.
        depth = (normal[0] * axes[0][:, None, None] + normal[1] * axes[1][None, :, None]
                 + normal[2] * axes[2][None, None, :])
        below |= depth < offset
    return below


def _axis_lines(shape: tuple[int, ...], index_lo: IntArray, leaf: float, axis: int,
                per_leaf: int) -> tuple[IntArray, FloatArray]:
    """The sampling lines along ``axis``: (leaf indices (M, 2) on the two other axes, box-local; their
    coordinates (M, 2) [m]), ``per_leaf`` x ``per_leaf`` lines evenly spread over each leaf's cross-section."""
    others = [a for a in range(3) if a != axis]
    cells = np.stack(np.meshgrid(np.arange(shape[others[0]]), np.arange(shape[others[1]]), indexing='ij'),
                     axis=-1).reshape(-1, 1, 2)
    spread = (np.arange(per_leaf) + 0.5) / per_leaf
    offsets = np.stack(np.meshgrid(spread, spread, indexing='ij'), axis=-1).reshape(1, -1, 2)
    coordinates = (cells + index_lo[others] + offsets) * leaf
    return np.repeat(cells, per_leaf ** 2, axis=1).reshape(-1, 2), coordinates.reshape(-1, 2)


def voxelize_world(models: Sequence[WorldModel], box: BoundingBox, leaf: float,
                   log: Callable[[str], None] | None = None, rays_per_leaf: int = 2) -> tuple[VoxelGrid, int]:
    """Occupancy of the box's leaves by the world's bodies, from batched PyBullet ray casts.

    Parameters
    ----------
    models : list of :class:`quad_control.world.WorldModel` (world ENU).
    box : :class:`BoundingBox` (world ENU) [m].
    leaf : leaf size [m].
    log : callable(str) for progress messages, or None.
    rays_per_leaf : lines per leaf side and axis (1: through the leaf centres; n: n x n per leaf section,
        which catches bodies overlapping a leaf by more than 1 / (2 n) of it at an edge or corner).

    Returns
    -------
    (:class:`VoxelGrid`, number of rays cast)
    """
    import pybullet

    if int(rays_per_leaf) != rays_per_leaf or rays_per_leaf < 1:
        raise OctomapBuildError(f'rays_per_leaf must be an integer >= 1, got {rays_per_leaf}')
    log = log or (lambda message: None)
    index_lo, index_hi = box.leaf_range(leaf)
    shape = tuple(int(v) for v in index_hi - index_lo + 1)
    tolerance = min(HIT_TOLERANCE, 0.1 * leaf)
    planes = [part for model in models for part in model.shapes if part.kind == 'plane']
    occupied = _below_planes(planes, shape, index_lo, leaf, tolerance)
    solids = [WorldModel(m.name, m.static, tuple(p for p in m.shapes if p.kind != 'plane')) for m in models]
    client = pybullet.connect(pybullet.DIRECT)
    try:
        bodies = spawn_in_pybullet(solids, client)
        bounds = _body_bounds(client, bodies)
        # Rays start and end 1 m beyond the box and every body, so that they never start inside one.
        span_lo = np.min([index_lo * leaf, *bounds[:, 0]], axis=0) - 1.0
        span_hi = np.max([(index_hi + 1) * leaf, *bounds[:, 1]], axis=0) + 1.0
        max_hits = len(bodies) + 1  # a convex body is hit once per ray
        n_rays = 0
        for axis in range(3):
            others = [a for a in range(3) if a != axis]
            cells, coordinates = _axis_lines(shape, index_lo, leaf, axis, int(rays_per_leaf))
            near = _lines_near_bodies(coordinates, others, bounds, leaf)
            cells, coordinates = cells[near], coordinates[near]
            start = np.empty((len(cells), 3))
            start[:, others] = coordinates
            start[:, axis] = span_lo[axis]
            end = start.copy()
            end[:, axis] = span_hi[axis]
            forward = _cast(client, start, end, max_hits)
            backward = _cast(client, end, start, max_hits)
            n_rays += 2 * len(cells)
            lines, first, last = _line_intervals(forward, backward, axis, max(bodies, default=0) + 1, leaf,
                                                 tolerance)
            _fill(occupied, axis, cells[lines], first - index_lo[axis], last - index_lo[axis])
            log(f'rays along {"xyz"[axis]}: {2 * len(cells)} cast, {len(forward[0]) + len(backward[0])} hits')
    finally:
        pybullet.disconnect(physicsClientId=client)
    log(f'{int(occupied.sum())} of {occupied.size} leaves occupied')
    return VoxelGrid(occupied, index_lo, float(leaf)), n_rays
