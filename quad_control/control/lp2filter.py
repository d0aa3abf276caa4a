"""Second-order low-pass filter giving a smoothed signal and its first two derivatives (report section 1.2.2).

The controllers use it to differentiate the desired roll and pitch of the outer loop (Eqs. (3.3)-(3.4)) and
to smooth the wrench estimate of Eq. (3.8) (section 3.3). The filter is

    H(s) = Y(s) / U(s) = k1 k2 / ((s + k1) (s + k2)),

two real poles whose inverse time constants are the bandwidths ``k1`` and ``k2`` [rad/s] (table 3.1); the
estimator filter uses one band for both poles (critically damped). In state-space form, with the state
``x = (y, y_dot)``,

    y_ddot = k1 k2 (u - y) - (k1 + k2) y_dot,

so the filtered signal, its first and its second derivative are all outputs of the same filter and are
consistent with each other (``y_dot`` is exactly the derivative of ``y``).

Discretisation: the filter integrates with the internal step ``1 / rate`` (``filterRate``/``estFilterRate``
of table 3.1); an input held for one control period ``dt`` is processed by ``round(dt * rate)`` internal
steps (the report's "filtering steps for each value"). Each internal step is the exact zero-order-hold
solution (matrix exponential), so the result is stable for every bandwidth, and the ``n`` steps are applied
as one precomputed linear map (no per-step Python loop).

Warm-up (section 3.3): to avoid the filter's start transient, the first input is processed for
``warmup_steps`` internal steps before the first output; ``warmup_steps=None`` (the default) starts the filter
at the steady state of the first input, which is the limit those repetitions converge to.
"""
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
from scipy.linalg import expm

from quad_control.types import ArrayLike, FloatArray

Coefficients = tuple[tuple[float, float], tuple[float, float], tuple[float, float]]
"""``((a11, a12), (a21, a22), (b1, b2))``: the rows of Ad and Bd as Python floats."""
Outputs = tuple[FloatArray, FloatArray, FloatArray]
"""``(y, y_dot, y_ddot)``, each with the input's shape."""
FloatOutputs = tuple[list[float], list[float], list[float]]
"""``(y, y_dot, y_ddot)`` of :meth:`LP2Filter.update_floats`, each a list of floats."""


SCALAR_SIZE = 8
"""Inputs of at most this many elements are updated on Python floats (:meth:`LP2Filter.update_floats`)."""


class LP2Filter:
    """Second-order low-pass filter over numpy arrays of any fixed shape.

    Parameters
    ----------
    k1, k2 : bandwidths of the two poles [rad/s], both > 0.
    rate : internal integration rate [Hz] (> 0).
    warmup_steps : internal steps the first input is processed for before the first output, or None to start
        at the first input's steady state.
    """

    def __init__(self, k1: float, k2: float, rate: float, warmup_steps: int | None = None) -> None:
        if not (np.isfinite(k1) and np.isfinite(k2) and k1 > 0.0 and k2 > 0.0):
            raise ValueError(f'LP2Filter bandwidths must be finite and > 0, got k1={k1}, k2={k2}')
        if not (np.isfinite(rate) and rate > 0.0):
            raise ValueError(f'LP2Filter rate must be finite and > 0 [Hz], got {rate}')
        if warmup_steps is not None and (int(warmup_steps) != warmup_steps or warmup_steps < 0):
            raise ValueError(f'LP2Filter warmup_steps must be a non-negative integer or None, got {warmup_steps}')
        self.k1, self.k2, self.rate = float(k1), float(k2), float(rate)
        self.warmup_steps = warmup_steps
        self._a0 = self.k1 * self.k2
        self._a1 = self.k1 + self.k2
        self._maps: dict[int, tuple[FloatArray, FloatArray]] = {}
        self._scalars: dict[int, Coefficients] = {}
        self.reset()

    def reset(self) -> None:
        """Forget the state: the next input is treated as the first one (warm-up again)."""
        self.value: FloatArray | None = None
        self.rate_of_change: FloatArray | None = None
        self.acceleration: FloatArray | None = None
        self._floats: FloatOutputs | None = None

    def discrete_map(self, steps: int) -> tuple[FloatArray, FloatArray]:
        """(Ad (2, 2), Bd (2,)) advancing ``x = (y, y_dot)`` over ``steps`` internal steps with a held input."""
        cached = self._maps.get(steps)
        if cached is None:
            a = np.array([[0.0, 1.0], [-self._a0, -self._a1]])
            # Augmenting with the input gives Ad and Bd from one matrix exponential (zero-order hold).
            aug = np.zeros((3, 3))
            aug[:2, :2] = a
            aug[1, 2] = self._a0
            phi = expm(aug * (steps / self.rate))
            cached = (phi[:2, :2].copy(), phi[:2, 2].copy())
            self._maps[steps] = cached
        return cached

    def steps_for(self, dt: float) -> int:
        """Internal steps covering a control period ``dt`` [s] (at least one)."""
        return max(1, int(round(dt * self.rate)))

    def update(self, u: ArrayLike, dt: float) -> Outputs:
        """Feed one input held for ``dt`` [s]; returns ``(y, y_dot, y_ddot)`` with the shape of ``u``.

        The returned arrays are the filter's own state: copy them if they are to be kept.
        """
        u = np.asarray(u, dtype=float)
        y, yd = self.value, self.rate_of_change
        if u.size <= SCALAR_SIZE:
            shape = u.shape
            values, rates, accelerations = self.update_floats(u.ravel().tolist(), dt)
            outputs = (np.array(values).reshape(shape), np.array(rates).reshape(shape),
                       np.array(accelerations).reshape(shape))
        else:
            if y is None or yd is None:
                y, yd = self._warm_up(u)
            else:
                (a11, a12), (a21, a22), (b1, b2) = self._coefficients(self.steps_for(dt))
                y, yd = a11 * y + a12 * yd + b1 * u, a21 * y + a22 * yd + b2 * u
            outputs = y, yd, self._a0 * (u - y) - self._a1 * yd
        self.value, self.rate_of_change, self.acceleration = outputs
        return outputs

    def update_floats(self, u: Sequence[float], dt: float) -> FloatOutputs:
        """:meth:`update` of a flat list of floats (the controllers' 2- and 6-element inputs), on Python floats
        (:mod:`quad_control.vec3` says why); returns ``(y, y_dot, y_ddot)`` as lists, the filter's own state
        (read them, do not modify them). Same arithmetic as the array path, element by element."""
        state = self._floats
        if state is None:
            if self.warmup_steps is None:
                values, rates = list(u), [0.0] * len(u)
            else:
                b1, b2 = self._coefficients(self.warmup_steps)[2] if self.warmup_steps else (0.0, 0.0)
                values, rates = [b1 * ui for ui in u], [b2 * ui for ui in u]
        else:
            (a11, a12), (a21, a22), (b1, b2) = self._coefficients(self.steps_for(dt))
            values, rates = [], []
            for y, yd, ui in zip(state[0], state[1], u, strict=True):
                values.append(a11 * y + a12 * yd + b1 * ui)
                rates.append(a21 * y + a22 * yd + b2 * ui)
        a0, a1 = self._a0, self._a1
        accelerations = [a0 * (ui - y) - a1 * yd for ui, y, yd in zip(u, values, rates, strict=True)]
        self._floats = values, rates, accelerations
        return values, rates, accelerations

    def _warm_up(self, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``(y, y_dot)`` after the first input ``u`` (see the module docstring's warm-up)."""
        if self.warmup_steps is None:
            return u.copy(), np.zeros_like(u)
        # From rest, the held first input drives the state to Bd u after the warm-up steps.
        b1, b2 = self._coefficients(self.warmup_steps)[2] if self.warmup_steps else (0.0, 0.0)
        return b1 * u, b2 * u

    def _coefficients(self, steps: int) -> Coefficients:
        cached = self._scalars.get(steps)
        if cached is None:
            ad, bd = self.discrete_map(steps)
            # Python floats: scalar * small array is cheaper than a 2x2 matrix product per control step.
            (a11, a12), (a21, a22) = ad.tolist()
            b1, b2 = bd.tolist()
            cached = ((a11, a12), (a21, a22), (b1, b2))
            self._scalars[steps] = cached
        return cached

    def frequency_response(self, omega: ArrayLike) -> npt.NDArray[np.complex128]:
        """Continuous-time H(j omega) (complex, shape of ``omega``) of the filtered output."""
        s = 1j * np.asarray(omega, dtype=float)
        return self._a0 / (s * s + self._a1 * s + self._a0)
