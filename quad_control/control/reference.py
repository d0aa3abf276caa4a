"""The desired point the controllers track, and its sampling from a trajectory (world NED).

A :class:`TrajectorySampler` plays a :class:`~quad_control.planning.trajectory.TrajectoryArrays` by its
cumulative sample times (point k is due ``cumsum(dt)[k]`` after the start), interpolating linearly between the
two points around the current time. A replacing trajectory starts from the point being tracked without a jump:
the offset between that point and the new trajectory's first point is absorbed by quintic polynomials that
vanish with zero rate and acceleration: the position and yaw offsets over the blend time, the rate and
acceleration offsets (in flight only) over a short :data:`RATE_BLEND_TIME`.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from quad_control.frames import wrap_angle
from quad_control.planning.trajectory import TrajectoryArrays
from quad_control.types import ArrayLike, FloatArray, Series, Vector3


def elapsed(t: float, since: float) -> float:
    """``t - since`` [s] rounded to the nanosecond.

    Times come from message stamps, integer nanoseconds; as float seconds their difference carries the
    rounding of both, so a flight that starts later (a trajectory arriving after the simulation started) would
    compute minutely different filters and samples. Rounded, a flight shifted in time is the same bit for bit.
    """
    return round((t - since) * 1e9) / 1e9


BLEND_SPEED = 0.3
"""Peak speed [m/s] of the quintic absorbing a replacement offset (the planner's maxVel_p in config/planner.yaml);
the blend is lengthened so that a large offset is not closed faster."""
BLEND_YAW_RATE = 0.5
"""Peak yaw rate [rad/s] of the blend (the planner's maxVel_o)."""
RATE_BLEND_TIME = 0.5
"""Duration [s] of the blend absorbing velocity and acceleration offsets of a replacement in flight."""


@dataclass
class Reference:
    """Desired flat outputs at one instant (world NED).

    Attributes
    ----------
    position, velocity, acceleration : (3,) [m], [m/s], [m/s^2].
    yaw, yaw_rate, yaw_acceleration : heading psi_d [rad] and its derivatives [rad/s], [rad/s^2].
    """

    position: Vector3 = field(default_factory=lambda: np.zeros(3))
    velocity: Vector3 = field(default_factory=lambda: np.zeros(3))
    acceleration: Vector3 = field(default_factory=lambda: np.zeros(3))
    yaw: float = 0.0
    yaw_rate: float = 0.0
    yaw_acceleration: float = 0.0

    @classmethod
    def hover(cls, position: ArrayLike, yaw: float) -> 'Reference':
        """Hold ``position`` (3,) [m] and ``yaw`` [rad] at rest."""
        return cls(position=np.array(position, dtype=float), yaw=float(yaw))

    def copy(self) -> 'Reference':
        """An independent copy (its arrays are new)."""
        return Reference(self.position.copy(), self.velocity.copy(), self.acceleration.copy(), self.yaw,
                         self.yaw_rate, self.yaw_acceleration)

    def is_finite(self) -> bool:
        """True when every field is a finite number."""
        return bool(np.all(np.isfinite(self.position)) and np.all(np.isfinite(self.velocity))
                    and np.all(np.isfinite(self.acceleration))
                    and math.isfinite(self.yaw) and math.isfinite(self.yaw_rate)
                    and math.isfinite(self.yaw_acceleration))


class QuinticBlend:
    """An offset d(t), t in [0, T], per component, with given d, d', d'' at 0 and d = d' = d'' = 0 at T.

    Parameters
    ----------
    value, rate, acceleration : (K,) offset and its derivatives at t = 0.
    duration : T [s] (> 0).
    """

    def __init__(self, value: ArrayLike, rate: ArrayLike, acceleration: ArrayLike, duration: float) -> None:
        self.duration = float(duration)
        t = self.duration
        d0, v0, a0 = (np.asarray(x, dtype=float) for x in (value, rate, acceleration))
        # The end conditions fix the three highest coefficients given the three lowest.
        ends = np.array([[t ** 3, t ** 4, t ** 5],
                         [3 * t ** 2, 4 * t ** 3, 5 * t ** 4],
                         [6 * t, 12 * t ** 2, 20 * t ** 3]])
        rhs = -np.array([d0 + v0 * t + 0.5 * a0 * t * t, v0 + a0 * t, a0])
        high = np.linalg.solve(ends, rhs)
        self.coefficients = np.vstack([d0, v0, 0.5 * a0, high])          # (6, K)
        powers = np.arange(6.0)
        self._rate = self.coefficients[1:] * powers[1:, None]          # (5, K)
        self._acceleration = self._rate[1:] * powers[1:5, None]       # (4, K)

    def evaluate(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(d, d', d'') at time ``t`` [s] since the blend began, each (K,); zeros after the duration."""
        if t >= self.duration:
            zero = np.zeros(self.coefficients.shape[1])
            return zero, zero, zero
        t = max(t, 0.0)
        p = np.array([1.0, t, t * t, t ** 3, t ** 4, t ** 5])
        return p @ self.coefficients, p[:5] @ self._rate, p[:4] @ self._acceleration


class TrajectorySampler:
    """Desired point of a trajectory at a given time, by cumulative sample times, with linear interpolation.

    Parameters
    ----------
    trajectory : TrajectoryArrays (world NED), at least one point, finite.
    start_time : time [s] (same clock as :meth:`sample`) at which the trajectory starts.
    previous : the Reference tracked when the trajectory arrives, or None; its offset from the first point
        is blended out over ``blend_time`` (lengthened for large offsets, see :data:`BLEND_SPEED`).
    blend_time : minimum blend duration [s].
    from_rest : ``previous`` is the vehicle at rest (a take-off): only its position and yaw are blended, the
        reference starting with the trajectory's own rates and accelerations.
    """

    def __init__(self, trajectory: TrajectoryArrays, start_time: float, previous: Reference | None = None,
                 blend_time: float = 2.0, from_rest: bool = False) -> None:
        if len(trajectory) == 0:
            raise ValueError('trajectory has no points')
        if not trajectory.is_finite():
            raise ValueError('trajectory holds NaN or infinite values')
        if np.any(trajectory.dt < 0.0):
            raise ValueError('trajectory has a negative sample time')
        self.trajectory = trajectory
        self.start_time = float(start_time)
        self.times: Series = trajectory.times
        # Flat outputs and their derivatives as one (N, 12) block (x, y, z, unwrapped yaw; rates; accelerations)
        # with its (N - 1, 12) increments, so that interpolating a point is one multiply-add on one row.
        self._rows = np.column_stack([trajectory.position, np.unwrap(trajectory.yaw), trajectory.velocity,
                                      trajectory.yaw_rate, trajectory.acceleration, trajectory.yaw_acceleration])
        self._steps = np.diff(self._rows, axis=0)
        self._cursor = 0
        self.blends: list[QuinticBlend] = []
        if previous is not None:
            self._blend_from(previous, blend_time, from_rest)
        self.duration = max(float(self.times[-1]), max((b.duration for b in self.blends), default=0.0))
        """Time [s] from the start until the last point is due and any blend has ended."""

    def _blend_from(self, previous: Reference, blend_time: float, from_rest: bool) -> None:
        """Offsets of ``previous`` from the first point: position and yaw over the (long) blend; rate and
        acceleration over :data:`RATE_BLEND_TIME`, so that an acceleration mismatch does not build a large
        excursion over the long blend."""
        pos, vel, acc = self._rows[0, 0:4], self._rows[0, 4:8], self._rows[0, 8:12]
        d0 = np.append(previous.position - pos[:3], wrap_angle(previous.yaw - pos[3]))
        duration = max(blend_time, 1.875 * float(np.linalg.norm(d0[:3])) / BLEND_SPEED,
                       1.875 * abs(float(d0[3])) / BLEND_YAW_RATE)
        zero = np.zeros(4)
        self.blends.append(QuinticBlend(d0, zero, zero, duration))
        if not from_rest:
            v0 = np.append(previous.velocity - vel[:3], previous.yaw_rate - vel[3])
            a0 = np.append(previous.acceleration - acc[:3], previous.yaw_acceleration - acc[3])
            self.blends.append(QuinticBlend(zero, v0, a0, RATE_BLEND_TIME))

    @property
    def end_time(self) -> float:
        """Time [s] at which the last point is due and any blend has ended."""
        return self.start_time + self.duration

    def finished(self, t: float) -> bool:
        """True once the last point is due and any blend has ended at time ``t`` [s]."""
        return elapsed(t, self.start_time) >= self.duration

    def _index(self, tau: float) -> int:
        """Index k of the last point due at ``tau`` (times[k] <= tau < times[k + 1])."""
        times, k, n = self.times, self._cursor, len(self.times)
        # Time moves forward by one control period in flight: step the cursor, bisect only after jumps.
        if k + 1 < n and times[k + 1] <= tau:
            k += 1
            if k + 1 < n and times[k + 1] <= tau:
                k = int(np.searchsorted(times, tau, side='right')) - 1
        elif times[k] > tau:
            k = max(int(np.searchsorted(times, tau, side='right')) - 1, 0)
        self._cursor = k
        return k

    def sample(self, t: float, out: Reference | None = None) -> Reference:
        """The Reference due at time ``t`` [s]; written into ``out`` when given (no allocation)."""
        tau = elapsed(t, self.start_time)
        times = self.times
        if tau <= times[0]:
            row = self._rows[0]
        elif tau >= times[-1]:
            row = self._rows[-1]
        else:
            k = self._index(tau)
            span = times[k + 1] - times[k]
            w = (tau - times[k]) / span if span > 0.0 else 1.0
            row = self._rows[k] + w * self._steps[k]
        pos, vel, acc = row[0:4], row[4:8], row[8:12]
        for blend in self.blends:
            if tau < blend.duration:  # an ended blend adds zeros
                d, dv, da = blend.evaluate(tau)
                pos, vel, acc = pos + d, vel + dv, acc + da
        ref = out if out is not None else Reference()
        ref.position[:] = pos[:3]
        ref.velocity[:] = vel[:3]
        ref.acceleration[:] = acc[:3]
        ref.yaw = wrap_angle(float(pos[3]))
        ref.yaw_rate = float(vel[3])
        ref.yaw_acceleration = float(acc[3])
        return ref
