"""First-order motor lag: time constants up and down, limits."""
import math

import numpy as np
import pytest

from quad_control.sim.motors import MotorModel
from quad_control.vehicle import load_vehicle


@pytest.fixture
def motors():
    v = load_vehicle()
    return MotorModel(v.time_constant_up, v.time_constant_down, 1e-3, v.max_rotor_speed)


def run(motors, command, seconds):
    for _ in range(int(round(seconds / motors.dt))):
        motors.step(command)
    return motors.speeds


def test_speed_up_closes_86_percent_of_the_gap_in_two_up_time_constants(motors):
    speeds = run(motors, [500.0] * 4, 0.025)
    np.testing.assert_allclose(speeds, 500.0 * (1 - math.exp(-2)), rtol=1e-9)


def test_spin_down_is_twice_as_slow(motors):
    motors.reset([500.0] * 4)
    speeds = run(motors, [0.0] * 4, 0.025)
    np.testing.assert_allclose(speeds, 500.0 * math.exp(-1), rtol=1e-9)


def test_each_rotor_uses_its_own_direction(motors):
    motors.reset([400.0, 400.0, 400.0, 400.0])
    speeds = run(motors, [600.0, 200.0, 600.0, 200.0], 0.025)
    np.testing.assert_allclose(speeds[[0, 2]], 600.0 - 200.0 * math.exp(-2), rtol=1e-9)
    np.testing.assert_allclose(speeds[[1, 3]], 200.0 + 200.0 * math.exp(-1), rtol=1e-9)


def test_commands_are_clipped_to_the_speed_limits(motors):
    speeds = run(motors, [5000.0, -100.0, 838.0, 0.0], 1.0)
    np.testing.assert_allclose(speeds, [838.0, 0.0, 838.0, 0.0], atol=1e-6)
    assert speeds.max() <= 838.0


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match='time_constant_up'):
        MotorModel(0.0, 0.025, 1e-3, 838.0)
    motors = MotorModel(0.0125, 0.025, 1e-3, 838.0)
    with pytest.raises(ValueError, match='4'):
        motors.step([1.0, 2.0])
    with pytest.raises(ValueError, match='finite'):
        motors.reset([np.nan] * 4)
