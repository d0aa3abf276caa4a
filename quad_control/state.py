"""The rigid-body state exchanged between the simulator, the controllers and the nodes."""
from dataclasses import dataclass, field

import numpy as np

from quad_control import frames


@dataclass
class RigidBodyState:
    """State of the UAV in world NED with the body frame FRD.

    Attributes
    ----------
    position : (3,) world NED position of the centre of mass [m].
    velocity : (3,) world NED linear velocity [m/s].
    rotation : (3, 3) rotation body FRD -> world NED.
    angular_velocity : (3,) angular velocity in body FRD [rad/s].
    """

    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    angular_velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @property
    def euler(self):
        """ZYX Euler angles ``(roll, pitch, yaw)`` of the body FRD in world NED [rad]."""
        return frames.rotation_to_euler(self.rotation)

    def is_finite(self):
        """True when every entry is a finite number."""
        return all(np.all(np.isfinite(a)) for a in
                   (self.position, self.velocity, self.rotation, self.angular_velocity))

    def to_enu(self):
        """The same state expressed in world ENU with the body frame FLU (a new object)."""
        return RigidBodyState(
            position=frames.ned_to_enu(self.position),
            velocity=frames.ned_to_enu(self.velocity),
            rotation=frames.rotation_ned_to_enu(self.rotation),
            angular_velocity=frames.frd_to_flu(self.angular_velocity),
        )

    from_enu = to_enu
    """ENU/FLU -> NED/FRD is the same involution as NED -> ENU."""
