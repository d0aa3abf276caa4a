"""Evaluation of a flown mission, as RotorS' rotors_evaluation does for its bags: tracking errors, collisions,
landing accuracy, duration and real-time factor (report section 3.5, figs. 3.3-3.5).

Inputs are plain arrays so the same code serves a recorded bag and a live run. All positions in world NED.
"""
from dataclasses import asdict, dataclass

import numpy as np

from quad_control.frames import wrap_angle


@dataclass
class FlightLog:
    """Time series of one flight.

    Attributes
    ----------
    odom_t : (N,) odometry stamps [s, sim time]; odom_position (N, 3) [m]; odom_yaw (N,) [rad].
    desired_t : (M,) stamps of the desired point being tracked; desired_position (M, 3); desired_yaw (M,).
    waypoints : (K, 4) the mission's poses (x, y, z, yaw) in world NED.
    collision_t : (C,) stamps of collision reports (onsets); collision_bodies: the bodies hit.
    wall_duration : wall-clock duration of the flight [s] (NaN when unknown, e.g. a bag without it).
    """

    odom_t: np.ndarray
    odom_position: np.ndarray
    odom_yaw: np.ndarray
    desired_t: np.ndarray
    desired_position: np.ndarray
    desired_yaw: np.ndarray
    waypoints: np.ndarray
    collision_t: np.ndarray = None
    collision_bodies: tuple = ()
    wall_duration: float = float('nan')


@dataclass
class MissionEvaluation:
    """Figures of a mission; errors [m] and [rad], times [s]. ``tracking`` excludes take-off and touchdown."""

    samples: int
    max_position_error: float
    rms_position_error: float
    max_yaw_error: float
    rms_yaw_error: float
    max_position_error_tracking: float
    rms_position_error_tracking: float
    max_yaw_error_tracking: float
    rms_yaw_error_tracking: float
    takeoff_end: float
    touchdown_start: float
    collisions: int
    collision_bodies: tuple
    landing_error: float
    landing_error_horizontal: float
    sim_duration: float
    wall_duration: float
    real_time_factor: float

    def as_dict(self):
        return asdict(self)

    def table(self):
        """A human-readable table of the figures."""
        d = self.as_dict()
        rows = [
            ('position error max / RMS, whole flight [m]', 'max_position_error', 'rms_position_error'),
            ('yaw error max / RMS, whole flight [rad]', 'max_yaw_error', 'rms_yaw_error'),
            ('position error max / RMS, excl. take-off [m]', 'max_position_error_tracking',
             'rms_position_error_tracking'),
            ('yaw error max / RMS, excl. take-off [rad]', 'max_yaw_error_tracking', 'rms_yaw_error_tracking'),
        ]
        lines = [f'{label:48s} {d[a]:.4f} / {d[b]:.4f}' for label, a, b in rows]
        lines += [
            f'{"landing error 3D / horizontal [m]":48s} {self.landing_error:.4f} / '
            f'{self.landing_error_horizontal:.4f}',
            f'{"collisions":48s} {self.collisions} {list(self.collision_bodies) or ""}',
            f'{"take-off ends / touchdown starts [s]":48s} {self.takeoff_end:.2f} / {self.touchdown_start:.2f}',
            f'{"simulated duration [s]":48s} {self.sim_duration:.2f}',
            f'{"wall duration [s] / real-time factor":48s} {self.wall_duration:.2f} / {self.real_time_factor:.2f}',
        ]
        return '\n'.join(lines)


def _first_arrival(t, position, target, tolerance):
    """First time at which ``position`` (M, 3) comes within ``tolerance`` of ``target`` (3,); inf if never."""
    hits = np.flatnonzero(np.linalg.norm(position - target, axis=1) <= tolerance)
    return float(t[hits[0]]) if hits.size else float('inf')


def _stats(values, mask):
    v = values[mask]
    return (float(np.max(v)), float(np.sqrt(np.mean(v ** 2)))) if v.size else (float('nan'), float('nan'))


def _unique_by_stamp(t, *columns):
    """Samples sorted by stamp with repeated stamps dropped (the first kept): a simulator that republishes its
    t = 0 state while the controller connects must not weigh that state twice."""
    t = np.asarray(t, dtype=float)
    _, first = np.unique(t, return_index=True)
    return (t[first],) + tuple(np.asarray(c)[first] for c in columns)


def evaluate(log, arrival_tolerance=0.02, landing_settle=0.3):
    """Evaluate a :class:`FlightLog` into a :class:`MissionEvaluation`.

    The actual pose is interpolated at each desired sample's stamp. Take-off is the first segment: it ends when
    the desired point first reaches the second waypoint. Touchdown starts when the desired point first reaches
    the last waypoint (its final height); neither counts as tracking. The flight lasts from the first to the
    last desired point; the landing error is taken ``landing_settle`` seconds after the last one.
    """
    if len(log.odom_t) < 2 or len(log.desired_t) < 1:
        raise ValueError('flight log too short: need odometry and at least one desired point')
    odom_t, odom_p, odom_yaw = _unique_by_stamp(log.odom_t, log.odom_position, log.odom_yaw)
    odom_yaw = np.unwrap(odom_yaw)
    des_t, des_p, des_yaw = _unique_by_stamp(log.desired_t, log.desired_position, log.desired_yaw)
    inside = (des_t >= odom_t[0]) & (des_t <= odom_t[-1])
    t = des_t[inside]
    if t.size == 0:
        raise ValueError('no desired point falls within the odometry time span')
    desired_p, desired_yaw = des_p[inside], des_yaw[inside]
    actual_p = np.stack([np.interp(t, odom_t, odom_p[:, i]) for i in range(3)], axis=1)
    actual_yaw = np.interp(t, odom_t, odom_yaw)
    pos_err = np.linalg.norm(actual_p - desired_p, axis=1)
    yaw_err = np.abs(wrap_angle(actual_yaw - desired_yaw))

    wps = np.asarray(log.waypoints, dtype=float).reshape(-1, 4)
    takeoff_end = _first_arrival(t, desired_p, wps[1, :3], arrival_tolerance) if len(wps) > 1 else t[0]
    touchdown = _first_arrival(t, desired_p, wps[-1, :3], arrival_tolerance)
    if not np.isfinite(takeoff_end):
        takeoff_end = float(t[-1])
    tracking = (t >= takeoff_end) & (t < touchdown)
    every = np.ones_like(t, dtype=bool)

    t_land = min(t[-1] + landing_settle, odom_t[-1])
    final_p = np.array([np.interp(t_land, odom_t, odom_p[:, i]) for i in range(3)])
    landing_error = float(np.linalg.norm(final_p - wps[-1, :3]))
    landing_h = float(np.linalg.norm(final_p[:2] - wps[-1, :2]))
    sim_duration = float(t[-1] - t[0])
    collisions = 0 if log.collision_t is None else int(len(log.collision_t))
    rtf = sim_duration / log.wall_duration if log.wall_duration and np.isfinite(log.wall_duration) else float('nan')
    max_p, rms_p = _stats(pos_err, every)
    max_y, rms_y = _stats(yaw_err, every)
    max_pt, rms_pt = _stats(pos_err, tracking)
    max_yt, rms_yt = _stats(yaw_err, tracking)
    return MissionEvaluation(
        samples=int(t.size), max_position_error=max_p, rms_position_error=rms_p, max_yaw_error=max_y,
        rms_yaw_error=rms_y, max_position_error_tracking=max_pt, rms_position_error_tracking=rms_pt,
        max_yaw_error_tracking=max_yt, rms_yaw_error_tracking=rms_yt, takeoff_end=float(takeoff_end),
        touchdown_start=float(touchdown), collisions=collisions, collision_bodies=tuple(log.collision_bodies),
        landing_error=landing_error, landing_error_horizontal=landing_h, sim_duration=sim_duration,
        wall_duration=float(log.wall_duration), real_time_factor=float(rtf))
