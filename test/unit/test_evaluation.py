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


# ---- landing, rest and the completed rules --------------------------------------------------------------------

from quad_control.evaluation.mission import MissionCriteria, Reason, rest_time  # noqa: E402

GROUND = -0.03  # NED z of the body origin resting on the ground (the flight starts there)
LANDING_WPS = np.array([[-9, 0, GROUND, 0], [-9, 0, -1, 0], [6, 0, -1, 0], [6, 0, -0.05, 0]], dtype=float)


def _landing(drift=0.0, drift_speed=0.5, motors_off=66.0, end=80.0, cruise_offset=0.0):
    """Take-off 0-10 s, cruise 10-60 s, descent at 0.19 m/s 60-65 s to 2 cm above the ground, references until
    66 s, motors off at 66 s: a 2 cm drop at 0.4 m/s, then ``drift`` m along x at ``drift_speed`` (blown along
    the ground), then still. Flown = desired + 5 mm in y (+ ``cruise_offset`` in y while cruising)."""
    t = np.round(np.arange(0.0, end, 0.001), 6)
    corners = [0, 10, 60, 65]
    desired = np.column_stack([np.interp(t, corners, [-9, -9, 6, 6]), np.zeros_like(t),
                               np.interp(t, corners, [GROUND, -1, -1, -0.05])])
    flown = desired.copy()
    flown[:, 1] += 0.005 + np.where((t > 11) & (t < 61), cruise_offset, 0.0)
    after = t >= motors_off
    fall = np.clip((t - motors_off) / 0.05, 0.0, 1.0)
    flown[after, 2] = -0.05 + (0.05 + GROUND) * fall[after]
    slide = np.clip((t - motors_off - 0.05) * drift_speed, 0.0, drift)
    flown[after, 0] += slide[after]
    keep = t <= 66.0
    return FlightLog(odom_t=t, odom_position=flown, odom_yaw=np.zeros_like(t), desired_t=t[keep],
                     desired_position=desired[keep], desired_yaw=np.zeros(keep.sum()), waypoints=LANDING_WPS,
                     collision_t=np.array([]), wall_duration=20.0, motors_off_t=motors_off)


def test_a_clean_landing_completes_at_rest_near_the_last_waypoint():
    result = evaluate(_landing())
    assert result.completed and result.reasons == ()
    assert result.waypoints_reached == 4
    assert result.motors_off_time == 66.0
    assert result.rest_time == pytest.approx(66.05 + 0.5, abs=0.002)  # still 0.5 s after the drop ends
    assert result.evaluation_end == result.rest_time
    assert result.landing_error == pytest.approx(np.hypot(0.005, 0.02), abs=1e-6)  # resting 2 cm below B's z
    assert result.final_position == pytest.approx((6.0, 0.005, GROUND), abs=1e-6)
    # The descent at 0.19 m/s stops 2 cm above the ground: the touchdown is the drop at 0.4 m/s after motors
    # off, when the body comes within 3 mm of its resting height (1.7 cm into the drop), not the descent
    # passing 4 cm (0.19 m/s), where the old evaluation took it.
    assert result.touchdown_speed == pytest.approx(0.4, abs=1e-3)
    assert result.touchdown_time == pytest.approx(66.0 + 0.017 / 0.4, abs=1.5e-3)
    assert result.as_dict()['reasons'] == [] and result.as_dict()['completed'] is True
    assert result.bounce == 0.0  # it never rose again after its first ground contact


def test_the_touchdown_speed_is_the_body_s_as_it_meets_the_ground_not_a_foot_s():
    """One foot touches 2.4 cm up at 0.03 m/s (a vehicle tilted 0.14 rad in the wind), then the body pivots
    down onto the other feet at 0.2 m/s: the touchdown speed is the 0.2 m/s of that last part."""
    log = _landing()
    t = log.odom_t
    ground_z = GROUND
    height = np.interp(t, [60.0, 63.0, 64.0, 64.12, 80.0], [0.97, 0.054, 0.024, 0.0, 0.0])
    down = t >= 60.0
    log.odom_position[down, 2] = ground_z - height[down]
    result = evaluate(log)
    assert result.touchdown_time == pytest.approx(64.0 + 0.021 / 0.2, abs=1.5e-3)
    assert result.touchdown_speed == pytest.approx(0.2, abs=1e-3)


def test_a_bounce_after_the_first_contact_is_measured_from_the_lowest_point():
    log = _landing()
    after = np.flatnonzero(log.odom_t >= 66.06)
    # 1 cm up and down again over 0.2 s once on the ground (the ground is at GROUND, NED z down).
    hop = 0.01 * np.sin(np.pi * np.clip((log.odom_t[after] - 66.06) / 0.2, 0.0, 1.0))
    log.odom_position[after, 2] -= hop
    assert evaluate(log).bounce == pytest.approx(0.01, abs=2e-5)


def test_blown_into_a_wall_after_motors_off_is_measured_at_rest():
    log = _landing(drift=1.5)
    log.collision_t, log.collision_bodies = np.array([69.2]), ('wall_east',)
    result = evaluate(log)
    # A landing error taken 0.3 s after the last reference would say 0.13 m; at rest it is 1.5 m.
    assert result.landing_error == pytest.approx(1.5, abs=1e-3)
    assert result.rest_time == pytest.approx(66.05 + 3.0 + 0.5, abs=0.002)
    assert not result.completed
    codes = [r.split(':')[0] for r in result.reasons]
    assert codes == [Reason.COLLISION.value, Reason.LANDING_OFF_TARGET.value]
    assert result.reasons[0] == 'collision: wall_east at t = 69.20 s' and result.collisions == 1


def test_still_moving_at_the_timeout_is_not_completed():
    result = evaluate(_landing(drift=10.0, drift_speed=0.1), MissionCriteria(rest_timeout=5.0))
    assert np.isnan(result.rest_time) and result.evaluation_end == pytest.approx(71.0)
    assert result.landing_error == pytest.approx(np.hypot(0.1 * 4.95, 0.0206), abs=1e-3)
    assert [r.split(':')[0] for r in result.reasons] == ['not_at_rest', 'landing_off_target']


def test_faults_and_a_missing_landing_are_reasons():
    log = _landing()
    log.faults = ((30.0, 'controller_lost: no answer for 0.5 s'), (31.0, 'something odd'))
    log.motors_off_t = float('nan')
    log.time_limit = 900.0
    result = evaluate(log)
    assert not result.completed
    assert result.reasons[:2] == ('controller_lost: no answer for 0.5 s', 'fault: something odd')
    assert result.reasons[2].startswith('not_landed:') and result.reasons[3].startswith('time_limit:')
    assert result.faults == ('controller_lost: no answer for 0.5 s', 'something odd')


def test_a_waypoint_missed_by_the_flight_is_a_reason():
    result = evaluate(_landing(cruise_offset=0.3))
    assert result.waypoints_reached == 2
    assert result.reasons == ('waypoint_missed: waypoint 2 [6.0, 0.0, -1.0] not reached within 0.10 m',)


def test_rest_time_counts_from_motors_off():
    t = np.arange(0.0, 5.0, 0.01)
    p = np.zeros((t.size, 3))
    p[:, 0] = np.clip(t, 0.0, 2.0) * 0.1  # moves at 0.1 m/s until 2 s
    assert rest_time(t, p, 0.0, 0.02, 0.5) == pytest.approx(2.5)
    assert rest_time(t, p, 3.0, 0.02, 0.5) == pytest.approx(3.5)  # already still at motors off
    assert np.isnan(rest_time(t, p, 0.0, 0.02, 3.5))  # never still for that long before the end
    assert rest_time(t, p, 0.0, 0.2, 0.5) == pytest.approx(0.5)  # slower than the threshold: still


def test_bad_criteria_are_refused():
    with pytest.raises(ValueError, match='landing_tolerance'):
        evaluate(_landing(), MissionCriteria(landing_tolerance=float('nan')))


def test_collisions_count_until_the_evaluation_ends_whatever_the_log_holds_after():
    log = _landing()
    # One after motors off but before rest counts; one after the end (a bag recorded on) does not.
    log.collision_t, log.collision_bodies = np.array([66.2, 70.0]), ('ground', 'pillar')
    result = evaluate(log)
    assert result.collisions == 1 and result.collision_bodies == ('ground',)
    assert result.reasons == ('collision: ground at t = 66.20 s',)
