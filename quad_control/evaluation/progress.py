"""The mission's progress line, every ``period`` of simulated time (the mission monitor logs it).

``t=30.0s phase=tracking error=0.4cm (max 2.5cm) rtf=1.00``: the simulated time, the controller's phase, the
position tracking error at the newest desired point and its maximum so far (the same pairing as the
evaluation: each desired point with the odometry of the same stamp, world NED), and the real-time factor
achieved over the period (simulated over wall seconds). :attr:`ProgressLine.slow` flags a period in which
an asked real-time factor was not held (below ``slow_ratio`` of it): a loaded machine, not a fault of the
flight, since the lockstep makes the flight itself independent of the pace.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from quad_control.types import FloatArray

PERIOD = 10.0
"""Simulated seconds between two progress lines."""
KEEP = 5000
"""Rows of odometry (5 s at 1 kHz) and of unpaired desired points kept for the pairing."""
SLOW_RATIO = 0.9
"""An achieved rtf under this fraction of the asked one is reported as not held."""


@dataclass(frozen=True)
class ProgressLine:
    """One progress report: ``t`` [s simulated], ``phase``, ``error`` and ``max_error`` [m] (NaN before the
    first desired point), ``rtf`` over the period, ``asked_rtf`` (0: as fast as possible), ``slow``."""

    t: float
    phase: str
    error: float
    max_error: float
    rtf: float
    asked_rtf: float
    slow: bool

    def text(self) -> str:
        def cm(value: float) -> str:
            return f'{100.0 * value:.1f}cm' if math.isfinite(value) else '-'
        return (f't={self.t:.1f}s phase={self.phase} error={cm(self.error)} (max {cm(self.max_error)}) '
                f'rtf={self.rtf:.2f}')

    def warning(self) -> str:
        return (f'rtf {self.rtf:.2f} over the last {PERIOD:.0f} s of simulated time is below {SLOW_RATIO:.0%} of '
                f'the asked {self.asked_rtf:g}: this machine cannot hold it (the flight is unaffected: lockstep)')


class ProgressTracker:
    """Pairs desired points with odometry as they come and says when a progress line is due.

    Parameters
    ----------
    asked_rtf : the real-time factor the simulator was asked for (0: as fast as possible, never slow).
    period : simulated seconds between lines.
    """

    def __init__(self, asked_rtf: float = 0.0, period: float = PERIOD) -> None:
        if not (math.isfinite(asked_rtf) and asked_rtf >= 0):
            raise ValueError(f'asked rtf must be a number >= 0, got {asked_rtf!r}')
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f'progress period must be > 0 s, got {period!r}')
        self.asked_rtf = float(asked_rtf)
        self.period = float(period)
        self.error = math.nan
        self.max_error = math.nan
        self._odom = np.empty((0, 4))
        self._pending = np.empty((0, 4))
        self._mark: tuple[float, float, float] | None = None  # (due sim, sim, wall) of the last line

    def add(self, odometry: FloatArray, desired: FloatArray) -> None:
        """Take the rows that came since the last call and update the errors.

        Parameters
        ----------
        odometry : (N, 4) stamp [s], x, y, z world NED [m] of new odometry messages.
        desired : (M, 4) the same for new desired points. Each pairs with the odometry of its stamp; one whose
            odometry has not come yet waits for a later call (a desired point answers its odometry, but the two
            come on different connections, read in batches). The newest :data:`KEEP` rows of each are kept.
        """
        self._odom = np.concatenate([self._odom, odometry])[-KEEP:]
        pending = np.concatenate([self._pending, desired])[-KEEP:]
        if not len(pending) or not len(self._odom):
            self._pending = pending
            return
        keys = np.round(self._odom[:, 0] * 1e6).astype(np.int64)  # stamps are whole nanoseconds of 1 ms steps
        order = np.argsort(keys, kind='stable')
        wanted = np.round(pending[:, 0] * 1e6).astype(np.int64)
        where = np.minimum(np.searchsorted(keys[order], wanted), len(keys) - 1)
        paired = keys[order][where] == wanted
        if paired.any():
            rows = order[where[paired]]
            errors = np.linalg.norm(self._odom[rows, 1:4] - pending[paired, 1:4], axis=1)
            self.error = float(errors[-1])
            top = float(errors.max())
            self.max_error = top if not math.isfinite(self.max_error) else max(self.max_error, top)
        # Older than every odometry kept: its odometry is gone (never comes); drop it.
        self._pending = pending[~paired & (wanted > keys.min())]

    def due(self, sim_time: float, wall: float, phase: str) -> ProgressLine | None:
        """The progress line when ``period`` of simulated time passed since the last one (the first call
        starts the count), else None. ``wall`` [s] is a monotonic wall clock."""
        if self._mark is None:
            self._mark = (sim_time, sim_time, wall)
            return None
        due, sim0, wall0 = self._mark
        if sim_time - due < self.period:
            return None
        # The next line is due a whole period after this one was (the batches make the calls up to 50 ms late);
        # the rtf divides the simulated time that really passed.
        self._mark = (due + self.period * math.floor((sim_time - due) / self.period), sim_time, wall)
        rtf = (sim_time - sim0) / (wall - wall0) if wall > wall0 else math.inf
        slow = self.asked_rtf > 0 and rtf < SLOW_RATIO * self.asked_rtf
        return ProgressLine(sim_time, phase or 'unknown', self.error, self.max_error, rtf, self.asked_rtf, slow)
