"""Frames: yaw wrapping, ENU/NED and FLU/FRD conversions, quaternions, Euler angles and the matrix Q."""
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from quad_control import frames
from quad_control.state import RigidBodyState

angles = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False)


@given(angles)
def test_wrap_is_in_half_open_interval_and_congruent(a):
    w = frames.wrap_angle(a)
    assert -np.pi < w <= np.pi
    assert np.isclose(np.cos(w), np.cos(a), atol=1e-9) and np.isclose(np.sin(w), np.sin(a), atol=1e-9)


def test_wrap_at_pi_and_multiples_of_two_pi():
    assert frames.wrap_angle(np.pi) == pytest.approx(np.pi)
    assert frames.wrap_angle(-np.pi) == pytest.approx(np.pi)
    assert frames.wrap_angle(3 * np.pi) == pytest.approx(np.pi)
    assert frames.wrap_angle(4 * np.pi) == pytest.approx(0.0, abs=1e-12)
    assert frames.wrap_angle(-2 * np.pi + 0.1) == pytest.approx(0.1)
    np.testing.assert_allclose(frames.wrap_angle(np.array([0.0, 2 * np.pi, -np.pi / 2])), [0, 0, -np.pi / 2],
                               atol=1e-12)


@pytest.mark.parametrize('angle, wrapped', [(math.pi, math.pi), (-math.pi, math.pi), (3 * math.pi, math.pi),
                                            (2 * math.pi, 0.0), (-4 * math.pi, 0.0), (math.pi + 0.1, -math.pi + 0.1),
                                            (-math.pi - 0.1, math.pi - 0.1)])
def test_wrap_of_a_float_at_pi_and_multiples_of_two_pi(angle, wrapped):
    result = frames.wrap_angle(angle)
    assert type(result) is float and result == pytest.approx(wrapped, abs=1e-12)


@given(st.floats(-math.pi + 1e-6, math.pi - 1e-6), st.integers(-50, 50))
def test_wrap_removes_any_number_of_turns(angle, turns):
    assert frames.wrap_angle(angle + 2 * math.pi * turns) == pytest.approx(angle, abs=1e-9)
    assert -math.pi < frames.wrap_angle(angle + 2 * math.pi * turns) <= math.pi


@given(st.lists(st.floats(min_value=-1e6, max_value=1e6, allow_nan=False), min_size=1, max_size=20))
def test_wrap_fast_float_path_gives_the_bits_of_the_array_path(values):
    """The math path (floats, numpy float64 included) and the numpy path (arrays) are one function."""
    array = frames.wrap_angle(np.array(values))
    assert array.shape == (len(values),)
    for value, expected in zip(values, array.tolist(), strict=True):
        assert frames.wrap_angle(value) == expected
        assert frames.wrap_angle(np.float64(value)) == expected
        assert frames.wrap_angle(np.array(value)) == expected  # a 0-d array gives a float too
    assert frames.wrap_angle(4) == pytest.approx(4 - 2 * math.pi) and frames.wrap_angle([0.5]).tolist() == [0.5]


@given(st.floats(-3.1, 3.1), st.floats(-1.5, 1.5), st.floats(-3.1, 3.1))
def test_yaw_from_quaternion_is_the_rotations_yaw(roll, pitch, yaw):
    q = frames.rotation_to_quaternion(frames.euler_to_rotation(roll, pitch, yaw))
    scalar = frames.yaw_from_quaternion(*q.tolist())
    assert type(scalar) is float and scalar == pytest.approx(frames.wrap_angle(yaw), abs=1e-9)


def test_yaw_from_quaternion_of_columns_matches_each_row():
    rng = np.random.default_rng(3)
    quaternions = rng.normal(size=(50, 4))
    quaternions /= np.linalg.norm(quaternions, axis=1, keepdims=True)
    yaws = frames.yaw_from_quaternion(*quaternions.T)
    assert yaws.shape == (50,)
    for q, yaw in zip(quaternions, yaws, strict=True):
        # math.atan2 and numpy's vectorised arctan2 may differ in the last bit.
        assert frames.yaw_from_quaternion(*q.tolist()) == pytest.approx(yaw, rel=0, abs=1e-15)
        assert frames.rotation_to_euler(frames.quaternion_to_rotation(q))[2] == pytest.approx(yaw, abs=1e-12)
    # ENU yaw of the spawn heading (nose east, identity) and NED yaw of the same attitude (heading east).
    assert frames.yaw_from_quaternion(0.0, 0.0, 0.0, 1.0) == 0.0
    ned = frames.rotation_to_quaternion(frames.rotation_enu_to_ned(np.eye(3)))
    assert frames.yaw_from_quaternion(*ned.tolist()) == pytest.approx(math.pi / 2)


def test_enu_ned_positions():
    # The UAV's spawn point ENU (0, -9, 0) is the mission's first waypoint NED (-9, 0, 0).
    np.testing.assert_allclose(frames.enu_to_ned([0.0, -9.0, 0.0]), [-9.0, 0.0, 0.0])
    np.testing.assert_allclose(frames.ned_to_enu([6.0, 0.0, -1.0]), [0.0, 6.0, 1.0])
    v = np.random.default_rng(0).normal(size=(5, 3))
    np.testing.assert_allclose(frames.ned_to_enu(frames.enu_to_ned(v)), v)


def test_rotations_between_frames():
    # A UAV at ENU yaw 0 (nose east) has NED yaw +pi/2 (heading east).
    r_ned = frames.rotation_enu_to_ned(np.eye(3))
    assert frames.rotation_to_euler(r_ned)[2] == pytest.approx(np.pi / 2)
    assert frames.yaw_ned_to_enu(np.pi / 2) == pytest.approx(0.0)
    # Pitching nose up is positive pitch about FLU y (left) and about FRD y (right) alike.
    r_enu = frames.euler_to_rotation(0.0, -0.2, 0.0)  # FLU: negative rotation about y lifts the nose
    roll, pitch, _ = frames.rotation_to_euler(frames.rotation_enu_to_ned(r_enu))
    assert pitch == pytest.approx(0.2) and roll == pytest.approx(0.0, abs=1e-12)


@given(st.floats(-3.1, 3.1), st.floats(-1.5, 1.5), st.floats(-3.1, 3.1))
def test_euler_quaternion_round_trip(roll, pitch, yaw):
    r = frames.euler_to_rotation(roll, pitch, yaw)
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(frames.quaternion_to_rotation(frames.rotation_to_quaternion(r)), r, atol=1e-9)
    np.testing.assert_allclose(frames.rotation_to_euler(r), [roll, pitch, frames.wrap_angle(yaw)], atol=1e-9)


def test_q_maps_euler_rates_to_body_rates():
    """omega_b = Q eta_dot, checked by differentiating R numerically: [omega]x = R^T dR/dt."""
    eta = np.array([0.3, -0.4, 1.0])
    eta_dot = np.array([0.5, -0.2, 0.7])
    h = 1e-6
    r0 = frames.euler_to_rotation(*eta)
    r1 = frames.euler_to_rotation(*(eta + h * eta_dot))
    skew = r0.T @ (r1 - r0) / h
    omega = np.array([skew[2, 1], skew[0, 2], skew[1, 0]])
    np.testing.assert_allclose(frames.euler_rate_matrix(eta[0], eta[1]) @ eta_dot, omega, atol=1e-5)
    np.testing.assert_allclose(frames.body_rates_to_euler_rates(eta, omega), eta_dot, atol=1e-5)


def test_state_to_enu_and_back():
    s = RigidBodyState(position=np.array([1.0, 2.0, -3.0]), velocity=np.array([0.1, 0.2, 0.3]),
                       rotation=frames.euler_to_rotation(0.1, 0.2, 0.3), angular_velocity=np.array([1.0, 2, 3]))
    e = s.to_enu()
    np.testing.assert_allclose(e.position, [2.0, 1.0, 3.0])
    np.testing.assert_allclose(e.velocity, [0.2, 0.1, -0.3])
    np.testing.assert_allclose(e.angular_velocity, [1.0, -2.0, -3.0])
    # NED yaw 0.3 (from north, clockwise) is ENU yaw pi/2 - 0.3; nose up is +pitch about FRD y (right) and
    # -pitch about FLU y (left); a right-wing-down roll is +roll in both.
    np.testing.assert_allclose(e.euler, [0.1, -0.2, math.pi / 2 - 0.3], atol=1e-12)
    back = e.to_ned()
    for name in ('position', 'velocity', 'rotation', 'angular_velocity'):
        np.testing.assert_array_equal(getattr(back, name), getattr(s, name))
    assert back is not s and not hasattr(RigidBodyState, 'from_enu')
    assert s.is_finite() and not RigidBodyState(position=np.array([np.nan, 0, 0])).is_finite()
