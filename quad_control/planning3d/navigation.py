"""NavigationFunc3D (section 2.2 in 3D): a wavefront navigation function over free voxels, 26-connected.

The value of a free cell is its shortest 26-connected path length (1 per face step, sqrt(2) per edge step,
sqrt(3) per corner step, in cells) to the goal cell, by Dijkstra's algorithm over the grid graph
(scipy.sparse.csgraph). A move is allowed only when every cell of its bounding box is free, so a path never
cuts an obstacle's edge or corner. Every reachable cell other than the goal has a neighbour with a strictly
smaller value (the one its shortest path goes through): the goal is the only minimum and steepest descent
from any reachable cell ends there. Blocked and unreachable cells have the value ``inf``.
"""
from __future__ import annotations

import itertools

import numpy as np
import numpy.typing as npt
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from quad_control.types import BoolArray, IntArray

OFFSETS = np.array([d for d in itertools.product((-1, 0, 1), repeat=3) if any(d)], dtype=np.int64)
"""The 26 neighbour offsets."""
HALF = OFFSETS[[tuple(d) > (0, 0, 0) for d in OFFSETS.tolist()]]
"""13 offsets, one of each opposite pair (the graph is undirected)."""


def _shifted(free: BoolArray, d: tuple[int, int, int]) -> tuple[tuple[slice, ...], tuple[slice, ...]]:
    """Slices (of cells a, of cells a + d) over the cells where both lie inside the grid."""
    src, dst = [], []
    for n, step in zip(free.shape, d, strict=True):
        src.append(slice(max(0, -step), n - max(0, step)))
        dst.append(slice(max(0, step), n - max(0, -step)))
    return tuple(src), tuple(dst)


def move_allowed(free: BoolArray, d: tuple[int, int, int]) -> BoolArray:
    """Bool over the cells a (cropped as :func:`_shifted`): a -> a + d keeps to free cells, bounding box included."""
    src, _ = _shifted(free, d)
    ok = np.ones(free[src].shape, dtype=bool)
    axes = [axis for axis in range(3) if d[axis]]
    for r in range(len(axes) + 1):
        for subset in itertools.combinations(axes, r):
            part = tuple(d[axis] if axis in subset else 0 for axis in range(3))
            base, _ = _shifted(free, d)
            sl = tuple(slice(s.start + p, s.stop + p) for s, p in zip(base, part, strict=True))
            ok &= free[sl]
    return ok


class NavigationFunc3D:
    """Wavefront navigation function of a boolean 3D free-space grid towards one goal cell.

    Parameters
    ----------
    free : (a, b, c) bool
        True on cells the path may use.
    goal : (int, int, int)
        The goal cell; it must be free.

    Attributes
    ----------
    values : (a, b, c) float
        Path length to the goal in cells; ``inf`` where blocked or unreachable.
    """

    def __init__(self, free: npt.ArrayLike, goal: tuple[int, int, int]) -> None:
        free = np.asarray(free, dtype=bool)
        if free.ndim != 3:
            raise ValueError(f'free-space grid must be 3D, got shape {free.shape}')
        goal = (int(goal[0]), int(goal[1]), int(goal[2]))
        if not all(0 <= g < n for g, n in zip(goal, free.shape, strict=True)) or not free[goal]:
            raise ValueError(f'goal cell {goal} is outside the grid or not free')
        self.free, self.goal = free, goal
        index = np.arange(free.size).reshape(free.shape)
        rows, cols, costs = [], [], []
        for d in HALF.tolist():
            src, dst = _shifted(free, tuple(d))
            ok = move_allowed(free, tuple(d))
            rows.append(index[src][ok])
            cols.append(index[dst][ok])
            costs.append(np.full(int(ok.sum()), float(np.sqrt(np.dot(d, d)))))
        graph = coo_matrix((np.concatenate(costs), (np.concatenate(rows), np.concatenate(cols))),
                           shape=(free.size, free.size)).tocsr()
        source = int(np.ravel_multi_index(goal, free.shape))
        self.values = dijkstra(graph, directed=False, indices=source).reshape(free.shape)

    def reachable(self, cell: tuple[int, int, int]) -> bool:
        """True when ``cell`` can reach the goal."""
        return bool(np.isfinite(self.values[tuple(int(v) for v in cell)]))

    def path(self, start: tuple[int, int, int]) -> IntArray:
        """Cells (K, 3) from ``start`` to the goal by steepest descent of :attr:`values` (26-neighbourhood).

        Raises ``ValueError`` when ``start`` cannot reach the goal.
        """
        start = (int(start[0]), int(start[1]), int(start[2]))
        if not self.reachable(start):
            raise ValueError(f'cell {start} cannot reach the goal {self.goal}')
        padded = np.pad(self.values, 1, constant_values=np.inf)
        free = np.pad(self.free, 1, constant_values=False)
        cost = np.linalg.norm(OFFSETS, axis=1)
        here = np.array(start)
        cells: list[tuple[int, ...]] = [start]
        for _ in range(self.free.size):  # bounded: each step strictly descends
            if tuple(here.tolist()) == self.goal:
                break
            p = here + 1
            around = padded[p[0] + OFFSETS[:, 0], p[1] + OFFSETS[:, 1], p[2] + OFFSETS[:, 2]] + cost
            for n, d in enumerate(OFFSETS):
                # A move through a blocked cell of its bounding box is not an edge of the graph.
                if np.isfinite(around[n]) and not _box_free(free, p, d):
                    around[n] = np.inf
            n = int(np.argmin(around))
            nxt = here + OFFSETS[n]
            if not padded[tuple(nxt + 1)] < padded[tuple(p)]:
                raise RuntimeError(f'3D navigation function has a local minimum at {tuple(here.tolist())}')
            here = nxt
            cells.append(tuple(int(v) for v in here))
        return np.array(cells, dtype=np.int64)


def _box_free(free: BoolArray, p: IntArray, d: IntArray) -> bool:
    """All cells of the bounding box of the move p -> p + d are free (padded indices)."""
    lo = np.minimum(p, p + d)
    hi = np.maximum(p, p + d) + 1
    return bool(free[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]].all())
