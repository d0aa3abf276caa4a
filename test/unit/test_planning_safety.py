"""Unsafe plans and bad requests: the clearance bound from the vehicle's radius, the speed bound in 3D on
escape paths, refusals of requests too big to plan, and unknown cells counted as occupied."""
import math

import numpy as np
import pytest

from quad_control.mapping.occupancy import OccupancyMap
from quad_control.planning.config import PlannerConfig
from quad_control.planning.distance import exact_clearance
from quad_control.planning.follower import follow_path
from quad_control.planning.kinematics import Budget, Samples, at_rest
from quad_control.planning.outcome import Segment
from quad_control.planning.planner import APPlanner2D, PlanStatus
from quad_control.vehicle import load_vehicle

MISSION = dict(sampleTimeMin=0.002, sampleTimeMax=0.01, etaWall=1.2, etaObst=1.75, kr=3.0, maxVel_p=0.3,
               maxVel_o=0.5, navFuncRadius=3.0, navEta=0.5, navVelocity=0.25, navSampleTime=0.01, navRatio=2)
CENTRES = (np.arange(100) + 0.5) * 0.1


def pillar_map(value=100):
    """10 m x 10 m (ENU origin 0, 0), a disc of radius 0.5 m at ENU (5, 5) with cells of ``value``."""
    cx, cy = np.meshgrid(CENTRES, CENTRES)
    return OccupancyMap(np.where(np.hypot(cx - 5.0, cy - 5.0) < 0.5, value, 0).astype(np.int8), 0.1, (0, 0, 0))


def test_vehicle_radius_is_the_rotor_tips_extent_from_the_urdf():
    model = load_vehicle()
    # Hubs 0.17 m from the centre, discs of radius 0.1 m (worlds/hummingbird/hummingbird.urdf).
    assert model.radius == pytest.approx(0.27, abs=1e-9)
    assert model.radius > model.arm_length
    assert APPlanner2D(PlannerConfig()).clearance_bound == pytest.approx(0.37, abs=1e-9)


def test_a_waypoint_nearer_an_obstacle_than_the_bound_is_refused_with_its_distance():
    planner = APPlanner2D(PlannerConfig(**MISSION), vehicle_radius=0.27)
    # NED north = ENU y: 0.3 m east of the disc's edge (ENU x = 5.8, y = 5).
    result = planner.plan([[2.0, 5.0, -1.0, 0.0], [5.0, 5.8, -1.0, 0.0]], [], pillar_map())
    assert result.status is PlanStatus.BAD_REQUEST and len(result.trajectory) == 0
    assert 'pose 1' in result.reason and 'clearance bound 0.370 m' in result.reason
    distance = float(result.reason.split(' is ')[1].split(' m ')[0])
    assert distance == pytest.approx(0.25, abs=0.06)  # 0.3 m from the disc, minus the cells' rasterisation
    # 0.45 m away is accepted, and the plan keeps the bound everywhere.
    result = planner.plan([[2.0, 5.0, -1.0, 0.0], [5.0, 5.95, -1.0, 0.0]], [], pillar_map())
    assert result.ok, result.reason
    assert exact_clearance(result.trajectory.position[:, :2], planner.analysis).min() >= planner.clearance_bound


def test_a_larger_vehicle_or_margin_refuses_the_same_plan():
    waypoints = [[2.0, 5.0, -1.0, 0.0], [5.0, 6.2, -1.0, 0.0]]
    assert APPlanner2D(PlannerConfig(**MISSION), vehicle_radius=0.27).plan(waypoints, [], pillar_map()).ok
    result = APPlanner2D(PlannerConfig(**MISSION, clearanceMargin=0.5), vehicle_radius=0.27).plan(
        waypoints, [], pillar_map())
    assert result.status is PlanStatus.BAD_REQUEST and 'clearanceMargin 0.5 m' in result.reason


def test_escape_path_speed_norm_is_bounded_while_climbing():
    cfg = PlannerConfig(**MISSION)
    samples = Samples()
    # Cruise 0.25 m/s along the path while climbing 2 m: the two must share maxVel_p = 0.3 m/s.
    state, outcome = follow_path(at_rest(0.0, 0.0, 0.0, 0.0), np.array([[0.0, 0.0], [4.0, 0.0]]),
                                 (4.0, 0.0, -2.0, 0.0), False, cfg, samples, Budget(10**6, 10.0))
    assert outcome is Segment.DONE
    cols = samples.as_arrays()
    speed = np.sqrt(cols['vx'] ** 2 + cols['vy'] ** 2 + cols['vz'] ** 2)
    assert speed.max() <= cfg.maxVel_p * (1 + 1e-9)
    assert speed.max() >= 0.99 * cfg.maxVel_p  # the bound is met, not avoided by flying slowly


@pytest.mark.parametrize('request_, words', [
    (dict(steady=[1e4]), 'maxPoints = 200000'),
    (dict(z=-1000.0), 'above the ceiling'),
    (dict(yaw=1e300), 'outside [-2 pi, 2 pi]'),
    (dict(yaw=-7.0), 'outside [-2 pi, 2 pi]'),
    (dict(z=math.nan), 'not finite'),
    (dict(steady=[math.inf]), 'steady times must be finite'),
])
def test_requests_too_big_to_plan_are_refused_at_once(request_, words):
    planner = APPlanner2D(PlannerConfig(**MISSION), vehicle_radius=0.27)
    goal = [8.0, 2.0, request_.get('z', -1.0), request_.get('yaw', 0.0)]
    result = planner.plan([[2.0, 2.0, -1.0, 0.0], goal], request_.get('steady', []), pillar_map())
    assert result.status is PlanStatus.BAD_REQUEST, result.reason
    assert words in result.reason
    assert result.steps == 0 and result.plan_time < 0.5


def test_point_estimate_is_a_lower_bound_of_the_plan():
    planner = APPlanner2D(PlannerConfig(**MISSION), vehicle_radius=0.27)
    result = planner.plan([[2.0, 2.0, -1.0, 0.0], [8.0, 2.0, -1.0, 0.0]], [3.0], pillar_map())
    assert result.ok
    # 6 m at 0.3 m/s = 20 s at 0.01 s -> 2,000 + 300 hover points at least: a bound just under passes.
    tight = APPlanner2D(PlannerConfig(**MISSION, maxPoints=2301), vehicle_radius=0.27)
    again = tight.plan([[2.0, 2.0, -1.0, 0.0], [8.0, 2.0, -1.0, 0.0]], [3.0], pillar_map())
    assert len(result.trajectory) > 2301
    assert again.status is PlanStatus.TIMED_OUT and 'maxPoints = 2301' in again.reason
    refused = APPlanner2D(PlannerConfig(**MISSION, maxPoints=2000), vehicle_radius=0.27).plan(
        [[2.0, 2.0, -1.0, 0.0], [8.0, 2.0, -1.0, 0.0]], [3.0], pillar_map())
    assert refused.status is PlanStatus.BAD_REQUEST and refused.steps == 0


def wall_of(value):
    """A wall of ``value`` cells across the map at ENU y in [4.5, 5.5): north and south halves."""
    data = np.zeros((100, 100), dtype=np.int8)
    data[45:55, :] = value
    return OccupancyMap(data, 0.1, (0.0, 0.0, 0.0))


def test_unknown_cells_are_occupied_by_default():
    waypoints = [[2.0, 5.0, -1.0, 0.0], [8.0, 5.0, -1.0, 0.0]]  # NED north 2 -> 8 crosses the band
    result = APPlanner2D(PlannerConfig(**MISSION), vehicle_radius=0.27).plan(waypoints, [], wall_of(-1))
    assert result.status is PlanStatus.UNREACHABLE, result.reason
    inside = APPlanner2D(PlannerConfig(**MISSION), vehicle_radius=0.27).plan(
        [[2.0, 5.0, -1.0, 0.0], [5.0, 5.0, -1.0, 0.0]], [], wall_of(-1))
    assert inside.status is PlanStatus.BAD_REQUEST and 'inside an obstacle' in inside.reason
    free = APPlanner2D(PlannerConfig(**MISSION, unknownIsOccupied=False), vehicle_radius=0.27).plan(
        waypoints, [], wall_of(-1))
    assert free.ok, free.reason
    assert np.all(np.diff(free.trajectory.position[:, 0]) >= -1e-9)  # straight through the band
