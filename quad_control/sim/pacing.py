"""Pacing of the simulation against the wall clock (the ``rtf`` parameter, docs/ROS_API.md, Simulator).

``rtf > 0`` paces simulated time to ``rtf`` times the wall clock; ``rtf = 0`` runs as fast as possible. The
schedule is absolute (wall start + simulated time / rtf), so sleep overshoots do not accumulate; when the
simulation falls behind by more than ``max_lag`` (e.g. it waited for a controller), the schedule restarts from
now instead of racing to catch up.
"""
import enum
import math
import time


class Pacing(enum.Enum):
    """How simulated time relates to the wall clock."""

    REAL_TIME = 'real_time'
    """Paced: simulated time advances ``rtf`` times as fast as the wall clock."""
    AS_FAST_AS_POSSIBLE = 'as_fast_as_possible'
    """Unpaced (``rtf = 0``)."""


class Pacer:
    """Sleeps so that simulated time keeps to ``rtf`` x wall time.

    Parameters
    ----------
    rtf : real-time factor (>= 0; 0 = as fast as possible).
    clock : wall clock [s] (injected for tests); sleep : sleeping function [s].
    max_lag : wall lag [s] beyond which the schedule restarts.
    min_sleep : sleeps shorter than this [s] are skipped (their overshoot would exceed them).
    """

    def __init__(self, rtf, clock=time.monotonic, sleep=time.sleep, max_lag=0.1, min_sleep=2e-4):
        if not (math.isfinite(rtf) and rtf >= 0):
            raise ValueError(f'rtf must be a finite number >= 0 (0 = as fast as possible), got {rtf!r}')
        self.rtf = float(rtf)
        self.mode = Pacing.REAL_TIME if rtf > 0 else Pacing.AS_FAST_AS_POSSIBLE
        self._clock, self._sleep = clock, sleep
        self.max_lag, self.min_sleep = max_lag, min_sleep
        self._origin = None  # (wall, sim) of the schedule's start

    def restart(self, sim_time):
        """Start the schedule at ``sim_time`` [s] now."""
        self._origin = (self._clock(), sim_time)

    def pace(self, sim_time):
        """Sleep until the wall time of ``sim_time`` [s]; returns the time slept [s]."""
        if self.mode is Pacing.AS_FAST_AS_POSSIBLE:
            return 0.0
        if self._origin is None:
            self.restart(sim_time)
            return 0.0
        wall0, sim0 = self._origin
        ahead = wall0 + (sim_time - sim0) / self.rtf - self._clock()
        if ahead < -self.max_lag:
            self.restart(sim_time)
            return 0.0
        if ahead < self.min_sleep:
            return 0.0
        self._sleep(ahead)
        return ahead
