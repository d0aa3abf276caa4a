"""The rigid-body state exchanged between the simulator, the controllers and the nodes."""
from dataclasses import dataclass, field

import numpy as np

from quad_control import frames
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
