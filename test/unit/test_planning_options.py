"""Planner options of table 2.1 on a small map: constant sample time, qDiff caps, gamma 3, yaw wrapping."""
import numpy as np
import pytest

from quad_control.mapping.occupancy import OccupancyMap
from quad_control.planning.config import PlannerConfig
from quad_control.planning.distance import exact_clearance
from quad_control.planning.planner import APPlanner2D, PlanStatus

BASE = dict(sampleTimeMin=0.002, sampleTimeMax=0.01, etaObst=1.0, etaWall=1.0, kr=1.0, maxVel_p=0.4,
            maxVel_o=0.5, navRatio=2, navVelocity=0.25)


def pillar_map():
    """10 m x 10 m (ENU origin 0, 0) with a disc of radius 0.3 m at ENU (5.3, 5): beside the straight path."""
    centres = (np.arange(100) + 0.5) * 0.1
    cx, cy = np.meshgrid(centres, centres)
    data = np.where(np.hypot(cx - 5.3, cy - 5.0) < 0.3, 100, 0).astype(np.int8)
    return OccupancyMap(data, 0.1, (0.0, 0.0, 0.0))


WAYPOINTS = np.array([[2.0, 5.0, -1.0, 3.0], [8.0, 5.0, -1.0, -3.0]])  # NED: north along ENU x = 5


def plan(**options):
    cfg = PlannerConfig(**{**BASE, **options})
    planner = APPlanner2D(cfg)
    result = planner.plan(WAYPOINTS, [0.5], pillar_map())
    assert result.ok, result.reason
    return cfg, planner, result.trajectory


def test_constant_sample_time_when_sample_time_is_set():
    cfg = PlannerConfig.from_dict({**BASE, 'sampleTime': 0.005})
    result = APPlanner2D(cfg).plan(WAYPOINTS, [0.5], pillar_map())
    assert result.ok
    assert result.trajectory.dt[1:] == pytest.approx(0.005)


def test_qdiff_bounds_the_displacement_of_a_step():
    _, _, traj = plan(sampleTimeMin=0.01, qDiffMin=0.001, qDiffMax=0.001)
    steps = np.linalg.norm(np.diff(traj.position, axis=0), axis=1)
    assert steps.max() <= 0.001 * (1 + 1e-9)
    assert steps.max() > 0.0009  # the cap, not something else, is what binds


@pytest.mark.parametrize('gamma', [2.0, 3.0])
def test_both_gammas_pass_the_pillar_with_clearance(gamma):
    cfg, planner, traj = plan(gamma=gamma)
    clearance = exact_clearance(traj.position[:, :2], planner.analysis)[:, 0]
    assert clearance.min() > 0.3
    # The pillar pushes the path west (negative east) as it passes it, more than the straight line would be.
    beside = np.abs(traj.position[:, 0] - 5.0) < 0.2
    assert traj.position[beside, 1].min() < 5.0 - 0.05
    assert np.linalg.norm(traj.acceleration, axis=1).max() <= cfg.maxAcc * (1 + 1e-9)


def test_yaw_turns_the_short_way_across_pi():
    _, _, traj = plan()
    # From 3.0 to -3.0 rad: the wrapped error is +0.283 rad, so the yaw increases through pi.
    assert np.unwrap(traj.yaw).max() == pytest.approx(2 * np.pi - 3.0, abs=0.011)
    assert np.unwrap(traj.yaw).min() >= 3.0 - 1e-9


def test_goal_beyond_the_range_of_the_map_border_is_refused():
    result = APPlanner2D(PlannerConfig(**BASE)).plan(np.array([[2.0, 5.0, -1, 0], [9.99, 5.0, -1, 0]]),
                                                     occupancy=pillar_map())
    assert result.status is PlanStatus.BAD_REQUEST and 'off the map' in result.reason


def test_fast_approach_brakes_in_time_for_the_goal():
    # ka = 3 asks for 3 m/s; followed at |a| <= 2 m/s^2 it would overshoot by v^2 / (2 a) = 2.25 m (off the map).
    cfg = PlannerConfig(**{**BASE, 'ka': 3.0, 'maxVel_p': 0.0})
    empty = OccupancyMap(np.zeros((100, 100), dtype=np.int8), 0.1, (0.0, 0.0, 0.0))
    result = APPlanner2D(cfg).plan(np.array([[1.0, 5.0, -1.0, 0.0], [9.6, 5.0, -1.0, 0.0]]), occupancy=empty)
    assert result.ok, result.reason
    traj = result.trajectory
    assert traj.position[:, 0].max() <= 9.6 + cfg.p_eps
    speed = np.linalg.norm(traj.velocity, axis=1)
    remaining = np.linalg.norm(traj.position - [9.6, 5.0, -1.0], axis=1)
    # Braking bound: v^2 <= 2 (maxAcc / 2) d, plus one step's worth of velocity change.
    assert np.all(speed <= np.sqrt(cfg.maxAcc * remaining) + cfg.maxAcc * cfg.sampleTimeMax + 1e-9)
    assert speed.max() > 2.0  # it did go fast


def test_a_plan_closer_than_min_clearance_is_refused():
    result = APPlanner2D(PlannerConfig(**{**BASE, 'minClearance': 1.5})).plan(WAYPOINTS, [0.5], pillar_map())
    assert result.status is PlanStatus.COLLISION
    assert 'minClearance' in result.reason and len(result.trajectory) == 0
