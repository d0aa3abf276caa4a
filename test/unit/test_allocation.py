"""Rotor allocation: exact round trips inside the limits, torque-first saturation that keeps direction."""
import numpy as np
import pytest

from quad_control.sim.allocation import RotorAllocation
from quad_control.vehicle import GRAVITY, load_vehicle


@pytest.fixture(scope='module')
def vehicle():
    return load_vehicle()


@pytest.fixture(scope='module')
def allocation(vehicle):
    return RotorAllocation(vehicle)


def test_hover_gives_four_equal_speeds_of_m_g(vehicle, allocation):
    result = allocation.allocate(vehicle.mass * GRAVITY, np.zeros(3))
    expected = np.sqrt(vehicle.mass * GRAVITY / 4.0 / vehicle.motor_constant)
    np.testing.assert_allclose(result.speeds, expected, rtol=1e-12)
    assert not result.saturated


def test_round_trip_is_exact_inside_the_limits(vehicle, allocation):
    rng = np.random.default_rng(7)
    hover = vehicle.mass * GRAVITY
    for _ in range(200):
        thrust = rng.uniform(0.5, 1.5) * hover
        torque = rng.uniform(-1.0, 1.0, 3) * np.array([0.1, 0.1, 0.02])
        result = allocation.allocate(thrust, torque)
        assert not result.saturated
        np.testing.assert_allclose(allocation.speeds_to_wrench(result.speeds), np.r_[thrust, torque],
                                   rtol=1e-9, atol=1e-12)
        fast, saturated = allocation.speeds(thrust, *torque)
        np.testing.assert_allclose(fast, result.speeds, rtol=1e-12)
        assert not saturated


def test_torque_signs_follow_the_frd_convention(vehicle, allocation):
    # Rotor order: front, left, back, right; FRD: +roll = right side down, +pitch = nose up,
    # +yaw = clockwise seen from above (speed up the counter-clockwise left/right rotors).
    hover = vehicle.mass * GRAVITY
    front, left, back, right = allocation.allocate(hover, [0.0, 0.05, 0.0]).speeds
    assert front > back and left == pytest.approx(right)
    front, left, back, right = allocation.allocate(hover, [0.05, 0.0, 0.0]).speeds
    assert left > right and front == pytest.approx(back)
    front, left, back, right = allocation.allocate(hover, [0.0, 0.0, 0.01]).speeds
    assert left > front and right > back


def test_yaw_torque_is_moment_constant_times_thrust(vehicle, allocation):
    thrusts = np.array([0.0, 1.0, 0.0, 0.0])  # the left rotor alone, counter-clockwise
    wrench = allocation.thrusts_to_wrench(thrusts)
    assert wrench[3] == pytest.approx(vehicle.moment_constant * 1.0)
    assert wrench[1] == pytest.approx(vehicle.arm_length * 1.0, rel=1e-3)  # left rotor lifts: roll right-down


def test_excess_thrust_is_clipped_keeping_the_torques(vehicle, allocation):
    torque = np.array([0.02, -0.01, 0.005])
    result = allocation.allocate(10.0 * vehicle.mass * GRAVITY, torque)
    assert result.saturated
    assert result.torque_scale == 1.0
    np.testing.assert_allclose(allocation.speeds_to_wrench(result.speeds)[1:], torque, atol=1e-9)
    assert result.speeds.max() == pytest.approx(vehicle.max_rotor_speed)
    assert result.thrust < 4.0 * allocation.max_rotor_thrust


def test_infeasible_torques_are_scaled_keeping_their_direction(vehicle, allocation):
    torque = np.array([3.0, -2.0, 0.5])  # far beyond what the rotors can give
    result = allocation.allocate(vehicle.mass * GRAVITY, torque)
    assert result.saturated and 0.0 < result.torque_scale < 1.0
    achieved = allocation.speeds_to_wrench(result.speeds)[1:]
    cosine = achieved @ torque / np.linalg.norm(achieved) / np.linalg.norm(torque)
    assert cosine == pytest.approx(1.0, abs=1e-12)
    # The largest feasible fraction: one rotor at 0 and another at its limit.
    assert result.speeds.min() == pytest.approx(0.0, abs=1e-6)
    assert result.speeds.max() == pytest.approx(vehicle.max_rotor_speed)
    assert np.all((result.speeds >= 0.0) & (result.speeds <= vehicle.max_rotor_speed))


def test_zero_thrust_with_torque_lifts_thrust_for_attitude_authority(vehicle, allocation):
    result = allocation.allocate(0.0, [0.0, 0.0, 0.01])
    assert result.saturated and result.torque_scale == 1.0
    np.testing.assert_allclose(allocation.speeds_to_wrench(result.speeds)[1:], [0.0, 0.0, 0.01], atol=1e-12)
    # The left and right rotors alone give tau_z = c (f_left + f_right).
    assert result.thrust == pytest.approx(0.01 / vehicle.moment_constant)


def test_zero_wrench_switches_the_rotors_off(allocation):
    result = allocation.allocate(0.0, np.zeros(3))
    assert not result.saturated
    np.testing.assert_array_equal(result.speeds, np.zeros(4))


def test_negative_thrust_is_clipped_to_zero(allocation):
    result = allocation.allocate(-3.0, np.zeros(3))
    assert result.saturated and result.thrust == 0.0
    np.testing.assert_array_equal(result.speeds, np.zeros(4))


@pytest.mark.parametrize('thrust, torque', [(float('nan'), [0, 0, 0]), (1.0, [0, float('inf'), 0])])
def test_non_finite_commands_are_refused(allocation, thrust, torque):
    with pytest.raises(ValueError, match='finite'):
        allocation.allocate(thrust, torque)
