"""Conversion between nav_msgs/OccupancyGrid and :class:`OccupancyMap` (both world ENU, row 0 = lowest y)."""
import math

import numpy as np
from nav_msgs.msg import MapMetaData, OccupancyGrid

from quad_control.frames import yaw_from_quaternion
from quad_control.mapping.occupancy import OccupancyMap


class MapMessageError(ValueError):
    """An OccupancyGrid message is inconsistent (the message names the field)."""


def occupancy_from_msg(msg):
    """An :class:`OccupancyMap` from a nav_msgs/OccupancyGrid; None for an empty grid (width or height 0).

    Raises :class:`MapMessageError` when the data size, the resolution or the values are invalid.
    """
    info = msg.info
    if info.width == 0 or info.height == 0:
        return None
    if len(msg.data) != info.width * info.height:
        raise MapMessageError(f'map data has {len(msg.data)} cells, info says {info.width} x {info.height}')
    if not info.resolution > 0 or not math.isfinite(info.resolution):
        raise MapMessageError(f'map info.resolution must be positive, got {info.resolution}')
    data = np.array(msg.data, dtype=np.int8).reshape(info.height, info.width)
    if np.any((data < -1) | (data > 100)):
        raise MapMessageError('map data values must be -1 (unknown) or 0..100')
    origin = info.origin.position
    q = info.origin.orientation
    values = (origin.x, origin.y, yaw_from_quaternion(q.x, q.y, q.z, q.w))
    if not all(math.isfinite(v) for v in values):
        raise MapMessageError(f'map info.origin must be finite, got {values}')
    # info.resolution is float32 on the wire: 0.1 arrives as 0.10000000149; 7 significant digits restore the
    # value the map file gave, so a plan over /map matches one over the file.
    resolution = float(f'{info.resolution:.7g}')
    return OccupancyMap(data=data, resolution=resolution, origin=values)


def metadata_msg(occupancy, stamp=None):
    """nav_msgs/MapMetaData of an :class:`OccupancyMap` (origin yaw as a z rotation)."""
    meta = MapMetaData()
    if stamp is not None:
        meta.map_load_time = stamp
    meta.resolution = float(occupancy.resolution)
    meta.height, meta.width = (int(n) for n in occupancy.data.shape)
    meta.origin.position.x, meta.origin.position.y = float(occupancy.origin[0]), float(occupancy.origin[1])
    yaw = float(occupancy.origin[2])
    meta.origin.orientation.z, meta.origin.orientation.w = math.sin(0.5 * yaw), math.cos(0.5 * yaw)
    return meta


def occupancy_to_msg(occupancy, frame_id='world', stamp=None):
    """nav_msgs/OccupancyGrid of an :class:`OccupancyMap` in frame ``frame_id``."""
    msg = OccupancyGrid()
    msg.header.frame_id = frame_id
    if stamp is not None:
        msg.header.stamp = stamp
    msg.info = metadata_msg(occupancy, stamp)
    msg.data = np.asarray(occupancy.data, dtype=np.int8).ravel().tolist()
    return msg
