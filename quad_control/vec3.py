"""3-vectors and 3x3 matrices as tuples of Python floats: the scalar fast path of the 1 kHz loop.

Why this module exists (the one place this reason is written): the control tick, the estimator and the
simulator's step run once per 1 ms of simulated time, in the controller node's lockstep critical path and in
every in-process campaign flight. Their arithmetic is on 3 numbers (positions, rates, torques) and 3x3
matrices (rotations, the Euler-angle maps Q). One numpy call costs 0.3-1.5 us of interpreter and array
overhead (a ufunc on a (3,) array, ``np.array`` of three floats, ``np.clip`` on a scalar, a (3, 3) @ (3,)
product), while the arithmetic itself is a few nanoseconds: numpy's cost is the overhead, and a tick made of
some forty such calls spends most of its time creating small arrays. The same arithmetic on tuples of floats
is 5-300x cheaper per operation (bench/README.md, Micro-measurements). numpy stays the right tool for
anything that is per sample or per cell (series, maps, trajectories).

Results equal numpy's up to the last bits: a matrix product here sums left to right, numpy's (BLAS) may sum in
another order or fuse multiply-adds.

Vectors are ``Vec3 = (x, y, z)``; matrices ``Mat3`` are rows, ``((m00, m01, m02), (m10, m11, m12), (m20, m21,
m22))``. Functions accept any 3-sequence of floats (a tuple, a list, a (3,) array: :func:`floats` converts an
array once) and return tuples.
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

Vec3 = tuple[float, float, float]
"""A 3-vector as a tuple of floats (frame and unit as the name of the variable says)."""
Mat3 = tuple[Vec3, Vec3, Vec3]
"""A 3x3 matrix as a tuple of its rows."""
VecLike = Sequence[float] | np.ndarray
"""What the functions accept as a vector: a tuple or list of floats, or a (3,) array."""
ZERO: Vec3 = (0.0, 0.0, 0.0)
_NDARRAY = np.ndarray


def floats(v: VecLike) -> Vec3:
    """``v`` (a (3,) array or a 3-sequence) as a tuple of Python floats (a tuple is taken as it is)."""
    # Exact type tests first, an array before a tuple: the laws call this about 14 times per tick, mostly on
    # arrays, and isinstance() before tolist() doubled its cost (0.37 against 0.17 us).
    kind = type(v)
    if kind is _NDARRAY:
        x, y, z = v.tolist()  # type: ignore[union-attr]
        return x, y, z
    if kind is tuple:
        return v  # type: ignore[return-value]
    if isinstance(v, np.ndarray):
        x, y, z = v.tolist()
        return x, y, z
    return float(v[0]), float(v[1]), float(v[2])


def rows(m: np.ndarray | Sequence[Sequence[float]]) -> Mat3:
    """A (3, 3) array (or nested sequences) as a tuple of rows of floats."""
    if isinstance(m, np.ndarray):
        (a, b, c), (d, e, f), (g, h, i) = m.tolist()
    else:
        (a, b, c), (d, e, f), (g, h, i) = ((float(x) for x in r) for r in m)
    return (a, b, c), (d, e, f), (g, h, i)


def array(v: VecLike) -> np.ndarray:
    """A new (3,) float array of ``v`` (for callers that keep numpy's interface)."""
    return np.array(v, dtype=float)


def add(a: VecLike, b: VecLike) -> Vec3:
    """a + b."""
    return a[0] + b[0], a[1] + b[1], a[2] + b[2]


def sub(a: VecLike, b: VecLike) -> Vec3:
    """a - b."""
    return a[0] - b[0], a[1] - b[1], a[2] - b[2]


def scale(s: float, a: VecLike) -> Vec3:
    """s a."""
    return s * a[0], s * a[1], s * a[2]


def dot(a: VecLike, b: VecLike) -> float:
    """a . b."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def norm(a: VecLike) -> float:
    """Euclidean norm |a|."""
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def cross(a: VecLike, b: VecLike) -> Vec3:
    """a x b."""
    ax, ay, az = a
    bx, by, bz = b
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


def mul(m: Mat3, v: VecLike) -> Vec3:
    """m @ v."""
    x, y, z = v
    r0, r1, r2 = m
    return (r0[0] * x + r0[1] * y + r0[2] * z, r1[0] * x + r1[1] * y + r1[2] * z,
            r2[0] * x + r2[1] * y + r2[2] * z)


def mul_t(m: Mat3, v: VecLike) -> Vec3:
    """m.T @ v."""
    x, y, z = v
    r0, r1, r2 = m
    return (r0[0] * x + r1[0] * y + r2[0] * z, r0[1] * x + r1[1] * y + r2[1] * z,
            r0[2] * x + r1[2] * y + r2[2] * z)


def clip(x: float, low: float, high: float) -> float:
    """x limited to [low, high] (``np.clip`` of one number, without its array overhead)."""
    return low if x < low else high if x > high else x


def matrix(m: Mat3) -> np.ndarray:
    """A new (3, 3) float array of ``m``."""
    return np.array(m, dtype=float)
