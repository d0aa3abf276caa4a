"""Escape from a local minimum: the submap path keeps navEta from obstacles and is flown within bounds."""
import os

import numpy as np
import pytest

from quad_control.mapping.analyzer import MapAnalyzer
from quad_control.mapping.occupancy import OccupancyMap, load_map
from quad_control.planning.config import PlannerConfig
from quad_control.planning.distance import exact_clearance
from quad_control.planning.escape import EscapeError, plan_escape
from quad_control.planning.follower import follow_path
from quad_control.planning.kinematics import Budget, Samples, at_rest
from quad_control.planning.outcome import Segment

ARENA = os.path.join(os.path.dirname(__file__), '..', '..', 'worlds', 'maps', 'arena.yaml')
MISSION = PlannerConfig(navFuncRadius=3.0, navEta=0.5, navRatio=2, navVelocity=0.25, navSampleTime=0.01)


def polyline_clearance(polyline, analysis, spacing=0.01):
    pts = np.concatenate([np.linspace(a, b, max(int(np.linalg.norm(b - a) / spacing), 2))
                          for a, b in zip(polyline[:-1], polyline[1:], strict=True)])
    return exact_clearance(pts, analysis).min()


@pytest.fixture(scope='module')
def arena():
    occupancy = load_map(ARENA)
    return occupancy, MapAnalyzer().analyze(occupancy)


def test_escape_in_front_of_the_pillar_goes_round_it(arena):
    occupancy, analysis = arena
    start = np.array([-6.3, 0.0])   # NED, 1.05 m south of the pillar at ENU (0, -5) = NED (-5, 0)
    goal = np.array([6.0, 0.0])
    plan = plan_escape(start, goal, occupancy, analysis.labels > 0, MISSION)
    assert not plan.final  # the goal is 12 m away: the exit is on the submap's border ...
    assert plan.polyline[0] == pytest.approx(start)  # ... and the path starts where the UAV is
    # The border nearest the goal: its cell centres lie within a submap cell of start + navFuncRadius.
    assert plan.polyline[-1][0] == pytest.approx(start[0] + 3.0, abs=1.5 * plan.cell)
    # The polyline keeps the grown obstacles' clearance, less the half-diagonal of a fine cell.
    assert polyline_clearance(plan.polyline, analysis) >= MISSION.navEta - 0.5 * np.sqrt(2) * 0.1
    assert len(plan.polyline) <= 8  # line of sight removed the staircase


def test_goal_inside_the_submap_is_reached_exactly(arena):
    occupancy, analysis = arena
    plan = plan_escape(np.array([-6.3, 0.0]), np.array([-4.0, 0.3]), occupancy, analysis.labels > 0, MISSION)
    assert plan.final and plan.polyline[-1] == pytest.approx([-4.0, 0.3])


def test_enclosed_uav_has_no_escape():
    data = np.zeros((60, 60), dtype=np.int8)
    data[20:40, 20] = data[20:40, 39] = data[20, 20:40] = data[39, 20:40] = 100  # a closed box around (3, 3)
    occupancy = OccupancyMap(data, 0.1, (0.0, 0.0, 0.0))
    labels = MapAnalyzer().analyze(occupancy).labels
    cfg = PlannerConfig(navFuncRadius=1.5, navEta=0.3, navRatio=1)
    with pytest.raises(EscapeError):
        plan_escape(np.array([3.0, 3.0]), np.array([5.5, 5.5]), occupancy, labels > 0, cfg)


@pytest.mark.parametrize('speed', [0.25, 1.0, 2.0])
def test_flying_a_right_angle_stays_near_the_path_within_the_acceleration_and_jerk_bounds(speed):
    cfg = PlannerConfig(navVelocity=speed, navEta=0.4, navSampleTime=0.01, maxAcc=2.0, maxJerk=10.0, ka=1.0)
    polyline = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 3.0]])
    state = at_rest(0.0, 0.0, -1.0, 0.0)
    samples = Samples()
    state, outcome = follow_path(state, polyline, (3.0, 3.0, -1.0, 0.0), True, cfg, samples, Budget(10**6, 10.0))
    assert outcome is Segment.DONE
    cols = samples.as_arrays()
    xy = np.stack([cols['x'], cols['y']], axis=1)
    # Distance to the L: the corner is swung wide by at most a quarter of navEta, or cut inside by the carrot,
    # which is at least the travel in 2 maxAcc / maxJerk ahead (0.1, 0.4, 0.8 m here; measured cuts 0.028,
    # 0.084, 0.201 m).
    lookahead = max(min(max(2.0 * speed ** 2 / cfg.maxAcc, 0.05), 0.25 * cfg.navEta),
                    2.0 * speed * cfg.maxAcc / cfg.maxJerk)
    off_first = np.where(xy[:, 0] <= 3.0, np.abs(xy[:, 1]), np.hypot(xy[:, 0] - 3.0, xy[:, 1]))
    off_second = np.where(xy[:, 1] >= 0.0, np.abs(xy[:, 0] - 3.0), np.hypot(xy[:, 0] - 3.0, xy[:, 1]))
    assert np.minimum(off_first, off_second).max() <= 0.25 * cfg.navEta + 0.25 * lookahead + 0.02
    v = np.stack([cols['vx'], cols['vy'], cols['vz']], axis=1)
    acc = np.stack([cols['ax'], cols['ay'], cols['az']], axis=1)
    assert np.linalg.norm(acc, axis=1).max() <= cfg.maxAcc * (1 + 1e-9)
    # Constant jerk over each step, within maxJerk, from rest: the samples agree with one another.
    full_v, full_a = np.vstack([np.zeros(3), v]), np.vstack([np.zeros(3), acc])
    jerk = np.diff(full_a, axis=0) / cols['dt'][:, None]
    assert np.linalg.norm(jerk, axis=1).max() <= cfg.maxJerk * (1 + 1e-9)
    assert np.diff(full_v, axis=0) == pytest.approx(0.5 * cols['dt'][:, None] * (full_a[1:] + full_a[:-1]), abs=1e-12)
    assert np.linalg.norm(xy[-1] - [3.0, 3.0]) <= cfg.navErrTolerance
    assert np.linalg.norm(v[:, :2], axis=1).max() == pytest.approx(speed, rel=0.02)
