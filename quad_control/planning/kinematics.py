"""Sampled, acceleration-limited kinematics shared by the planner's loops: samples, bounds, one step, braking.

The report integrates q_dot = f_t(q) with Euler steps of the variable sample time of section 2.1. Here a force
(or any desired velocity) is followed with an acceleration of norm at most ``maxAcc`` (and |a_z| <=
maxVerticalAcc): v_{k+1} = v_k + sat(v_des - v_k), q_{k+1} = q_k + T (v_k + v_{k+1}) / 2. Far from saturation
this is the report's Euler step; at a segment's start (v from 0 to maxVel_p) and along the escape path's
corners it keeps the commanded acceleration bounded. Because each interval has a constant acceleration,
positions, velocities and accelerations of the samples agree exactly (a_k = (v_{k+1} - v_k) / T).
States are (x, y, z, yaw, vx, vy, vz, wz): world NED [m], yaw [rad] unwrapped inside a segment, rates.
"""
from __future__ import annotations

import math
import time
from array import array
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from quad_control.frames import wrap_angle
from quad_control.planning.arrays import FloatArray
from quad_control.planning.outcome import Segment

if TYPE_CHECKING:
    from quad_control.planning.config import PlannerConfig

COLUMNS = ('dt', 'x', 'y', 'z', 'yaw', 'vx', 'vy', 'vz', 'wz')

State = tuple[float, float, float, float, float, float, float, float]
"""(x, y, z, yaw, vx, vy, vz, wz): world NED [m], yaw [rad], their rates [m/s, rad/s]."""


class Samples:
    """Growing trajectory samples, interleaved in one ``array('d')`` (one ``extend`` per step is the cheapest
    way to grow them): per sample dt, NED position (x, y, z), yaw, velocity (vx, vy, vz), yaw rate."""

    def __init__(self) -> None:
        self.values = array('d')

    def __len__(self) -> int:
        return len(self.values) // len(COLUMNS)

    def add(self, dt: float, state: Sequence[float]) -> None:
        """Append one sample: ``state`` = (x, y, z, yaw, vx, vy, vz, wz)."""
        self.values.append(dt)
        self.values.extend(state)

    def column(self, name: str) -> FloatArray:
        """(N,) copy of one column."""
        return self.as_arrays()[name].copy()

    def as_arrays(self) -> dict[str, FloatArray]:
        """Dict of (N,) numpy views, one per column."""
        table = np.frombuffer(self.values, dtype=float).reshape(-1, len(COLUMNS))
        return {name: table[:, k] for k, name in enumerate(COLUMNS)}


class Budget:
    """Bounds of one request: integration steps and wall time (``clock`` injected for tests)."""

    def __init__(self, max_steps: int, max_time: float, clock: Callable[[], float] = time.perf_counter) -> None:
        self.max_steps = int(max_steps)
        self.clock = clock
        self.deadline = clock() + max_time
        self.steps = 0

    def exhausted(self) -> Segment | None:
        """None while within bounds, else :attr:`Segment.STEP_BOUND` or :attr:`Segment.TIME_BOUND`."""
        if self.steps >= self.max_steps:
            return Segment.STEP_BOUND
        if self.clock() > self.deadline:
            return Segment.TIME_BOUND
        return None


def _limited(dvx: float, dvy: float, dvz: float, amax: float, azmax: float,
             dt: float) -> tuple[float, float, float]:
    """Velocity change scaled to |dv| <= amax dt, then |dvz| <= azmax dt (both scalings keep direction)."""
    lim = amax * dt
    dv = math.sqrt(dvx * dvx + dvy * dvy + dvz * dvz)
    if dv > lim:
        s = lim / dv
        dvx, dvy, dvz = dvx * s, dvy * s, dvz * s
    zlim = azmax * dt
    if abs(dvz) > zlim:
        s = zlim / abs(dvz)
        dvx, dvy, dvz = dvx * s, dvy * s, dvz * s
    return dvx, dvy, dvz


def yaw_force(eyaw: float, ka: float, wmax: float) -> float:
    """Attractive yaw rate of Eq. (2.1) on the wrapped yaw error, capped to maxVel_o (0 = none)."""
    f = ka * eyaw if abs(eyaw) <= 1.0 else math.copysign(ka, eyaw)
    if wmax > 0 and abs(f) > wmax:
        f = math.copysign(wmax, f)
    return f


def step(state: State, vdes: Sequence[float], wdes: float, dt: float, cfg: PlannerConfig) -> State:
    """One acceleration-limited step towards the desired velocity ``vdes`` (3,) and yaw rate ``wdes``.

    Returns the next state (x, y, z, yaw, vx, vy, vz, wz).
    """
    x, y, z, yaw, vx, vy, vz, wz = state
    dvx, dvy, dvz = _limited(vdes[0] - vx, vdes[1] - vy, vdes[2] - vz, cfg.maxAcc, cfg.maxVerticalAcc, dt)
    dw = wdes - wz
    wlim = cfg.maxAcc * dt
    if abs(dw) > wlim:
        dw = math.copysign(wlim, dw)
    return (x + dt * (vx + 0.5 * dvx), y + dt * (vy + 0.5 * dvy), z + dt * (vz + 0.5 * dvz),
            yaw + dt * (wz + 0.5 * dw), vx + dvx, vy + dvy, vz + dvz, wz + dw)


def settle(state: State, goal_yaw: float, cfg: PlannerConfig, samples: Samples, budget: Budget,
           hold_position: bool) -> tuple[State, Segment]:
    """Finish a segment: bring velocity and yaw rate to zero (acceleration-limited), finishing the yaw.

    With ``hold_position`` the position stays put (desired velocity zero) while the yaw error is brought within
    o_eps by its attractive force; otherwise only the residual rates are braked. Samples at sampleTimeMin.

    Returns
    -------
    (state, outcome) : outcome :attr:`Segment.REACHED` or the budget's :class:`Segment`.
    """
    dt = cfg.sample_times[0]
    while True:
        budget.steps += 1
        if budget.steps % 1024 == 0:
            reason = budget.exhausted()
            if reason:
                return state, reason
        eyaw = wrap_angle(goal_yaw - state[3])
        yaw_pending = hold_position and abs(eyaw) > cfg.o_eps
        if not yaw_pending and state[4] == state[5] == state[6] == state[7] == 0.0:
            return state, Segment.REACHED
        wdes = yaw_force(eyaw, cfg.ka, cfg.maxVel_o) if yaw_pending else 0.0
        # Once a rate is within one step's acceleration of zero, the limited step lands exactly on zero.
        state = step(state, (0.0, 0.0, 0.0), wdes, dt, cfg)
        samples.add(dt, state)
