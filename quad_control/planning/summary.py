"""Figures of a planned trajectory: size, duration, length, clearance, acceleration, waypoint errors."""
from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from quad_control.frames import wrap_angle
from quad_control.mapping.analyzer import MapAnalyzer
from quad_control.mapping.occupancy import OccupancyMap
from quad_control.planning.distance import exact_clearance
from quad_control.planning.trajectory import TrajectoryArrays


def plan_summary(traj: TrajectoryArrays, occupancy_map: OccupancyMap, waypoints: npt.ArrayLike,
                 escapes: list[Any] | None = None) -> dict[str, Any]:
    """Summarise a trajectory against its map and waypoints.

    Parameters
    ----------
    traj : TrajectoryArrays
        World NED trajectory.
    occupancy_map : OccupancyMap
        World ENU map the trajectory was planned on.
    waypoints : (N, 4) array
        Requested poses (x, y, z, yaw), world NED.
    escapes : list of Escape, optional
        The planner's local-minimum escapes (:attr:`PlanResult.escapes`); without it the escape entries are
        None (they cannot be told from the trajectory alone).

    Returns
    -------
    dict
        ``points``; ``duration`` [s]; ``path_length`` [m] (3D); ``min_clearance`` [m] per obstacle, keyed
        ``'wall'`` / ``'obstacle <k>'`` (exact distance from the planned centre to the obstacle's occupied
        squares); ``min_clearance_any`` [m]; ``max_acceleration`` [m/s^2] (norm of the commanded linear
        acceleration); ``max_speed`` [m/s]; ``max_jerk`` [m/s^3] (norm of the linear jerk between points);
        ``waypoint_errors``: per waypoint the least position error [m]
        over the trajectory and the absolute wrapped yaw error [rad] at the last sample of that nearest
        approach; ``local_minimum_escaped`` (bool or None) and ``escapes`` (count or None).
    """
    waypoints = np.asarray(waypoints, dtype=float)
    analysis = MapAnalyzer().analyze(occupancy_map)
    position = np.asarray(traj.position, dtype=float)
    clearance = exact_clearance(position[:, :2], analysis) if len(position) else np.zeros((0, 0))
    names = ['wall' if ob.is_wall else f'obstacle {ob.label}' for ob in analysis.obstacles]
    per_obstacle = {name: float(clearance[:, k].min()) for k, name in enumerate(names)} if len(position) else {}
    errors = []
    for wp in waypoints:
        dist = np.linalg.norm(position - wp[:3], axis=1)
        # The last sample of the nearest approach: the end of the hover there, where the yaw has settled too.
        k = int(np.nonzero(dist <= dist.min() + 1e-9)[0][-1])
        errors.append((float(dist[k]), float(abs(wrap_angle(wp[3] - traj.yaw[k])))))
    return {
        'points': len(traj),
        'duration': float(traj.duration),
        'path_length': float(np.sum(np.linalg.norm(np.diff(position, axis=0), axis=1))),
        'min_clearance': per_obstacle,
        'min_clearance_any': min(per_obstacle.values()) if per_obstacle else float('inf'),
        'max_acceleration': float(np.max(np.linalg.norm(traj.acceleration, axis=1))) if len(traj) else 0.0,
        'max_speed': float(np.max(np.linalg.norm(traj.velocity, axis=1))) if len(traj) else 0.0,
        'max_jerk': _max_jerk(traj),
        'waypoint_errors': errors,
        'local_minimum_escaped': None if escapes is None else bool(escapes),
        'escapes': None if escapes is None else len(escapes),
    }


def format_summary(summary: dict[str, Any]) -> list[str]:
    """The summary as readable lines (what script/plan_mission prints)."""
    lines = [f"points: {summary['points']}",
             f"duration: {summary['duration']:.2f} s",
             f"path length: {summary['path_length']:.2f} m",
             f"max commanded acceleration: {summary['max_acceleration']:.3f} m/s^2",
             f"max speed: {summary['max_speed']:.3f} m/s",
             f"max commanded jerk: {summary['max_jerk']:.3f} m/s^3"]
    lines += [f'min clearance to {name}: {value:.3f} m' for name, value in summary['min_clearance'].items()]
    for k, (dp, dyaw) in enumerate(summary['waypoint_errors']):
        lines.append(f'waypoint {k}: position error {dp:.4f} m, yaw error {dyaw:.4f} rad')
    escaped = summary['local_minimum_escaped']
    lines.append('local minimum escaped: ' + ('unknown' if escaped is None else
                                               f"{'yes' if escaped else 'no'} ({summary['escapes']} escape(s))"))
    return lines


def _max_jerk(traj: TrajectoryArrays) -> float:
    """Largest norm of the linear jerk [m/s^3] between consecutive points (0 for fewer than 2 points)."""
    if len(traj) < 2:
        return 0.0
    dt = np.asarray(traj.dt[1:], dtype=float)
    steps = np.linalg.norm(np.diff(np.asarray(traj.acceleration, dtype=float), axis=0), axis=1)
    moving = dt > 0
    return float(np.max(steps[moving] / dt[moving])) if np.any(moving) else 0.0
