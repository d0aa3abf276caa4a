"""Mission evaluation on synthetic flights whose errors are known by construction."""
import numpy as np
import pytest

from quad_control.evaluation.mission import FlightLog, evaluate

WAYPOINTS = np.array([[-9, 0, 0, 0], [-9, 0, -1, -np.pi / 2], [6, 0, -1, 0], [6, 0, -0.05, 0]], dtype=float)


def _mission(offset_tracking=0.01, offset_takeoff=0.2, yaw_offset=0.005):
    """Desired: take-off 0-10 s, cruise 10-60 s, descent 60-65 s; flown = desired + known offsets."""
    t = np.arange(0.0, 70.0, 0.01)
    z = np.interp(t, [0, 10, 60, 65], [0, -1, -1, -0.05])
    x = np.interp(t, [0, 10, 60, 65], [-9, -9, 6, 6])
    yaw = np.interp(t, [0, 10, 60, 65], [0, -np.pi / 2, 0, 0])
    desired = np.column_stack([x, np.zeros_like(t), z])
    # The take-off error has gone before the desired point arrives at B (t = 10 s).
    offset = np.where(t < 9.5, offset_takeoff, offset_tracking)
    flown = desired + np.column_stack([np.zeros_like(t), offset, np.zeros_like(t)])
    return FlightLog(odom_t=t, odom_position=flown, odom_yaw=yaw + yaw_offset, desired_t=t,
                     desired_position=desired, desired_yaw=yaw, waypoints=WAYPOINTS,
                     collision_t=np.array([]), wall_duration=7.0)


def test_tracking_excludes_takeoff_and_touchdown():
    result = evaluate(_mission())
    assert result.max_position_error == pytest.approx(0.2)
    assert result.max_position_error_tracking == pytest.approx(0.01)
    assert result.rms_position_error_tracking == pytest.approx(0.01)
    assert result.max_yaw_error_tracking == pytest.approx(0.005)
    assert result.takeoff_end == pytest.approx(10.0, abs=0.2)
    assert result.touchdown_start == pytest.approx(65.0, abs=0.2)


def test_landing_error_duration_and_real_time_factor():
    result = evaluate(_mission())
    # The flight ends 1 cm east of the last waypoint (the tracking offset).
    assert result.landing_error == pytest.approx(0.01)
    assert result.landing_error_horizontal == pytest.approx(0.01)
    assert result.sim_duration == pytest.approx(69.99)  # first to last desired point
    assert result.real_time_factor == pytest.approx(69.99 / 7.0)
    assert result.collisions == 0


def test_yaw_error_is_wrapped():
    log = _mission(yaw_offset=2 * np.pi + 0.003)
    assert evaluate(log).max_yaw_error == pytest.approx(0.003)


def test_actual_pose_is_interpolated_at_desired_stamps():
    log = _mission(offset_takeoff=0.0, offset_tracking=0.0)
    # Odometry at a lower rate than the desired points, sampled at the motion's corners: interpolating a
    # piecewise-linear motion between them is exact.
    keep = np.arange(0, len(log.odom_t), 250)
    log.odom_t, log.odom_position, log.odom_yaw = log.odom_t[keep], log.odom_position[keep], log.odom_yaw[keep]
    assert evaluate(log).max_position_error_tracking < 1e-9


def test_short_logs_are_refused():
    log = _mission()
    log.odom_t = log.odom_t[:1]
    with pytest.raises(ValueError):
        evaluate(log)


def test_repeated_stamps_count_once():
    log = _mission()
    # The simulator republishes its t = 0 state while the controller connects: the same sample, twice.
    for name in ('odom_t', 'desired_t'):
        setattr(log, name, np.concatenate([[0.0, 0.0], getattr(log, name)[1:]]))
    log.odom_position = np.vstack([log.odom_position[:1], log.odom_position])
    log.odom_yaw = np.concatenate([log.odom_yaw[:1], log.odom_yaw])
    log.desired_position = np.vstack([log.desired_position[:1], log.desired_position])
    log.desired_yaw = np.concatenate([log.desired_yaw[:1], log.desired_yaw])
    assert evaluate(log).samples == evaluate(_mission()).samples
