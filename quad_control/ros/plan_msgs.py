"""Planner messages: PlanRequest parsing, and Trajectory / Path / PoseArray written straight from numpy.

A Trajectory of 20 000 points costs about 0.2 s to build as genpy objects and as much again to decode; its
wire format is fixed-size (17 float64 per TrajectoryPoint), so :class:`PackedTrajectory` serialises the arrays
with one ``tobytes`` and ``quad_control.ros.wire.fast_trajectory.FastTrajectory`` decodes with one
``frombuffer``. Both are subclasses of the generated message (same type and md5sum), so publishers and
subscribers of quad_control/Trajectory interoperate with them. The same holds for :class:`PackedPath`
(nav_msgs/Path) and :class:`PackedPoseArray`.
"""
import math
import struct

import numpy as np
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Path

from quad_control.frames import yaw_from_quaternion
from quad_control.mapping.occupancy import OccupancyMap
from quad_control.msg import PlanRequest, Trajectory
from quad_control.ros.map_msgs import MapMessageError, occupancy_from_msg
from quad_control.ros.wire.fast_trajectory import POINT_FIELDS


def request_from_msg(msg):
    """(waypoints (N, 4) NED, steady times (M,), OccupancyMap or None) from a quad_control/PlanRequest."""
    q = np.array([(p.position.x, p.position.y, p.position.z, p.yaw) for p in msg.q], dtype=float).reshape(-1, 4)
    steady = np.array(msg.steadyTime, dtype=float).reshape(-1)
    return q, steady, occupancy_from_msg(msg.map)


class FastPlanRequest(PlanRequest):
    """Subscriber-side quad_control/PlanRequest decoded with numpy (the map's int8[] with one frombuffer).

    After ``deserialize``: ``waypoints`` (N, 4) NED, ``steady`` (M,), ``occupancy`` (OccupancyMap or None for
    an empty map) and ``error`` (None, or why the message is malformed: the node reports it instead of rospy
    dropping the message). ``q``, ``steadyTime`` and ``map`` stay empty.
    """

    __slots__ = ('waypoints', 'steady', 'occupancy', 'error')

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.waypoints, self.steady, self.occupancy, self.error = np.zeros((0, 4)), np.zeros(0), None, None

    def deserialize(self, str):  # noqa: A002 - genpy's signature
        try:
            self.waypoints, self.steady, self.occupancy = _decode_request(memoryview(str))
            self.error = None
        except (struct.error, ValueError, MapMessageError) as err:
            self.error = f'malformed PlanRequest: {err}'
        return self


def _decode_request(buf):
    pos = 0

    def take(fmt):
        nonlocal pos
        values = struct.unpack_from(fmt, buf, pos)
        pos += struct.calcsize(fmt)
        return values

    (n,) = take('<I')
    waypoints = np.frombuffer(buf, dtype='<f8', count=4 * n, offset=pos).reshape(n, 4).copy()
    pos += 32 * n
    (m,) = take('<I')
    steady = np.frombuffer(buf, dtype='<f8', count=m, offset=pos).copy()
    pos += 8 * m
    take('<3I')  # header seq and stamp
    (frame_len,) = take('<I')
    pos += frame_len
    _, _, resolution, width, height = take('<2IfII')
    px, py, _, qx, qy, qz, qw = take('<7d')
    (cells,) = take('<I')
    if width == 0 or height == 0:
        return waypoints, steady, None
    if cells != width * height:
        raise MapMessageError(f'map data has {cells} cells, info says {width} x {height}')
    data = np.frombuffer(buf, dtype=np.int8, count=cells, offset=pos).reshape(height, width).copy()
    if not resolution > 0 or not math.isfinite(resolution):
        raise MapMessageError(f'map info.resolution must be positive, got {resolution}')
    if np.any((data < -1) | (data > 100)):
        raise MapMessageError('map data values must be -1 (unknown) or 0..100')
    yaw = yaw_from_quaternion(qx, qy, qz, qw)
    if not all(math.isfinite(v) for v in (px, py, yaw)):
        raise MapMessageError(f'map info.origin must be finite, got {(px, py, yaw)}')
    # float32 on the wire: 7 significant digits give back the map file's value (see map_msgs).
    return waypoints, steady, OccupancyMap(data=data, resolution=float(f'{resolution:.7g}'), origin=(px, py, yaw))


def trajectory_rows(traj):
    """(N, 17) float64 rows in TrajectoryPoint wire order."""
    n = len(traj)
    rows = np.zeros((n, POINT_FIELDS))
    rows[:, 0:3] = traj.position
    rows[:, 3] = traj.yaw
    rows[:, 4:7] = traj.velocity
    rows[:, 9] = traj.yaw_rate
    rows[:, 10:13] = traj.acceleration
    rows[:, 15] = traj.yaw_acceleration
    rows[:, 16] = traj.dt
    return rows


class PackedTrajectory(Trajectory):
    """A quad_control/Trajectory that serialises a :class:`TrajectoryArrays` directly (``points`` stays empty)."""

    __slots__ = ('_rows',)

    def __init__(self, traj=None):
        super().__init__()
        self._rows = trajectory_rows(traj) if traj is not None else np.zeros((0, POINT_FIELDS))

    def serialize(self, buff):
        buff.write(struct.pack('<I', len(self._rows)))
        buff.write(memoryview(np.ascontiguousarray(self._rows, dtype='<f8')).cast('B'))  # one copy, no tobytes


def _header_bytes(stamp, frame_id, seq=0):
    frame = frame_id.encode()
    return struct.pack('<3I', seq, stamp.secs, stamp.nsecs) + struct.pack('<I', len(frame)) + frame


def _poses(traj):
    """(N, 7) float64 poses: NED position and the quaternion (x, y, z, w) of the yaw about NED z."""
    poses = np.zeros((len(traj), 7))
    poses[:, 0:3] = traj.position
    poses[:, 5] = np.sin(0.5 * traj.yaw)
    poses[:, 6] = np.cos(0.5 * traj.yaw)
    return poses


class PackedPath(Path):
    """A nav_msgs/Path of a trajectory's poses (frame ``frame_id``; pose k stamped at stamp + its time)."""

    __slots__ = ('_blob',)

    def __init__(self, traj, frame_id, stamp):
        super().__init__()
        self.header.frame_id = frame_id
        self.header.stamp = stamp
        frame = frame_id.encode()
        record = np.dtype([('seq', '<u4'), ('secs', '<u4'), ('nsecs', '<u4'), ('flen', '<u4'),
                           ('frame', f'S{len(frame)}'), ('pose', '<f8', (7,))])
        rows = np.zeros(len(traj), dtype=record)
        t = stamp.to_sec() + traj.times
        rows['secs'] = np.floor(t).astype(np.uint32)
        rows['nsecs'] = np.minimum(np.round((t - np.floor(t)) * 1e9), 999999999).astype(np.uint32)
        rows['flen'] = len(frame)
        rows['frame'] = frame
        rows['pose'] = _poses(traj)
        self._blob = (_header_bytes(stamp, frame_id) + struct.pack('<I', len(traj)) + rows.tobytes())

    def serialize(self, buff):
        buff.write(self._blob)


class PackedPoseArray(PoseArray):
    """A geometry_msgs/PoseArray of a trajectory's poses."""

    __slots__ = ('_blob',)

    def __init__(self, traj, frame_id, stamp):
        super().__init__()
        self.header.frame_id = frame_id
        self.header.stamp = stamp
        poses = np.ascontiguousarray(_poses(traj), dtype='<f8')
        self._blob = _header_bytes(stamp, frame_id) + struct.pack('<I', len(traj)) + poses.tobytes()

    def serialize(self, buff):
        buff.write(self._blob)
