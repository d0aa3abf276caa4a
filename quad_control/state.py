"""The rigid-body state exchanged between the simulator, the controllers and the nodes, and its decoding from
an odometry's pose and twist (:func:`state_from_pose_twist`: the controller node's and the in-process flights'
one decoder)."""
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from quad_control import frames
from quad_control.frames import wrap_angle
from quad_control.types import Matrix3, Vector3


@dataclass
class RigidBodyState:
    """State of the UAV: world NED with the body frame FRD, unless a name says ENU.

    The controllers, the planner's trajectories and /hummingbird/odometryNED use world NED / body FRD, the
    frames documented below. The same container also carries a state in world ENU / body FLU (PyBullet's, the
    ground-truth odometry's): :meth:`to_enu` and :meth:`to_ned` convert between the two, and whatever returns
    an ENU state says so in its name (``QuadSimulator.state_enu``).

    Attributes
    ----------
    position : (3,) world NED position of the centre of mass [m].
    velocity : (3,) world NED linear velocity [m/s].
    rotation : (3, 3) rotation body FRD -> world NED.
    angular_velocity : (3,) angular velocity in body FRD [rad/s].
    """

    position: Vector3 = field(default_factory=lambda: np.zeros(3))
    velocity: Vector3 = field(default_factory=lambda: np.zeros(3))
    rotation: Matrix3 = field(default_factory=lambda: np.eye(3))
    angular_velocity: Vector3 = field(default_factory=lambda: np.zeros(3))

    @property
    def euler(self) -> Vector3:
        """ZYX Euler angles ``(roll, pitch, yaw)`` of the body in the world frame [rad] (NED yaw for a NED
        state)."""
        return frames.rotation_to_euler(self.rotation)

    @property
    def yaw(self) -> float:
        """``euler[2]``, the same bits, without building the three angles: the heading [rad] in (-pi, pi]."""
        r = self.rotation
        return wrap_angle(math.atan2(float(r[1, 0]), float(r[0, 0])))

    def is_finite(self) -> bool:
        """True when every entry is a finite number."""
        return all(np.all(np.isfinite(a)) for a in
                   (self.position, self.velocity, self.rotation, self.angular_velocity))

    def to_enu(self) -> 'RigidBodyState':
        """This world NED / body FRD state expressed in world ENU with the body frame FLU (a new object)."""
        return self._converted()

    def to_ned(self) -> 'RigidBodyState':
        """This world ENU / body FLU state expressed in world NED with the body frame FRD (a new object)."""
        return self._converted()

    def _converted(self) -> 'RigidBodyState':
        # NED <-> ENU and FRD <-> FLU are involutions: one map serves both directions.
        return RigidBodyState(
            position=frames.ned_to_enu(self.position),
            velocity=frames.ned_to_enu(self.velocity),
            rotation=frames.rotation_ned_to_enu(self.rotation),
            angular_velocity=frames.frd_to_flu(self.angular_velocity),
        )


def state_from_pose_twist(pose: Sequence[float], twist: Sequence[float]) -> RigidBodyState:
    """:class:`RigidBodyState` of an odometry's pose and twist, in the odometry's frames (world NED / body FRD
    for /hummingbird/odometryNED), with the twist in the child (body) frame as nav_msgs/Odometry has it.

    Parameters
    ----------
    pose : (7,) ``(x, y, z, qx, qy, qz, qw)``: position [m] and the body -> world quaternion (normalised here).
    twist : (6,) ``(vx, vy, vz, wx, wy, wz)``: body-frame linear [m/s] and angular [rad/s] velocity.

    The state's velocity is ``R v`` in the world frame. Raises ValueError when a value is not finite or the
    quaternion is zero.

    The controller node (``ros.wire.raw_odometry.odometry_state``) and the in-process flights
    (``campaign.flight``) both decode with this function, so that both fly the same state to the bit. It runs
    once per 1 ms control step: the arithmetic is on floats (quad_control/vec3.py says why) but for the result
    arrays and ``R v``; the rotation is ``frames.quaternion_to_rotation``'s.
    """
    x, y, z, qx, qy, qz, qw = pose
    vx, vy, vz, wx, wy, wz = twist
    norm = qx * qx + qy * qy + qz * qz + qw * qw
    # A sum of floats is finite only when every term is (a NaN or an infinity propagates).
    if not math.isfinite(x + y + z + qx + qy + qz + qw + vx + vy + vz + wx + wy + wz) or norm < 1e-12:
        raise ValueError(f'odometry with a non-finite value or a zero quaternion: {(*pose, *twist)}')
    rotation = frames.quaternion_to_rotation((qx, qy, qz, qw))
    # numpy's product, not a sum on floats: they differ in the last bit (for 70% of random inputs), which the
    # landing's contacts turn into 0.1 mm and 11 ms of the mission's figures.
    return RigidBodyState(position=np.array((x, y, z)), velocity=rotation @ np.array((vx, vy, vz)),
                          rotation=rotation, angular_velocity=np.array((wx, wy, wz)))
