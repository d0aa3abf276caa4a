"""The occupied voxels drawn for RViz: surface voxels only, coloured by height (no rospy: plain arrays)."""
from __future__ import annotations

import numpy as np
from scipy import ndimage

from quad_control.planning3d.voxels import VoxelMap
from quad_control.types import FloatArray


def surface_voxels(vmap: VoxelMap, max_height: float | None = None) -> FloatArray:
    """NED centres (N, 3) [m] of the occupied voxels with a free face neighbour (the inside is not drawn).

    Voxels whose centre is higher than ``max_height`` [m] (e.g. unknown space counted as occupied above the
    ceiling) are left out.
    """
    occupied = vmap.occupied
    inner = ndimage.binary_erosion(occupied, border_value=1)
    centres = vmap.centres(np.argwhere(occupied & ~inner))
    if max_height is not None:
        centres = centres[-centres[:, 2] <= max_height]
    return centres


def height_colours(height: FloatArray, low: float, high: float) -> FloatArray:
    """(N, 4) RGBA in [0, 1]: blue at ``low`` through green to red at ``high`` [m] (clipped)."""
    t = np.clip((np.asarray(height, dtype=float) - low) / max(high - low, 1e-9), 0.0, 1.0)
    red = np.clip(2.0 * t - 1.0, 0.0, 1.0)
    blue = np.clip(1.0 - 2.0 * t, 0.0, 1.0)
    green = 1.0 - red - blue
    return np.stack([red, green, blue, np.ones_like(t)], axis=1)
