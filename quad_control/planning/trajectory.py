"""Sampled trajectories of the flat outputs (position, yaw) with their derivatives, in world NED."""
from dataclasses import dataclass, fields

import numpy as np


@dataclass
class TrajectoryArrays:
    """A trajectory as arrays of N samples (world NED).

    Attributes
    ----------
    dt : (N,) sample time of each point [s]: the time separating point k from point k-1 (``dt[0]`` may be 0).
        This is TrajectoryPoint.t; point k is due ``cumsum(dt)[k]`` after the trajectory starts.
    position : (N, 3) [m].
    yaw : (N,) [rad], wrapped to (-pi, pi].
    velocity : (N, 3) [m/s].
    yaw_rate : (N,) [rad/s].
    acceleration : (N, 3) [m/s^2].
    yaw_acceleration : (N,) [rad/s^2].
    """

    dt: np.ndarray
    position: np.ndarray
    yaw: np.ndarray
    velocity: np.ndarray
    yaw_rate: np.ndarray
    acceleration: np.ndarray
    yaw_acceleration: np.ndarray

    def __len__(self):
        return len(self.dt)

    @property
    def times(self):
        """(N,) time of each point from the start of the trajectory [s]."""
        return np.cumsum(self.dt)

    @property
    def duration(self):
        """Time from the first to the last point [s]."""
        return float(np.sum(self.dt[1:])) if len(self.dt) else 0.0

    def is_finite(self):
        """True when every array holds only finite numbers."""
        return all(np.all(np.isfinite(getattr(self, f.name))) for f in fields(self))

    @classmethod
    def empty(cls):
        return cls(np.zeros(0), np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3)), np.zeros(0),
                   np.zeros((0, 3)), np.zeros(0))

    @classmethod
    def concatenate(cls, parts):
        """One trajectory made of ``parts`` in order (arrays stacked; no point is dropped)."""
        parts = [p for p in parts if len(p)]
        if not parts:
            return cls.empty()
        return cls(*(np.concatenate([getattr(p, f.name) for p in parts]) for f in fields(cls)))
