"""The Explorer's mission in an unknown world: its waypoints, which remain, and the replan budget (pure).

Waypoints are world NED (x north, y east, z down) with a NED yaw: take off straight up at the start to the goal's
altitude, fly to the goal, descend to ``landing_z`` above the ground there (the controller's landing phase then
lands and stops the motors), as the report's mission does. A replan starts from the UAV's current pose and
keeps the waypoints not yet reached, in order.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_control.config import Config, param
from quad_control.types import FloatArray


@dataclass(frozen=True)
class ExplorerConfig(Config):
    """Private parameters of the Explorer node (world NED, m, rad; docs/ROS_API.md, Explorer)."""

    goal_x: float = param(6.0, unit='m', doc='Goal north (world NED).')
    goal_y: float = param(0.0, unit='m', doc='Goal east (world NED).')
    goal_z: float = param(-1.0, lt=0, unit='m', doc='Goal height (world NED, negative: above the ground); the '
                                                     'cruise altitude.')
    goal_yaw: float = param(0.0, unit='rad', doc='Heading (NED) from the take-off on.')
    landing_z: float = param(-0.05, lt=0, unit='m', doc='Last waypoint above the goal, before the landing phase.')
    steady_time: float = param(1.0, ge=0, unit='s', doc='Hover after each segment.')
    clearance: float = param(0.32, gt=0, unit='m', doc='Least distance from the remaining trajectory to an '
                                                       'occupied cell (the vehicle radius 0.27 m and a margin).')
    near_distance: float = param(1.5, ge=0, unit='m', doc='Path length ahead of the UAV over which an unknown '
                                                           'cell makes the trajectory unsafe.')
    reached_tolerance: float = param(0.15, gt=0, unit='m', doc='A waypoint is reached within this distance.')
    replan_budget: int = param(20, ge=0, doc='Most replans (new plans after the first); beyond: failure, land in '
                                             'place.')
    plan_retries: int = param(5, ge=0, doc='Refused plans in a row (retried at the next map updates) before '
                                           'failing.')
    map_timeout: float = param(60.0, gt=0, unit='s, wall', doc='Longest wait for the first /map and odometry.')
    map_stale_time: float = param(5.0, gt=0, unit='s, simulated', doc='In flight, a /map older than this (the '
                                                                       'LIDAR or the OctoMapper stopped) fails '
                                                                       'the exploration: land in place.')


def mission_waypoints(config: ExplorerConfig, start: FloatArray) -> FloatArray:
    """(3, 4) NED waypoints after the start pose ``start`` (x, y, z, yaw): climb, goal, landing point."""
    x0, y0 = float(start[0]), float(start[1])
    c = config
    return np.array([[x0, y0, c.goal_z, c.goal_yaw], [c.goal_x, c.goal_y, c.goal_z, c.goal_yaw],
                     [c.goal_x, c.goal_y, c.landing_z, c.goal_yaw]])


def passed(waypoints: FloatArray, next_index: int, position: FloatArray, tolerance: float) -> int:
    """The index of the first waypoint still to reach, after the UAV at ``position`` (3,) NED: waypoints are
    reached in order, each within ``tolerance``."""
    while next_index < len(waypoints) and np.linalg.norm(waypoints[next_index, :3] - position) <= tolerance:
        next_index += 1
    return next_index


def replan_request(waypoints: FloatArray, next_index: int, pose: FloatArray,
                   steady_time: float) -> tuple[FloatArray, FloatArray]:
    """(poses (K, 4), steady times (K - 1,)) of a replan from the current pose (x, y, z, yaw) NED through the
    waypoints not yet reached; a UAV past every waypoint gets a request to the last one."""
    rest = waypoints[min(next_index, len(waypoints) - 1):]
    poses = np.vstack([np.asarray(pose, dtype=float)[None, :4], rest])
    return poses, np.full(len(poses) - 1, float(steady_time))


def landing_in_place(pose: FloatArray, landing_z: float) -> tuple[FloatArray, FloatArray]:
    """The request of a failed exploration: descend where the UAV is, to ``landing_z``."""
    x, y, z, yaw = (float(v) for v in pose[:4])
    return np.array([[x, y, z, yaw], [x, y, max(z, landing_z), yaw]]), np.zeros(1)


@dataclass
class ReplanBudget:
    """Counts the replans and the refused plans in a row; :meth:`exhausted` names the bound that was passed."""

    replans: int
    retries: int
    used: int = 0
    refused_in_a_row: int = 0

    def replan(self) -> None:
        self.used += 1

    def refused(self) -> None:
        self.refused_in_a_row += 1

    def accepted(self) -> None:
        self.refused_in_a_row = 0

    def exhausted(self) -> str | None:
        if self.used > self.replans:
            return f'replan budget exhausted ({self.replans} replans)'
        if self.refused_in_a_row > self.retries:
            return f'{self.refused_in_a_row} plans refused in a row (plan_retries {self.retries}): goal unreachable'
        return None

