"""Sampled trajectories of the flat outputs (position, yaw) with their derivatives, in world NED."""
from collections.abc import Iterable
from dataclasses import dataclass, fields

import numpy as np

from quad_control.types import Points, Series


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

    dt: Series
    position: Points
    yaw: Series
    velocity: Points
    yaw_rate: Series
    acceleration: Points
    yaw_acceleration: Series

    def __len__(self) -> int:
        return len(self.dt)

    @property
    def times(self) -> Series:
        """(N,) time of each point from the start of the trajectory [s]."""
        return np.cumsum(self.dt)

    @property
    def duration(self) -> float:
        """Time from the first to the last point [s]."""
        return float(np.sum(self.dt[1:])) if len(self.dt) else 0.0

    def is_finite(self) -> bool:
        """True when every array holds only finite numbers."""
        return all(np.all(np.isfinite(getattr(self, f.name))) for f in fields(self))

    @classmethod
    def empty(cls) -> 'TrajectoryArrays':
        """A trajectory of no point."""
        return cls(np.zeros(0), np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3)), np.zeros(0),
                   np.zeros((0, 3)), np.zeros(0))

    @classmethod
    def concatenate(cls, parts: Iterable['TrajectoryArrays']) -> 'TrajectoryArrays':
        """One trajectory made of ``parts`` in order (arrays stacked; no point is dropped)."""
        kept = [p for p in parts if len(p)]
        if not kept:
            return cls.empty()
        return cls(*(np.concatenate([getattr(p, f.name) for p in kept]) for f in fields(cls)))
