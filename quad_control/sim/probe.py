"""The UAV's lowest point at a given tilt, as PyBullet's collision shapes place it (a check of
:mod:`quad_control.ground`, which computes it from the URDF's shapes by hand)."""
from __future__ import annotations

import math

import numpy as np
import pybullet

from quad_control.frames import flu_to_frd
from quad_control.types import Vector3
from quad_control.vehicle import VehicleModel

_HEIGHT = 1.0
"""Height [m] of the centre above the probing plane (clear of every shape at any tilt)."""


def lowest_point(model: VehicleModel, tilt: float, direction: float) -> Vector3:
    """The point of the UAV's collision shapes nearest a horizontal plane below it, tilted by ``tilt`` [rad]
    with body direction ``direction`` [rad from body x towards body y, FRD] going down: (3,) body FRD about the
    base link's origin [m]."""
    client = pybullet.connect(pybullet.DIRECT)
    try:
        uav = pybullet.loadURDF(model.urdf_path, [0.0, 0.0, _HEIGHT], useFixedBase=True,
                                flags=pybullet.URDF_MERGE_FIXED_LINKS, physicsClientId=client)
        plane = pybullet.createMultiBody(0.0, pybullet.createCollisionShape(pybullet.GEOM_PLANE,
                                                                            physicsClientId=client),
                                         physicsClientId=client)
        # The body direction in FLU (y flips); the axis z x d lowers d's side.
        dx, dy = math.cos(direction), -math.sin(direction)
        half = 0.5 * tilt
        quaternion = [-dy * math.sin(half), dx * math.sin(half), 0.0, math.cos(half)]
        pybullet.resetBasePositionAndOrientation(uav, [0.0, 0.0, _HEIGHT], quaternion, physicsClientId=client)
        points = pybullet.getClosestPoints(uav, plane, 2.0 * _HEIGHT, physicsClientId=client)
        nearest = min(points, key=lambda p: p[8])
        rotation = np.array(pybullet.getMatrixFromQuaternion(quaternion)).reshape(3, 3)
        body = rotation.T @ (np.array(nearest[5]) - np.array([0.0, 0.0, _HEIGHT]))
        return flu_to_frd(body)
    finally:
        pybullet.disconnect(client)
