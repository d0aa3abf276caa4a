"""Planner messages written and read with numpy are byte-identical to genpy's (no ROS master needed)."""
import io

import numpy as np
import pytest

genpy = pytest.importorskip('genpy')
plan_msgs = pytest.importorskip('quad_control.ros.plan_msgs')
from geometry_msgs.msg import Point, PoseArray  # noqa: E402
from nav_msgs.msg import Path  # noqa: E402

from quad_control.mapping.occupancy import OccupancyMap  # noqa: E402
from quad_control.msg import PlanRequest, Trajectory, UAVPose  # noqa: E402
from quad_control.planning.trajectory import TrajectoryArrays  # noqa: E402
from quad_control.ros.map_msgs import occupancy_to_msg  # noqa: E402
from quad_control.ros.trajectory_msgs import trajectory_to_msg  # noqa: E402
from quad_control.ros.wire.fast_trajectory import FastTrajectory  # noqa: E402


def random_trajectory(n=40, seed=0):
    rng = np.random.default_rng(seed)
    return TrajectoryArrays(rng.random(n), rng.random((n, 3)), rng.uniform(-3, 3, n), rng.random((n, 3)),
                            rng.random(n), rng.random((n, 3)), rng.random(n))


def serialized(msg):
    buff = io.BytesIO()
    msg.serialize(buff)
    return buff.getvalue()


def test_packed_trajectory_matches_genpy_and_decodes_back():
    traj = random_trajectory()
    raw = serialized(plan_msgs.PackedTrajectory(traj))
    assert raw == serialized(trajectory_to_msg(traj))
    back = FastTrajectory().deserialize(raw).arrays
    for name in ('dt', 'position', 'yaw', 'velocity', 'yaw_rate', 'acceleration', 'yaw_acceleration'):
        assert np.array_equal(getattr(back, name), getattr(traj, name)), name
    assert len(Trajectory().deserialize(raw).points) == len(traj)


def test_packed_path_and_pose_array_decode_with_genpy():
    traj = random_trajectory()
    stamp = genpy.Time(100, 250000000)
    path = Path().deserialize(serialized(plan_msgs.PackedPath(traj, 'worldNED', stamp)))
    assert path.header.frame_id == 'worldNED' and len(path.poses) == len(traj)
    k = 7
    pose = path.poses[k].pose
    assert (pose.position.x, pose.position.y, pose.position.z) == tuple(traj.position[k])
    assert 2 * np.arctan2(pose.orientation.z, pose.orientation.w) == pytest.approx(traj.yaw[k])
    assert path.poses[k].header.stamp.to_sec() == pytest.approx(100.25 + traj.times[k], abs=1e-6)
    poses = PoseArray().deserialize(serialized(plan_msgs.PackedPoseArray(traj, 'worldNED', stamp)))
    assert poses.header.frame_id == 'worldNED' and poses.poses[k].position.z == traj.position[k, 2]


def test_fast_plan_request_matches_genpy_decoding():
    data = np.zeros((3, 5), dtype=np.int8)
    data[1, 2] = 100
    data[0, 4] = -1
    request = PlanRequest(q=[UAVPose(position=Point(1.0, 2.0, -3.0), yaw=0.5),
                             UAVPose(position=Point(4.0, 5.0, -1.0), yaw=-0.5)], steadyTime=[2.0],
                          map=occupancy_to_msg(OccupancyMap(data, 0.1, (-1.0, -2.0, 0.0))))
    fast = plan_msgs.FastPlanRequest().deserialize(serialized(request))
    assert fast.error is None
    waypoints, steady, occupancy = plan_msgs.request_from_msg(request)
    assert np.array_equal(fast.waypoints, waypoints) and np.array_equal(fast.steady, steady)
    assert np.array_equal(fast.occupancy.data, data)
    assert fast.occupancy.resolution == 0.1 and fast.occupancy.origin == pytest.approx((-1.0, -2.0, 0.0))


def test_fast_plan_request_reports_malformed_messages():
    request = PlanRequest(q=[UAVPose()], map=occupancy_to_msg(OccupancyMap(np.zeros((2, 2), np.int8), 0.1)))
    raw = serialized(request)
    assert 'malformed' in plan_msgs.FastPlanRequest().deserialize(raw[:-3]).error
    request.map.data = [0, 0, 0, 127]
    assert 'values' in plan_msgs.FastPlanRequest().deserialize(serialized(request)).error
    request.map.info.width = 0  # an empty map: reuse the last one
    fast = plan_msgs.FastPlanRequest().deserialize(serialized(request))
    assert fast.error is None and fast.occupancy is None
