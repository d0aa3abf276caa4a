"""LP2Filter against the analytic transfer function k1 k2 / ((s + k1)(s + k2)) (report section 1.2.2)."""
import numpy as np
import pytest

from quad_control.control.lp2filter import LP2Filter

DT = 1e-3


def run(filt, signal, dt=DT):
    """Feed samples (N, ...) and stack the outputs (y, y_dot, y_ddot), each (N, ...)."""
    out = [tuple(np.array(o, copy=True) for o in filt.update(u, dt)) for u in signal]
    return tuple(np.array(x) for x in zip(*out, strict=True))


def step_response(k1, k2, t):
    """Unit-step response of two real poles and its first two derivatives (partial fractions)."""
    a, b = np.exp(-k1 * t), np.exp(-k2 * t)
    y = 1.0 - (k2 * a - k1 * b) / (k2 - k1)
    yd = k1 * k2 * (a - b) / (k2 - k1)
    ydd = k1 * k2 * (k2 * b - k1 * a) / (k2 - k1)
    return y, yd, ydd


def test_dc_gain_is_one_and_derivatives_vanish():
    filt = LP2Filter(100.0, 10.0, 50000.0, warmup_steps=0)
    y, yd, ydd = run(filt, np.full(3000, 2.5))
    assert y[-1] == pytest.approx(2.5, abs=1e-9)
    assert yd[-1] == pytest.approx(0.0, abs=1e-8)
    assert ydd[-1] == pytest.approx(0.0, abs=1e-6)


def test_step_response_and_derivatives_match_the_analytic_solution():
    k1, k2 = 100.0, 10.0
    filt = LP2Filter(k1, k2, 1000.0, warmup_steps=0)
    y, yd, ydd = run(filt, np.ones(500))
    t = DT * np.arange(500)  # the first update starts from rest; each later one holds its input one period
    y_ref, yd_ref, ydd_ref = step_response(k1, k2, t)
    # Zero-order hold of a constant input is exact: agreement to rounding.
    np.testing.assert_allclose(y, y_ref, atol=1e-12)
    np.testing.assert_allclose(yd, yd_ref, atol=1e-9)
    np.testing.assert_allclose(ydd, ydd_ref, atol=1e-6)


@pytest.mark.parametrize('omega', [3.0, 10.0, 30.0, 100.0])
def test_sine_gain_and_phase_match_the_transfer_function(omega):
    k = 30.0  # critically damped: |H(j k)| = 1/2, phase -pi/2 at the cutoff k
    filt = LP2Filter(k, k, 10000.0)
    t = DT * np.arange(int(6.0 / DT))
    y, yd, ydd = run(filt, np.sin(omega * t))
    h = filt.frequency_response(omega)
    tail = t > 3.0  # past the transient
    # Each sample is held over the period that ends at it, i.e. the sine as seen half a period early.
    lag = -0.5 * DT
    expected = np.abs(h) * np.sin(omega * (t - lag) + np.angle(h))
    np.testing.assert_allclose(y[tail], expected[tail], atol=2e-3 * max(np.abs(h), 0.05))
    expected_d = omega * np.abs(h) * np.cos(omega * (t - lag) + np.angle(h))
    np.testing.assert_allclose(yd[tail], expected_d[tail], atol=5e-3 * omega * np.abs(h) + 1e-3)
    assert np.max(np.abs(ydd[tail])) == pytest.approx(omega ** 2 * np.abs(h), rel=0.05)


def test_cutoff_of_a_critically_damped_filter_halves_the_amplitude():
    filt = LP2Filter(20.0, 20.0, 1000.0)
    assert abs(filt.frequency_response(20.0)) == pytest.approx(0.5)
    assert np.angle(filt.frequency_response(20.0)) == pytest.approx(-np.pi / 2)


def test_first_derivative_is_the_derivative_of_the_output():
    filt = LP2Filter(50.0, 20.0, 5000.0)
    t = DT * np.arange(2000)
    y, yd, _ = run(filt, np.sign(np.sin(3.0 * t)))
    # Trapezoidal integral of y_dot reproduces y (both are exact samples of the same continuous state).
    integral = y[0] + np.concatenate([[0.0], np.cumsum(0.5 * (yd[1:] + yd[:-1]) * DT)])
    np.testing.assert_allclose(integral, y, atol=2e-3)


def test_steady_state_warm_up_has_no_transient():
    filt = LP2Filter(100.0, 10.0, 50000.0)
    y, yd, ydd = run(filt, np.full(50, 0.3))
    np.testing.assert_allclose(y, 0.3, atol=1e-12)
    np.testing.assert_allclose(yd, 0.0, atol=1e-12)
    np.testing.assert_allclose(ydd, 0.0, atol=1e-9)


def test_warm_up_steps_process_the_first_sample_from_rest():
    k1, k2, rate, steps = 100.0, 10.0, 1000.0, 40
    filt = LP2Filter(k1, k2, rate, warmup_steps=steps)
    y, yd, _ = filt.update(1.0, DT)
    y_ref, yd_ref, _ = step_response(k1, k2, steps / rate)
    assert float(y) == pytest.approx(y_ref, abs=1e-12)
    assert float(yd) == pytest.approx(yd_ref, abs=1e-9)


def test_internal_rate_sets_the_steps_but_not_the_exact_result():
    fast, slow = LP2Filter(80.0, 40.0, 50000.0, 0), LP2Filter(80.0, 40.0, 1000.0, 0)
    assert fast.steps_for(DT) == 50 and slow.steps_for(DT) == 1
    signal = np.cos(np.arange(300) * 0.05)
    np.testing.assert_allclose(run(fast, signal)[0], run(slow, signal)[0], atol=1e-10)


def test_filters_arrays_of_any_shape():
    filt = LP2Filter(10.0, 10.0, 1000.0)
    y, yd, ydd = filt.update(np.ones((2, 3)), DT)
    assert y.shape == yd.shape == ydd.shape == (2, 3)
    y, _, _ = filt.update(np.zeros((2, 3)), DT)
    assert np.all(y < 1.0)


def test_reset_restarts_the_warm_up():
    filt = LP2Filter(10.0, 10.0, 1000.0)
    filt.update(5.0, DT)
    filt.reset()
    y, _, _ = filt.update(-1.0, DT)
    assert float(y) == -1.0


@pytest.mark.parametrize('args', [(0.0, 1.0, 1000.0), (1.0, -1.0, 1000.0), (1.0, 1.0, 0.0),
                                  (np.nan, 1.0, 1000.0), (1.0, 1.0, 1000.0, -3), (1.0, 1.0, 1000.0, 1.5)])
def test_bad_parameters_are_refused(args):
    with pytest.raises(ValueError, match='LP2Filter'):
        LP2Filter(*args)
