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
import numpy as np
from scipy.linalg import expm


SCALAR_SIZE = 8
"""Inputs of at most this many elements are updated on Python floats (faster than numpy's per-call cost)."""


class LP2Filter:
    """Second-order low-pass filter over numpy arrays of any fixed shape.

    Parameters
    ----------
    k1, k2 : bandwidths of the two poles [rad/s], both > 0.
    rate : internal integration rate [Hz] (> 0).
    warmup_steps : internal steps the first input is processed for before the first output, or None to start
        at the first input's steady state.
    """

    def __init__(self, k1, k2, rate, warmup_steps=None):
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
        self._maps = {}
        self._scalars = {}
        self.reset()

    def reset(self):
        """Forget the state: the next input is treated as the first one (warm-up again)."""
        self.value = None
        self.rate_of_change = None
        self.acceleration = None

    def discrete_map(self, steps):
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

    def steps_for(self, dt):
        """Internal steps covering a control period ``dt`` [s] (at least one)."""
        return max(1, int(round(dt * self.rate)))

    def update(self, u, dt):
        """Feed one input held for ``dt`` [s]; returns ``(y, y_dot, y_ddot)`` with the shape of ``u``.

        The returned arrays are the filter's own state: copy them if they are to be kept.
        """
        u = np.asarray(u, dtype=float)
        if self.value is not None and u.size <= SCALAR_SIZE:
            self._update_scalars(u, dt)
            return self.value, self.rate_of_change, self.acceleration
        if self.value is None:
            self._warm_up(u)
        else:
            (a11, a12), (a21, a22), (b1, b2) = self._coefficients(self.steps_for(dt))
            y, yd = self.value, self.rate_of_change
            self.value, self.rate_of_change = a11 * y + a12 * yd + b1 * u, a21 * y + a22 * yd + b2 * u
        self.acceleration = self._a0 * (u - self.value) - self._a1 * self.rate_of_change
        return self.value, self.rate_of_change, self.acceleration

    def _update_scalars(self, u, dt):
        """The update above, element by element on Python floats: for the controllers' 2- and 6-element inputs
        one numpy call costs more than the arithmetic it does."""
        (a11, a12), (a21, a22), (b1, b2) = self._coefficients(self.steps_for(dt))
        a0, a1 = self._a0, self._a1
        values, rates, accelerations = [], [], []
        state = zip(self.value.ravel().tolist(), self.rate_of_change.ravel().tolist(), u.ravel().tolist(),
                    strict=True)
        for y, yd, ui in state:
            y, yd = a11 * y + a12 * yd + b1 * ui, a21 * y + a22 * yd + b2 * ui
            values.append(y)
            rates.append(yd)
            accelerations.append(a0 * (ui - y) - a1 * yd)
        shape = u.shape
        self.value = np.array(values).reshape(shape)
        self.rate_of_change = np.array(rates).reshape(shape)
        self.acceleration = np.array(accelerations).reshape(shape)

    def _warm_up(self, u):
        if self.warmup_steps is None:
            self.value, self.rate_of_change = u.copy(), np.zeros_like(u)
            return
        # From rest, the held first input drives the state to Bd u after the warm-up steps.
        b1, b2 = self._coefficients(self.warmup_steps)[2] if self.warmup_steps else (0.0, 0.0)
        self.value, self.rate_of_change = b1 * u, b2 * u

    def _coefficients(self, steps):
        cached = self._scalars.get(steps)
        if cached is None:
            ad, bd = self.discrete_map(steps)
            # Python floats: scalar * small array is cheaper than a 2x2 matrix product per control step.
            cached = (tuple(ad[0].tolist()), tuple(ad[1].tolist()), tuple(bd.tolist()))
            self._scalars[steps] = cached
        return cached

    def frequency_response(self, omega):
        """Continuous-time H(j omega) (complex, shape of ``omega``) of the filtered output."""
        s = 1j * np.asarray(omega, dtype=float)
        return self._a0 / (s * s + self._a1 * s + self._a0)
