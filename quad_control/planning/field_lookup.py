"""Distance fields as per-cell bilinear terms for the integration loop (and Eq. (2.2) at one point).

The loop needs, at every step, the distance and gradient of the obstacles whose range of influence reaches
its cell. Bilinear interpolation inside a lattice cell is ``A + a (B + b D) + b C``; the four coefficients of
each field are computed from the numpy fields when the loop first enters the cell and cached as Python floats,
so that a step costs a few float operations per active obstacle and nothing is converted up front.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from quad_control.planning.distance import DistanceFields

Terms = tuple[float, ...]
"""One obstacle's bilinear coefficients in a cell: (A, B, C, D) of eta, gradient north, gradient east, then eta0."""
CellTerms = tuple[tuple[Terms, ...], int]


class LeftMap(Exception):
    """The integration left the map (the message says where)."""


class FieldLookup:
    """Per-cell bilinear terms of the distance fields, for the integration loop.

    Nothing is converted up front (a map's fields hold millions of values): the loop asks for the terms of a
    lattice cell when it enters it, and they are cached as Python floats.

    Parameters
    ----------
    fields : DistanceFields
        Per-obstacle distance fields of the map.
    kr, gamma : float
        Repulsive gain and exponent of Eq. (2.2).
    """

    def __init__(self, fields: DistanceFields, kr: float, gamma: float) -> None:
        self.fields = fields
        self.kr = float(kr)
        self.gamma = float(gamma)
        self.rows, self.cols = fields.shape
        self.dims = 2
        """Dimension of the fields' gradients (the integration loop's repulsion is horizontal)."""
        self.lattice = (self.rows, self.cols, 1)
        self.north0, self.east0 = fields.north0, fields.east0
        self.inv_res = 1.0 / fields.resolution
        # (3, h, w): eta, gradient north, gradient east of each obstacle's window.
        self.obstacles = [(np.concatenate([f.eta[None], np.moveaxis(f.gradient, -1, 0)]), f.row0, f.col0, f.eta0)
                          for f in fields.fields]
        self._combos: dict[int, tuple[Any, ...]] = {0: ()}
        self._cells: dict[int, CellTerms] = {}

    def combo(self, bits: int) -> tuple[Any, ...]:
        """The obstacle entries whose bits are set in ``bits`` (cached: few distinct sets occur)."""
        entry = self._combos.get(bits)
        if entry is None:
            entry = tuple(ob for k, ob in enumerate(self.obstacles) if bits >> k & 1)
            self._combos[bits] = entry
        return entry

    def cell_terms(self, i: int, j: int) -> CellTerms:
        """Bilinear coefficients of the obstacles active in lattice cell (i, j), and its sample-time level.

        Each obstacle gives (A, B, C, D) for eta, gradient north and gradient east, so that inside the cell
        ``value = A + a (B + b D) + b C`` with (a, b) the fractional offsets along (north, east), followed by
        eta0. Cached per cell: the integration loop recomputes them only when it enters a new cell.
        """
        cell = i * self.cols + j
        terms = self._cells.get(cell)
        if terms is None:
            entries = []
            for stack, r0, c0, eta0 in self.combo(int(self.fields.active[i, j])):
                block = stack[:, i - r0:i - r0 + 2, j - c0:j - c0 + 2]
                f00, f01, f10, f11 = block[:, 0, 0], block[:, 0, 1], block[:, 1, 0], block[:, 1, 1]
                coeffs = np.stack([f00, f10 - f00, f01 - f00, f11 - f10 - f01 + f00], axis=1)
                entries.append(tuple(coeffs.ravel().tolist()) + (eta0,))
            terms = (tuple(entries), int(self.fields.level[i, j]))
            self._cells[cell] = terms
        return terms

    def repulsion(self, north: float, east: float) -> tuple[float, float, int]:
        """Sum of the repulsive forces (2.2) and the obstacle sample-time level at one NED point.

        Returns
        -------
        (rn, re, level) : the force (north, east) [m/s] and the level (0, 1, 2) of section 2.1.
        """
        u = (north - self.north0) * self.inv_res
        v = (east - self.east0) * self.inv_res
        if not (0.0 <= u < self.rows - 1 and 0.0 <= v < self.cols - 1):
            raise LeftMap(f'the path left the map at NED ({north:.3f}, {east:.3f})')
        i, j = int(u), int(v)
        a, b = u - i, v - j
        terms, level = self.cell_terms(i, j)
        rn = re = 0.0
        for eA, eB, eC, eD, nA, nB, nC, nD, gA, gB, gC, gD, eta0 in terms:
            eta = eA + a * (eB + b * eD) + b * eC
            if eta > eta0:
                continue
            gn = nA + a * (nB + b * nD) + b * nC
            ge = gA + a * (gB + b * gD) + b * gC
            norm = math.sqrt(gn * gn + ge * ge)
            if norm > 0.5:  # the exact gradient is a unit vector; interpolation only shortens it
                gn /= norm
                ge /= norm
            eta = max(eta, 1e-6)
            mag = self.kr / (eta * eta) * (1.0 / eta - 1.0 / eta0) ** (self.gamma - 1.0)
            rn += mag * gn
            re += mag * ge
        return rn, re, level


