"""state.state_from_pose_twist (the controller node's and the in-process flights' one odometry decoder, on
floats) against the numpy forms it replaced, and RigidBodyState.yaw against euler[2]."""
import math

import numpy as np
import pytest

from quad_control import frames
from quad_control.state import RigidBodyState, state_from_pose_twist


def random_odometry(rng):
    q = rng.normal(size=4) * rng.uniform(0.5, 2.0)  # not normalised: the decoder normalises
    return tuple(rng.normal(size=3).tolist()) + tuple(q.tolist()), tuple(rng.normal(size=6).tolist())


def test_the_decoder_gives_the_numpy_forms():
    rng = np.random.default_rng(7)
    for _ in range(2000):
        pose, twist = random_odometry(rng)
        state = state_from_pose_twist(pose, twist)
        rotation = frames.quaternion_to_rotation(pose[3:])
        np.testing.assert_array_equal(state.rotation, rotation)  # entry for entry the same formula
        np.testing.assert_array_equal(state.position, pose[:3])
        np.testing.assert_array_equal(state.angular_velocity, twist[3:])
        np.testing.assert_array_equal(state.velocity, rotation @ np.array(twist[:3]))  # numpy's product
        assert state.rotation.shape == (3, 3) and state.velocity.dtype == float
        np.testing.assert_allclose(state.rotation @ state.rotation.T, np.eye(3), atol=1e-14)


@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize('index', [0, 5, 9, 12])
def test_a_non_finite_value_is_refused(bad, index):
    values = [0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.2]
    values[index] = bad
    with pytest.raises(ValueError, match='non-finite value or a zero quaternion'):
        state_from_pose_twist(values[:7], values[7:])


def test_a_zero_quaternion_is_refused():
    with pytest.raises(ValueError, match='zero quaternion'):
        state_from_pose_twist((1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 0.0), (0.0,) * 6)


def test_the_node_decodes_with_the_same_function():
    from quad_control.ros import odometry
    from quad_control.ros.wire import raw_odometry
    assert odometry.state_from_pose_twist is state_from_pose_twist
    assert raw_odometry.state_from_pose_twist is state_from_pose_twist


def test_yaw_is_euler_yaw_to_the_bit():
    rng = np.random.default_rng(3)
    for _ in range(2000):
        roll, pitch, yaw = rng.uniform(-math.pi, math.pi), rng.uniform(-1.5, 1.5), rng.uniform(-4.0, 4.0)
        state = RigidBodyState(rotation=frames.euler_to_rotation(roll, pitch, yaw))
        assert state.yaw == state.euler[2]
        assert state.yaw == pytest.approx(frames.wrap_angle(yaw), abs=1e-9)
    assert RigidBodyState(rotation=np.diag([-1.0, -1.0, 1.0])).yaw == math.pi  # yaw in (-pi, pi]
