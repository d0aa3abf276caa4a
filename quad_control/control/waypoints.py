"""Hand-made trajectories through poses (take-off, hover, move, land) for tests and the test launch files.

Each leg between two poses (x, y, z, yaw; world NED) is a rest-to-rest minimum-jerk (quintic) motion along the
straight line, timed so that speed, acceleration and yaw rate stay within the given limits: a quintic over a
distance d in time T peaks at 1.875 d / T in speed and 5.7735 d / T^2 in acceleration. Optional hovering
times follow each pose. Samples are ``dt`` apart (TrajectoryArrays' sample times).
"""
import numpy as np

from quad_control.frames import wrap_angle
from quad_control.planning.trajectory import TrajectoryArrays
from quad_control.types import ArrayLike, FloatArray, Series, Vector4

Samples = tuple[FloatArray, FloatArray, FloatArray]
"""(M, 4) poses (x, y, z, yaw), their rates and their accelerations, one row per sample."""

PEAK_SPEED = 1.875
PEAK_ACCELERATION = 5.773502691896258  # 10 / sqrt(3)


def leg_duration(distance: float, yaw_change: float, max_speed: float, max_acceleration: float,
                 max_yaw_rate: float) -> float:
    """Shortest quintic leg [s] covering ``distance`` [m] and ``yaw_change`` [rad] within the limits."""
    return max(PEAK_SPEED * distance / max_speed, np.sqrt(PEAK_ACCELERATION * distance / max_acceleration),
               PEAK_SPEED * abs(yaw_change) / max_yaw_rate, 1e-9)


def _quintic(s: Series) -> tuple[Series, Series, Series]:
    """Normalised rest-to-rest profile and its first two derivatives at phases s (M,) in [0, 1]."""
    return (10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5, 30 * s ** 2 - 60 * s ** 3 + 30 * s ** 4,
            60 * s - 180 * s ** 2 + 120 * s ** 3)


def waypoint_trajectory(poses: ArrayLike, dt: float = 0.01, max_speed: float = 0.3, max_acceleration: float = 2.0,
                        max_yaw_rate: float = 0.5, steady_times: ArrayLike | None = None) -> TrajectoryArrays:
    """A TrajectoryArrays visiting ``poses`` in order.

    Parameters
    ----------
    poses : (K, 4) x, y, z [m] world NED and yaw [rad], K >= 1.
    dt : sample time [s].
    max_speed, max_acceleration, max_yaw_rate : limits [m/s], [m/s^2], [rad/s].
    steady_times : (K,) hovering time after each pose [s] (default zeros).

    Returns
    -------
    TrajectoryArrays with dt[0] = 0 and dt[k] = ``dt`` otherwise.
    """
    rows = np.asarray(poses, dtype=float)
    if rows.ndim != 2 or rows.shape[1] != 4 or len(rows) == 0 or not np.all(np.isfinite(rows)):
        raise ValueError(f'poses must be a finite (K, 4) array of x, y, z, yaw, got shape {rows.shape}')
    steady = np.zeros(len(rows)) if steady_times is None else np.asarray(steady_times, dtype=float)
    if steady.shape != (len(rows),) or np.any(steady < 0):
        raise ValueError('steady_times must hold one non-negative time per pose')
    chunks = [_hold(rows[0], steady[0], dt, first=True)]
    for start, end, wait in zip(rows[:-1], rows[1:], steady[1:], strict=True):
        chunks.append(_leg(start, end, dt, max_speed, max_acceleration, max_yaw_rate))
        chunks.append(_hold(end, wait, dt, first=False))
    p, v, a = (np.concatenate([c[i] for c in chunks]) for i in range(3))
    times = np.full(len(p), dt)
    times[0] = 0.0
    return TrajectoryArrays(dt=times, position=p[:, :3], yaw=wrap_angle(p[:, 3]), velocity=v[:, :3],
                            yaw_rate=v[:, 3], acceleration=a[:, :3], yaw_acceleration=a[:, 3])


def _hold(pose: Vector4, duration: float, dt: float, first: bool) -> Samples:
    n = int(round(duration / dt)) + (1 if first else 0)
    return np.tile(pose, (n, 1)), np.zeros((n, 4)), np.zeros((n, 4))


def _leg(start: Vector4, end: Vector4, dt: float, max_speed: float, max_acceleration: float,
         max_yaw_rate: float) -> Samples:
    delta = end - start
    delta[3] = wrap_angle(delta[3])
    duration = leg_duration(float(np.linalg.norm(delta[:3])), float(delta[3]), max_speed, max_acceleration,
                            max_yaw_rate)
    n = max(1, int(np.ceil(duration / dt)))
    duration = n * dt
    s = np.arange(1, n + 1) / n
    f, fd, fdd = _quintic(s)
    return (start + f[:, None] * delta, fd[:, None] * delta / duration,
            fdd[:, None] * delta / duration ** 2)
