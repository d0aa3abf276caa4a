"""Array aliases of the typed core (numpy.typing), one name per shape the package passes around.

numpy's type hints carry the element type but not the shape: the alias names the shape, and each docstring
that uses one still states the frame (world ENU/NED, body FLU/FRD) and the unit. mypy (``pyproject.toml``)
checks the annotated modules; at run time the aliases are plain ``numpy.ndarray`` generics.
"""
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
"""float64 array of any shape."""
Vector3 = npt.NDArray[np.float64]
"""(3,) float64: a position, velocity, acceleration, force, torque or angular velocity."""
Matrix3 = npt.NDArray[np.float64]
"""(3, 3) float64: a rotation (body -> world) or an inertia."""
Quaternion = npt.NDArray[np.float64]
"""(4,) float64 unit quaternion ``(x, y, z, w)``, as ROS and PyBullet order it."""
Vector4 = npt.NDArray[np.float64]
"""(4,) float64: rotor speeds or thrusts, a wrench ``(u_T, tau_x, tau_y, tau_z)``, a pose (x, y, z, yaw)."""
Vector6 = npt.NDArray[np.float64]
"""(6,) float64: a generalised wrench or momentum (force (3,), torque on the Euler angles (3,))."""
Series = npt.NDArray[np.float64]
"""(N,) float64: one value per sample (times, yaws, rates)."""
Points = npt.NDArray[np.float64]
"""(N, 3) float64: one 3D point or vector per row."""
BoolArray = npt.NDArray[np.bool_]
"""bool array of any shape (masks, occupancy)."""
IntArray = npt.NDArray[np.int64]
"""int64 array of any shape (indices, labels)."""
AnyArray = npt.NDArray[Any]
"""Array of any element type (e.g. an occupancy grid's int8 cells)."""
ArrayLike = npt.ArrayLike
"""Anything numpy turns into an array (a sequence of floats, an array): an argument converted on entry."""
VectorLike = Sequence[float] | npt.NDArray[Any]
"""A short vector given as a sequence of floats or an array, read by index (e.g. a (3,) torque, a quaternion)."""

__all__ = ['AnyArray', 'ArrayLike', 'BoolArray', 'FloatArray', 'IntArray', 'Matrix3', 'Points', 'Quaternion',
           'Series', 'Vector3', 'Vector4', 'Vector6', 'VectorLike']
