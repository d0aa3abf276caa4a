"""ENU <-> NED odometry, wrench and TF conversions of quad_control.ros.odometry."""
import io
import math

import numpy as np
import pytest
import rospy

from quad_control import frames
from quad_control.ros import odometry as conv
from quad_control.state import RigidBodyState


def raw_sample(seed):
    """A random PyBullet-like ENU sample: position, quaternion, row-major rotation, world velocities."""
    rng = np.random.default_rng(seed)
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    rotation = frames.quaternion_to_rotation(q)
    return (tuple(rng.normal(size=3)), tuple(q), tuple(rotation.ravel()), tuple(rng.normal(size=3)),
            tuple(rng.normal(size=3))), rotation


@pytest.mark.parametrize('seed', range(5))
def test_ned_odometry_matches_the_frames_module(seed):
    raw, rotation_enu = raw_sample(seed)
    position, _, _, velocity, omega = raw
    msg = conv.new_odometry(conv.WORLD_NED_FRAME, conv.BASE_NED_FRAME)
    conv.fill_odometry_ned(msg, rospy.Time(1, 5), *raw)
    state = conv.odometry_to_state(msg)
    np.testing.assert_allclose(state.position, frames.enu_to_ned(position), atol=1e-12)
    np.testing.assert_allclose(state.velocity, frames.enu_to_ned(velocity), atol=1e-12)
    np.testing.assert_allclose(state.rotation, frames.rotation_enu_to_ned(rotation_enu), atol=1e-12)
    omega_body_flu = rotation_enu.T @ np.array(omega)
    np.testing.assert_allclose(state.angular_velocity, frames.flu_to_frd(omega_body_flu), atol=1e-12)
    assert msg.header.frame_id == 'worldNED' and msg.child_frame_id == 'hummingbird/base_linkNED'
    assert msg.header.stamp == rospy.Time(1, 5)


@pytest.mark.parametrize('seed', range(3))
def test_enu_odometry_round_trips_and_twist_is_in_the_body_frame(seed):
    raw, rotation_enu = raw_sample(seed)
    position, _, _, velocity, omega = raw
    msg = conv.new_odometry(conv.WORLD_FRAME, conv.BASE_FRAME)
    conv.fill_odometry_enu(msg, rospy.Time(0), *raw)
    linear = msg.twist.twist.linear
    np.testing.assert_allclose([linear.x, linear.y, linear.z], rotation_enu.T @ np.array(velocity), atol=1e-12)
    state = conv.odometry_to_state(msg)
    np.testing.assert_allclose(state.position, position, atol=1e-12)
    np.testing.assert_allclose(state.velocity, velocity, atol=1e-12)
    np.testing.assert_allclose(state.angular_velocity, rotation_enu.T @ np.array(omega), atol=1e-12)


def test_level_uav_facing_east_has_ned_heading_of_a_quarter_turn():
    raw = ((1.0, 2.0, 3.0), (0.0, 0.0, 0.0, 1.0), tuple(np.eye(3).ravel()), (0.5, 0.0, 0.0), (0.0, 0.0, 0.2))
    msg = conv.new_odometry(conv.WORLD_NED_FRAME, conv.BASE_NED_FRAME)
    conv.fill_odometry_ned(msg, rospy.Time(0), *raw)
    state = conv.odometry_to_state(msg)
    np.testing.assert_allclose(state.position, [2.0, 1.0, -3.0])
    np.testing.assert_allclose(state.euler, [0.0, 0.0, math.pi / 2], atol=1e-12)
    # Flying east at 0.5 m/s is flying forward; a counter-clockwise ENU yaw rate is negative in FRD.
    assert msg.twist.twist.linear.x == pytest.approx(0.5)
    assert msg.twist.twist.angular.z == pytest.approx(-0.2)


def test_state_to_odometry_round_trip():
    state = RigidBodyState(position=np.array([1.0, -2.0, -3.0]), velocity=np.array([0.1, 0.2, -0.3]),
                           rotation=frames.euler_to_rotation(0.1, -0.2, 2.5),
                           angular_velocity=np.array([0.01, -0.02, 0.3]))
    back = conv.odometry_to_state(conv.state_to_odometry(state, rospy.Time(2)))
    for name in ('position', 'velocity', 'rotation', 'angular_velocity'):
        np.testing.assert_allclose(getattr(back, name), getattr(state, name), atol=1e-12)


def test_world_to_ned_transform_maps_enu_axes_to_ned():
    t = conv.world_to_ned_transform(rospy.Time(0))
    r = t.transform.rotation
    rotation = frames.quaternion_to_rotation((r.x, r.y, r.z, r.w))
    # Columns: the NED axes seen in ENU (north = ENU y, east = ENU x, down = -ENU z).
    np.testing.assert_allclose(rotation, frames.ENU_TO_NED, atol=1e-12)
    assert (t.header.frame_id, t.child_frame_id) == ('world', 'worldNED')


def test_odometry_with_nan_is_refused():
    msg = conv.new_odometry(conv.WORLD_NED_FRAME, conv.BASE_NED_FRAME)
    msg.pose.pose.orientation.w = 1.0
    msg.pose.pose.position.x = float('inf')
    with pytest.raises(ValueError, match='non-finite'):
        conv.odometry_to_state(msg)


def test_packed_odometry_serialises_byte_for_byte_as_the_generated_message():
    raw, _ = raw_sample(11)
    packed = conv.new_odometry(conv.WORLD_NED_FRAME, conv.BASE_NED_FRAME)
    conv.fill_odometry_ned(packed, rospy.Time(12, 345), *raw)
    packed.header.seq = 77
    plain = conv.Odometry(header=packed.header, child_frame_id=packed.child_frame_id, pose=packed.pose,
                          twist=packed.twist)
    for covariance in ([0.0] * 36, [float(i) for i in range(36)]):
        packed.twist.covariance = covariance
        a, b = io.BytesIO(), io.BytesIO()
        packed.serialize(a)
        plain.serialize(b)
        assert a.getvalue() == b.getvalue()
    decoded = conv.Odometry()
    decoded.deserialize(a.getvalue())
    assert decoded.pose.pose.position.x == packed.pose.pose.position.x and decoded.header.seq == 77
    assert packed._md5sum == conv.Odometry._md5sum and packed._type == 'nav_msgs/Odometry'
