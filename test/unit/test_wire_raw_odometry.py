"""Deferred odometry decoding gives what genpy decodes."""
from io import BytesIO

import numpy as np
import rospy
from nav_msgs.msg import Odometry

from quad_control.ros.odometry import odometry_to_state, state_from_pose_twist
from quad_control.ros.wire.raw_odometry import RawOdometry, odometry_poses, odometry_values


def _serialized(k):
    msg = Odometry()
    msg.header.stamp = rospy.Time(12, 345000000 + k)
    msg.header.frame_id = 'worldNED'
    msg.child_frame_id = 'hummingbird/base_linkNED'
    p = msg.pose.pose
    p.position.x, p.position.y, p.position.z = 1.0 + k, -2.0, -0.5
    p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w = 0.0, 0.0, 0.6, 0.8
    msg.twist.twist.linear.x = 9.0
    buff = BytesIO()
    msg.serialize(buff)
    return buff.getvalue()


def test_raw_odometry_decodes_stamp_and_pose():
    raws = [RawOdometry().deserialize(_serialized(k)).raw for k in range(3)]
    rows = odometry_poses(raws)
    np.testing.assert_allclose(rows[:, 0], 12.345 + 1e-9 * np.arange(3))
    np.testing.assert_allclose(rows[:, 1], [1.0, 2.0, 3.0])
    np.testing.assert_allclose(rows[0, 2:], [-2.0, -0.5, 0.0, 0.0, 0.6, 0.8])


def test_raw_odometry_gives_the_same_state_as_genpy():
    raw = _serialized(1)
    secs, nsecs, pose, twist = odometry_values(raw)
    assert (secs, nsecs) == (12, 345000001)
    genpy_state = odometry_to_state(Odometry().deserialize(raw))
    raw_state = state_from_pose_twist(pose, twist)
    np.testing.assert_allclose(raw_state.velocity, genpy_state.velocity)
    np.testing.assert_allclose(raw_state.rotation, genpy_state.rotation)
    np.testing.assert_allclose(raw_state.position, [2.0, -2.0, -0.5])
