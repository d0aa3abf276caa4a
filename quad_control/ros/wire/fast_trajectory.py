"""quad_control/Trajectory decoded with one numpy ``frombuffer`` instead of genpy's per-point objects.

Why (measured figures in :mod:`quad_control.ros.wire`): a plan of 20,000 points takes genpy a few hundred
milliseconds to decode, and the controller decodes it while the lockstep simulator waits for its next answer.
The wire format is fixed-size (17 float64 per TrajectoryPoint), so the points are one array.
The publisher's counterpart is ``quad_control.ros.plan_msgs.PackedTrajectory``.
"""
from __future__ import annotations

import struct

import numpy as np

from quad_control.msg import Trajectory
from quad_control.planning.trajectory import TrajectoryArrays

POINT_FIELDS = 17
"""float64 per TrajectoryPoint: p (x, y, z, yaw), v (linear 3, angular 3), a (linear 3, angular 3), t."""


def trajectory_from_bytes(data) -> TrajectoryArrays:
    """:class:`TrajectoryArrays` (world NED) from a serialised quad_control/Trajectory (bytes or memoryview).

    Raises ValueError when the buffer is shorter than its point count says.
    """
    (n,) = struct.unpack_from('<I', data, 0)
    if len(data) < 4 + n * POINT_FIELDS * 8:
        raise ValueError(f'trajectory message holds {len(data)} bytes, {n} points need {4 + n * POINT_FIELDS * 8}')
    rows = np.frombuffer(data, dtype='<f8', count=n * POINT_FIELDS, offset=4).reshape(n, POINT_FIELDS)
    return TrajectoryArrays(dt=rows[:, 16].copy(), position=rows[:, 0:3].copy(), yaw=rows[:, 3].copy(),
                            velocity=rows[:, 4:7].copy(), yaw_rate=rows[:, 9].copy(),
                            acceleration=rows[:, 10:13].copy(), yaw_acceleration=rows[:, 15].copy())


class FastTrajectory(Trajectory):
    """Subscriber-side quad_control/Trajectory (same type and md5sum) decoded into ``.arrays`` (a
    TrajectoryArrays); ``points`` stays empty."""

    __slots__ = ('arrays',)

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.arrays = TrajectoryArrays.empty()

    def deserialize(self, str):  # noqa: A002 - genpy's signature
        self.arrays = trajectory_from_bytes(memoryview(str))
        return self
