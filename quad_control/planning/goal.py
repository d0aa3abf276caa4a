"""A goal given during the flight (RViz's "2D Nav Goal", a script) -> the plan request that flies to it.

The request starts where the controller is (its desired point, so that the new trajectory begins on the one
being tracked and the controller's blend has nothing to absorb but the velocity), keeps the current altitude,
and turns to the goal's yaw on the way. With ``land_z`` it then descends above the goal to that height (the
Manager's ``~goal_land_height``, 5 cm as the mission's last waypoint: the controller lands from there, and the
evaluation measures the landing against the last waypoint).
"""
from __future__ import annotations

import math

import numpy as np

from quad_control.frames import wrap_angle, yaw_from_quaternion
from quad_control.planning.arrays import FloatArray

ENU_FRAMES = ('world',)
"""Goal frames in world ENU (RViz's fixed frame in config/mission.rviz)."""
NED_FRAMES = ('worldNED',)
"""Goal frames in world NED."""


class GoalError(ValueError):
    """A goal that cannot be flown to (the message is the reason logged and published)."""


def goal_ned(frame_id: str, position: tuple[float, float], quaternion: tuple[float, float, float, float]
             ) -> tuple[float, float, float]:
    """(x, y, yaw) world NED [m, rad] of a goal pose given in ``frame_id`` (``world`` ENU or ``worldNED``).

    ``position`` is the pose's (x, y) in that frame (its z is ignored: the goal keeps the current altitude);
    ``quaternion`` its orientation (x, y, z, w). The yaw is wrapped to (-pi, pi].
    """
    frame = frame_id.lstrip('/')
    values = (*position, *quaternion)
    if not all(math.isfinite(v) for v in values):
        raise GoalError(f'non-finite pose {values}')
    if sum(v * v for v in quaternion) < 1e-12:
        raise GoalError('zero quaternion')
    yaw = yaw_from_quaternion(*quaternion)
    if frame in ENU_FRAMES:
        return float(position[1]), float(position[0]), wrap_angle(0.5 * math.pi - yaw)
    if frame in NED_FRAMES:
        return float(position[0]), float(position[1]), wrap_angle(yaw)
    raise GoalError(f'frame {frame_id!r} is neither world (ENU) nor worldNED')


def goal_request(current: FloatArray, goal: tuple[float, float, float], land_z: float | None = None,
                 steady_time: float = 1.0) -> tuple[FloatArray, FloatArray]:
    """Waypoints and steady times from the current desired pose to ``goal``.

    Parameters
    ----------
    current : (4,) x, y, z, yaw world NED [m, rad]: where the trajectory starts.
    goal : (x, y, yaw) world NED [m, rad], flown at the current altitude.
    land_z : NED z [m] to descend to above the goal (None: end at the goal, at the current altitude).
    steady_time : hover [s] after each segment.

    Returns
    -------
    waypoints : (2, 4) or (3, 4) world NED.
    steady : (1,) or (2,) [s].
    """
    x, y, z, yaw = (float(v) for v in current)
    poses = [(x, y, z, yaw), (goal[0], goal[1], z, goal[2])]
    if land_z is not None and land_z > z:
        poses.append((goal[0], goal[1], float(land_z), goal[2]))
    return np.array(poses), np.full(len(poses) - 1, float(steady_time))
