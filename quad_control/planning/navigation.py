"""NavigationFunc (section 2.2): a wavefront navigation function on a grid and its descending path.

The value of a free cell is its shortest 8-connected path length (1 per side step, sqrt(2) per diagonal, in
cells) to the goal cell, computed by Dijkstra's algorithm over the grid graph (scipy.sparse.csgraph). Every
reachable cell other than the goal has a neighbour with a strictly smaller value (the one its shortest path
goes through), so the function has a single minimum, the goal, and steepest descent from any reachable cell
ends there. Blocked and unreachable cells have the value ``inf``.
"""
from __future__ import annotations

import numpy as np
import numpy.typing as npt
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from quad_control.planning.arrays import IntArray

NEIGHBOURS = ((0, 1), (1, 0), (1, 1), (1, -1))
"""Half of the 8-neighbourhood (the graph is undirected)."""


class NavigationFunc:
    """Wavefront navigation function of a boolean free-space grid towards one goal cell.

    Parameters
    ----------
    free : (h, w) bool
        True on cells the path may use.
    goal : (int, int)
        (row, col) of the goal; it must be free.

    Attributes
    ----------
    values : (h, w) float
        Path length to the goal in cells; ``inf`` where blocked or unreachable.
    """

    def __init__(self, free: npt.ArrayLike, goal: tuple[int, int]) -> None:
        free = np.asarray(free, dtype=bool)
        if free.ndim != 2:
            raise ValueError(f'free-space grid must be 2D, got shape {free.shape}')
        h, w = free.shape
        goal = (int(goal[0]), int(goal[1]))
        if not (0 <= goal[0] < h and 0 <= goal[1] < w) or not free[goal]:
            raise ValueError(f'goal cell {goal} is outside the grid or not free')
        self.free = free
        self.goal = goal
        index = np.arange(h * w).reshape(h, w)
        rows, cols, costs = [], [], []
        for dr, dc in NEIGHBOURS:
            r0, r1 = max(0, -dr), h - max(0, dr)
            c0, c1 = max(0, -dc), w - max(0, dc)
            a = index[r0:r1, c0:c1]
            b = index[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
            ok = free[r0:r1, c0:c1] & free[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
            if dr and dc:
                # No diagonal between two blocked side cells: the path must not cut an obstacle's corner.
                ok &= free[r0 + dr:r1 + dr, c0:c1] | free[r0:r1, c0 + dc:c1 + dc]
            rows.append(a[ok])
            cols.append(b[ok])
            costs.append(np.full(int(ok.sum()), np.hypot(dr, dc)))
        graph = coo_matrix((np.concatenate(costs), (np.concatenate(rows), np.concatenate(cols))),
                           shape=(h * w, h * w)).tocsr()
        self.values = dijkstra(graph, directed=False, indices=goal[0] * w + goal[1]).reshape(h, w)

    def reachable(self, cell: tuple[int, int]) -> bool:
        """True when ``cell`` (row, col) can reach the goal."""
        return bool(np.isfinite(self.values[int(cell[0]), int(cell[1])]))

    def path(self, start: tuple[int, int]) -> IntArray:
        """Cells (K, 2) from ``start`` to the goal by steepest descent of :attr:`values` (8-neighbourhood).

        Raises ``ValueError`` when ``start`` cannot reach the goal.
        """
        start = (int(start[0]), int(start[1]))
        if not self.reachable(start):
            raise ValueError(f'cell {start} cannot reach the goal {self.goal}')
        h, w = self.values.shape
        padded = np.pad(self.values, 1, constant_values=np.inf)
        free = np.pad(self.free, 1, constant_values=False)
        offsets = np.array([(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc])
        cost = np.hypot(offsets[:, 0], offsets[:, 1])
        diagonal = (offsets[:, 0] != 0) & (offsets[:, 1] != 0)
        cells = [start]
        r, c = start
        for _ in range(h * w):
            if (r, c) == self.goal:
                break
            here = self.values[r, c]
            # Value plus step cost recovers the Dijkstra relation exactly for the predecessor on a shortest path.
            around = padded[r + 1 + offsets[:, 0], c + 1 + offsets[:, 1]] + cost
            corner_cut = diagonal & ~free[r + 1 + offsets[:, 0], c + 1] & ~free[r + 1, c + 1 + offsets[:, 1]]
            around[corner_cut] = np.inf
            k = int(np.argmin(around))
            if not padded[r + 1 + offsets[k, 0], c + 1 + offsets[k, 1]] < here:
                raise RuntimeError(f'navigation function has a local minimum at {(r, c)}')
            r, c = r + int(offsets[k, 0]), c + int(offsets[k, 1])
            cells.append((r, c))
        return np.array(cells, dtype=int)
