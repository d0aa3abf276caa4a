"""Conversion between quad_control/Trajectory messages and :class:`TrajectoryArrays` (world NED)."""
import numpy as np
from geometry_msgs.msg import Accel, Point, Vector3

from quad_control.msg import Trajectory, TrajectoryPoint, UAVPose
from quad_control.planning.trajectory import TrajectoryArrays


def trajectory_to_msg(traj):
    """A quad_control/Trajectory from a :class:`TrajectoryArrays`."""
    # tolist() once per array: per-element numpy scalar conversion dominates for long trajectories.
    cols = [traj.dt.tolist(), traj.position.tolist(), traj.yaw.tolist(), traj.velocity.tolist(),
            traj.yaw_rate.tolist(), traj.acceleration.tolist(), traj.yaw_acceleration.tolist()]
    points = [TrajectoryPoint(
        p=UAVPose(position=Point(*p), yaw=y),
        v=Accel(linear=Vector3(*v), angular=Vector3(0.0, 0.0, yr)),
        a=Accel(linear=Vector3(*a), angular=Vector3(0.0, 0.0, ya)),
        t=dt) for dt, p, y, v, yr, a, ya in zip(*cols, strict=True)]
    return Trajectory(points=points)


def trajectory_from_msg(msg):
    """A :class:`TrajectoryArrays` from a quad_control/Trajectory message."""
    pts = msg.points
    n = len(pts)
    if n == 0:
        return TrajectoryArrays.empty()
    flat = np.array([(q.t, q.p.position.x, q.p.position.y, q.p.position.z, q.p.yaw,
                      q.v.linear.x, q.v.linear.y, q.v.linear.z, q.v.angular.z,
                      q.a.linear.x, q.a.linear.y, q.a.linear.z, q.a.angular.z) for q in pts], dtype=float)
    return TrajectoryArrays(dt=flat[:, 0], position=flat[:, 1:4], yaw=flat[:, 4], velocity=flat[:, 5:8],
                            yaw_rate=flat[:, 8], acceleration=flat[:, 9:12], yaw_acceleration=flat[:, 12])
