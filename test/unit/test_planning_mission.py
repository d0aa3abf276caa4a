"""The report's arena mission planned end to end by the core, and the planner's refusals and bounds."""
import dataclasses
import os

import numpy as np
import pytest
import yaml

from quad_control.frames import wrap_angle
from quad_control.mapping.occupancy import load_map
from quad_control.planning.config import PlannerConfig
from quad_control.planning.distance import exact_clearance
from quad_control.planning.mission import load_mission
from quad_control.planning.planner import APPlanner2D, PlanStatus
from quad_control.planning.summary import plan_summary

ROOT = os.path.join(os.path.dirname(__file__), '..', '..')
PILLAR_NED = np.array([-5.0, 0.0])  # the pillar at ENU (0, -5), in front of the straight path


@pytest.fixture(scope='module')
def mission():
    with open(os.path.join(ROOT, 'config', 'planner.yaml')) as stream:
        cfg = PlannerConfig.from_dict(yaml.safe_load(stream))
    occupancy = load_map(os.path.join(ROOT, 'worlds', 'maps', 'arena.yaml'))
    waypoints, steady = load_mission(os.path.join(ROOT, 'config', 'mission.yaml'))
    planner = APPlanner2D(cfg)
    result = planner.plan(waypoints, steady, occupancy)
    return cfg, occupancy, waypoints, steady, planner, result


def test_mission_reaches_every_waypoint_within_eps(mission):
    cfg, _, waypoints, steady, _, result = mission
    assert result.ok, result.reason
    traj = result.trajectory
    assert traj.position[0] == pytest.approx(waypoints[0, :3]) and traj.yaw[0] == waypoints[0, 3]
    assert len(result.segment_ends) == len(waypoints) - 1
    for k, end in enumerate(result.segment_ends):
        assert np.linalg.norm(traj.position[end] - waypoints[k + 1, :3]) <= cfg.p_eps
        assert abs(wrap_angle(waypoints[k + 1, 3] - traj.yaw[end])) <= cfg.o_eps
        # steadyTime[k] of hovering follows, at rest on the segment's end.
        hover = slice(end + 1, end + 1 + int(np.ceil(steady[k] / cfg.sampleTimeMax - 1e-9)))
        assert np.sum(traj.dt[hover]) == pytest.approx(steady[k])
        assert np.all(traj.position[hover] == traj.position[end])
        assert not np.any(traj.velocity[hover])


def test_mission_escapes_the_local_minimum_in_front_of_the_pillar(mission):
    _, _, _, _, _, result = mission
    assert result.status is PlanStatus.ESCAPED
    escape = result.escapes[0]
    assert escape.segment == 2 - 1  # the segment from B (-9, 0, -1) to C (6, 0, -1)
    start = np.array(escape.start)
    # Stalled on the straight line x_ENU = 0 in front of (south of) the pillar, about 1 m from its surface.
    assert start[0] < PILLAR_NED[0] and abs(start[1]) < 0.1
    assert 0.5 < np.linalg.norm(start - PILLAR_NED) - 0.25 < 1.75
    # ... and the escape ends beyond it.
    assert escape.end[0] > PILLAR_NED[0]


def test_mission_keeps_clearance_from_every_occupied_cell(mission):
    _, _, _, _, planner, result = mission
    clearance = exact_clearance(result.trajectory.position[:, :2], planner.analysis)
    assert clearance.min() >= 0.3


def test_mission_respects_the_acceleration_bounds(mission):
    cfg, _, _, _, _, result = mission
    traj = result.trajectory
    assert np.linalg.norm(traj.acceleration, axis=1).max() <= cfg.maxAcc * (1 + 1e-9)
    assert np.abs(traj.acceleration[:, 2]).max() <= cfg.maxVerticalAcc
    assert np.linalg.norm(traj.velocity, axis=1).max() <= cfg.maxVel_p * (1 + 1e-9)
    assert np.abs(traj.yaw_rate).max() <= cfg.maxVel_o * (1 + 1e-9)
    assert np.abs(traj.yaw_acceleration).max() <= cfg.maxAcc * (1 + 1e-9)


def test_velocity_acceleration_and_jerk_agree_with_the_positions(mission):
    cfg, _, _, _, _, result = mission
    traj = result.trajectory
    dt = traj.dt[1:, None]
    v0, a0, a1 = traj.velocity[:-1], traj.acceleration[:-1], traj.acceleration[1:]
    # Constant jerk over each interval, within maxJerk: the acceleration is continuous (no step at lift-off).
    jerk = np.diff(traj.acceleration, axis=0) / dt
    assert np.linalg.norm(jerk, axis=1).max() <= cfg.maxJerk * (1 + 1e-9)
    assert np.linalg.norm(jerk, axis=1).max() >= 0.99 * cfg.maxJerk  # the bound is what shapes the starts
    assert not np.any(traj.acceleration[0]) and not np.any(traj.acceleration[-1])
    # v_{k+1} - v_k = dt (a_k + a_{k+1}) / 2 and p_{k+1} - p_k = dt v_k + dt^2 (2 a_k + a_{k+1}) / 6.
    assert np.diff(traj.velocity, axis=0) == pytest.approx(0.5 * dt * (a0 + a1), abs=1e-12)
    assert np.diff(traj.position, axis=0) == pytest.approx(dt * v0 + dt ** 2 * (2 * a0 + a1) / 6, abs=1e-12)
    # Backward differences of the positions differ from v_{k+1} by dt (a_k + 2 a_{k+1}) / 6 <= maxAcc dt / 2.
    backward = np.diff(traj.position, axis=0) / dt
    assert np.abs(backward - traj.velocity[1:]).max() <= 0.5 * cfg.maxAcc * dt.max() + 1e-12
    # Second differences of the positions (uneven steps) against the accelerations, to O(maxJerk dt).
    t = traj.times
    middle = slice(1, -1)
    h0, h1 = np.diff(t)[:-1, None], np.diff(t)[1:, None]
    second = 2 * (h0 * traj.position[2:] - (h0 + h1) * traj.position[middle] + h1 * traj.position[:-2]) / (
        h0 * h1 * (h0 + h1))
    moving = (h0[:, 0] > 0) & (h1[:, 0] > 0)
    assert np.abs(second - traj.acceleration[middle])[moving].max() <= cfg.maxJerk * cfg.sampleTimeMax
    yaw = np.unwrap(traj.yaw)
    w0, aw0, aw1 = traj.yaw_rate[:-1], traj.yaw_acceleration[:-1], traj.yaw_acceleration[1:]
    dts = traj.dt[1:]
    assert np.abs(np.diff(traj.yaw_acceleration) / dts).max() <= cfg.maxJerk * (1 + 1e-9)
    assert np.diff(traj.yaw_rate) == pytest.approx(0.5 * dts * (aw0 + aw1), abs=1e-12)
    assert np.diff(yaw) == pytest.approx(dts * w0 + dts ** 2 * (2 * aw0 + aw1) / 6, abs=1e-12)
    assert np.all(traj.yaw > -np.pi) and np.all(traj.yaw <= np.pi)


def test_trajectory_is_continuous_and_the_take_off_vertical(mission):
    cfg, _, waypoints, _, _, result = mission
    traj = result.trajectory
    steps = np.linalg.norm(np.diff(traj.position, axis=0), axis=1)
    assert steps.max() <= cfg.maxVel_p * cfg.sampleTimeMax + 1e-12  # no jump, between segments either
    take_off = traj.position[:result.segment_ends[0] + 1]
    assert np.abs(take_off[:, :2] - waypoints[0, :2]).max() < 1e-9
    assert np.all(traj.position[:, 2] <= 1e-12)  # never below the ground (NED z = 0)


def test_sample_times_follow_section_2_1(mission):
    cfg, _, _, _, _, result = mission
    moving = result.trajectory.dt[1:][np.linalg.norm(result.trajectory.velocity[1:], axis=1) > 0]
    levels = set(np.round(moving, 9))
    assert {cfg.sampleTimeMin, cfg.sampleTimeMax, 0.5 * (cfg.sampleTimeMin + cfg.sampleTimeMax)} <= levels


def test_summary_of_the_mission(mission):
    _, occupancy, waypoints, _, _, result = mission
    summary = plan_summary(result.trajectory, occupancy, waypoints, result.escapes)
    assert summary['points'] == len(result.trajectory)
    assert summary['local_minimum_escaped'] is True
    assert set(summary['min_clearance']) == {'wall', 'obstacle 2', 'obstacle 3', 'obstacle 4'}
    assert summary['min_clearance_any'] >= 0.3
    assert summary['max_acceleration'] <= 2.0 + 1e-9
    # Straight-line lower bound: 1 m up, 15 m across, 0.95 m down.
    assert 16.95 < summary['path_length'] < 1.3 * 16.95
    assert all(dp <= 0.01 + 1e-9 and dyaw <= 0.01 + 1e-9 for dp, dyaw in summary['waypoint_errors'])


def test_replanning_on_the_same_map_gives_the_same_trajectory(mission):
    _, _, waypoints, steady, planner, result = mission
    again = planner.plan(waypoints, steady)  # no map: the last one is reused
    assert again.ok and np.array_equal(again.trajectory.position, result.trajectory.position)


@pytest.mark.parametrize('poses, status, match', [
    ([[-9, 0, -1, 0]], PlanStatus.BAD_REQUEST, 'at least 2 poses'),
    ([[-9, 0, -1, 0], [6, np.nan, -1, 0]], PlanStatus.BAD_REQUEST, 'not finite'),
    ([[-9, 0, -1, 0], [12, 0, -1, 0]], PlanStatus.BAD_REQUEST, 'off the map'),
    ([[-9, 0, -1, 0], [-5, 0, -1, 0]], PlanStatus.BAD_REQUEST, 'inside an obstacle'),
    ([[-9, 0, -1, 0], [6, 0, 0.5, 0]], PlanStatus.BAD_REQUEST, 'below the ground'),
    ([[-9, 0, -1, 0], [9, 0, -1, 0]], PlanStatus.REACHED, ''),  # north of the wall: connected round the open side
])
def test_bad_requests_are_refused_with_a_reason(mission, poses, status, match):
    _, _, _, _, planner, _ = mission
    result = planner.plan(np.array(poses, dtype=float))
    assert result.status in (status, PlanStatus.ESCAPED) if status is PlanStatus.REACHED else result.status is status
    assert match in result.reason
    if not result.ok:
        assert len(result.trajectory) == 0


def test_unreachable_goal_and_no_map():
    occupancy = load_map(os.path.join(ROOT, 'worlds', 'maps', 'arena.yaml'))
    planner = APPlanner2D(PlannerConfig())
    result = planner.plan(np.array([[-9, 0, -1, 0], [6, 0, -1, 0]]))
    assert result.status is PlanStatus.NO_MAP and 'no map' in result.reason
    closed = occupancy.data.copy()
    rows, cols = np.nonzero(closed[:40] >= 0)
    closed[25, :] = 100  # a wall across the whole map, north of the spawn point at ENU y = -9 (row 10)
    result = planner.plan(np.array([[-9, 0, -1, 0], [6, 0, -1, 0]]),
                          occupancy=type(occupancy)(closed, occupancy.resolution, occupancy.origin))
    assert result.status is PlanStatus.UNREACHABLE and 'cannot be reached' in result.reason


def test_planning_is_bounded_in_steps_and_time(mission):
    cfg, occupancy, waypoints, steady, _, _ = mission
    few = APPlanner2D(dataclasses.replace(cfg, maxSteps=5000))
    result = few.plan(waypoints, steady, occupancy)
    assert result.status is PlanStatus.TIMED_OUT and 'maxSteps' in result.reason
    assert result.steps <= 5000 + 1024
    ticks = iter(np.arange(0.0, 1e6, 0.5))  # a clock that advances 0.5 s per reading
    slow = APPlanner2D(dataclasses.replace(cfg, maxPlanTime=2.0), clock=lambda: next(ticks))
    result = slow.plan(waypoints, steady, occupancy)
    assert result.status is PlanStatus.TIMED_OUT and 'maxPlanTime' in result.reason
