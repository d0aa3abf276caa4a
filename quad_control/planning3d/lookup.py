"""3D distance fields as per-cell trilinear terms for the integration loop, plus the floor and the ceiling.

The loop is :func:`quad_control.planning.integrator.run_potentials` (the 2D planner's), which inlines
:meth:`FieldLookup3D.repulsion` and :func:`plane_force`; these are its plain references.

The loop needs, at every step, the distance and gradient of the obstacles whose range of influence reaches its
cell. Inside a lattice cell a trilinear field is ``c0 + a (ca + b (cab + c cabc) + c cac) + b (cb + c cbc) +
c cc`` with (a, b, c) the fractional offsets along (north, east, up); the eight coefficients of each of the
four fields (eta and the gradient's north, east, up components) are computed from the numpy fields when the
loop first enters the cell and cached as Python floats: a step costs a few float operations per active
obstacle whatever the obstacle's size.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from quad_control.planning.field_lookup import LeftMap
from quad_control.planning3d.distance import DistanceFields3D

if TYPE_CHECKING:
    from quad_control.planning3d.config import Planner3DConfig

Terms = tuple[float, ...]
"""One obstacle in a cell: 8 coefficients each of eta, gradient north, east, up, then eta0 (33 floats)."""
CellTerms = tuple[tuple[Terms, ...], int]

__all__ = ['CellTerms', 'FieldLookup3D', 'LeftMap', 'Planes', 'Terms', 'plane_force']


class FieldLookup3D:
    """Per-cell trilinear terms of the 3D distance fields (cached on first use).

    Parameters
    ----------
    fields : DistanceFields3D
    kr, gamma : float
        Repulsive gain and exponent of Eq. (2.2).
    """

    def __init__(self, fields: DistanceFields3D, kr: float, gamma: float) -> None:
        self.fields = fields
        self.kr = float(kr)
        self.gamma = float(gamma)
        self.shape = fields.shape
        self.dims = 3
        """Dimension of the fields' gradients (the integration loop's repulsion is 3D)."""
        self.lattice = tuple(self.shape)
        self.north0, self.east0, self.up0 = (float(v) for v in fields.origin)
        self.inv_res = 1.0 / fields.resolution
        self._combos: dict[int, tuple[Any, ...]] = {0: ()}
        self._cells: dict[int, CellTerms] = {}

    def combo(self, bits: int) -> tuple[Any, ...]:
        """The obstacle fields whose bits are set in ``bits`` (cached: few distinct sets occur)."""
        entry = self._combos.get(bits)
        if entry is None:
            entry = tuple(f for m, f in enumerate(self.fields.fields) if bits >> m & 1)
            self._combos[bits] = entry
        return entry

    def cell_terms(self, i: int, j: int, k: int) -> CellTerms:
        """Trilinear coefficients of the obstacles active in lattice cell (i, j, k), and its sample-time level."""
        nn, ne, nu = self.shape
        cell = (i * ne + j) * nu + k
        terms = self._cells.get(cell)
        if terms is None:
            entries = []
            for field in self.combo(int(self.fields.active[i, j, k])):
                i0, j0, k0 = field.start
                f = field.stack[:, i - i0:i - i0 + 2, j - j0:j - j0 + 2, k - k0:k - k0 + 2].astype(float)
                c0 = f[:, 0, 0, 0]
                ca, cb, cc = f[:, 1, 0, 0] - c0, f[:, 0, 1, 0] - c0, f[:, 0, 0, 1] - c0
                cab = f[:, 1, 1, 0] - f[:, 1, 0, 0] - f[:, 0, 1, 0] + c0
                cac = f[:, 1, 0, 1] - f[:, 1, 0, 0] - f[:, 0, 0, 1] + c0
                cbc = f[:, 0, 1, 1] - f[:, 0, 1, 0] - f[:, 0, 0, 1] + c0
                cabc = (f[:, 1, 1, 1] - f[:, 1, 1, 0] - f[:, 1, 0, 1] - f[:, 0, 1, 1] + f[:, 1, 0, 0]
                        + f[:, 0, 1, 0] + f[:, 0, 0, 1] - c0)
                coeffs = np.stack([c0, ca, cb, cc, cab, cac, cbc, cabc], axis=1)
                entries.append(tuple(coeffs.ravel().tolist()) + (field.eta0,))
            terms = (tuple(entries), int(self.fields.level[i, j, k]))
            self._cells[cell] = terms
        return terms

    def repulsion(self, north: float, east: float, down: float) -> tuple[float, float, float, int]:
        """Sum of the obstacles' repulsive forces (2.2) at one NED point, and the sample-time level.

        Returns
        -------
        (fn, fe, fd, level) : the force, world NED [m/s], and the level (0, 1, 2) of section 2.1.
        """
        u = (north - self.north0) * self.inv_res
        v = (east - self.east0) * self.inv_res
        w = (-down - self.up0) * self.inv_res
        if -0.5 <= w < 0.0:  # between the ground and the lowest voxel centres: their values hold
            w = 0.0
        nn, ne, nu = self.shape
        if not (0.0 <= u < nn - 1 and 0.0 <= v < ne - 1 and 0.0 <= w < nu - 1):
            raise LeftMap(f'the path left the voxel map at NED ({north:.3f}, {east:.3f}, {down:.3f})')
        i, j, k = int(u), int(v), int(w)
        a, b, c = u - i, v - j, w - k
        terms, level = self.cell_terms(i, j, k)
        fn = fe = fu = 0.0
        for t in terms:
            eta = _value(t, 0, a, b, c)
            eta0 = t[32]
            if eta > eta0:
                continue
            gn, ge, gu = _value(t, 8, a, b, c), _value(t, 16, a, b, c), _value(t, 24, a, b, c)
            norm = (gn * gn + ge * ge + gu * gu) ** 0.5
            if norm > 0.5:  # the exact gradient is a unit vector; interpolation only shortens it
                gn, ge, gu = gn / norm, ge / norm, gu / norm
            eta = max(eta, 1e-6)
            mag = self.kr / (eta * eta) * (1.0 / eta - 1.0 / eta0) ** (self.gamma - 1.0)
            fn, fe, fu = fn + mag * gn, fe + mag * ge, fu + mag * gu
        return fn, fe, -fu, level


def _value(t: Terms, o: int, a: float, b: float, c: float) -> float:
    """One trilinear field of the terms ``t`` starting at offset ``o``."""
    return (t[o] + a * (t[o + 1] + b * (t[o + 4] + c * t[o + 7]) + c * t[o + 5]) + b * (t[o + 2] + c * t[o + 6])
            + c * t[o + 3])


@dataclass(frozen=True)
class Planes:
    """Floor and ceiling of one segment: heights [m] above the ground and ranges of influence [m] (0 = off).

    A plane's range is cut, per segment, to the goal's height above the floor (below the ceiling), so that a
    goal near the ground (a landing) is still an equilibrium of (2.3).
    """

    floor: float
    floor_eta0: float
    ceiling: float
    ceiling_eta0: float

    @classmethod
    def for_goal(cls, cfg: Planner3DConfig, goal_down: float) -> Planes:
        """The planes of a segment whose goal is at NED z = ``goal_down``."""
        height = -goal_down
        return cls(cfg.minAltitude, max(min(cfg.etaFloor, height - cfg.minAltitude), 0.0),
                   cfg.maxAltitude, max(min(cfg.etaCeiling, cfg.maxAltitude - height), 0.0))


def plane_force(height: float, planes: Planes, kr: float, gamma: float) -> float:
    """Upward repulsion [m/s] of the floor and the ceiling at ``height`` [m] (Eq. (2.2) with a vertical gradient)."""
    force = 0.0
    for eta, eta0, sign in ((height - planes.floor, planes.floor_eta0, 1.0),
                            (planes.ceiling - height, planes.ceiling_eta0, -1.0)):
        if eta0 > 0.0 and eta <= eta0:
            eta = max(eta, 1e-6)
            force += sign * kr / (eta * eta) * (1.0 / eta - 1.0 / eta0) ** (gamma - 1.0)
    return force
