"""APPlanner3D on the package's worlds: request checks with named failures; on worlds/obstacles3d the 3D plan is
collision-free, flies over the low box, through the gate and under the beam, and is at least 25 % shorter in
time than APPlanner2D's on the projected map; on the arena it is as good as APPlanner2D's."""
import numpy as np
import pytest
import yaml

from quad_control.mapping.occupancy import load_map
from quad_control.planning.config import PlannerConfig
from quad_control.planning.mission import waypoints_from_params
from quad_control.planning.planner import APPlanner2D, PlanStatus
from quad_control.planning3d.config import Planner3DConfig
from quad_control.planning3d.planner import APPlanner3D

PARAMS = yaml.safe_load(open('config/planner3d.yaml'))
PARAMS_2D = yaml.safe_load(open('config/planner.yaml'))


def mission(name):
    return waypoints_from_params(yaml.safe_load(open(f'config/{name}.yaml')))


@pytest.fixture(scope='module')
def world3d():
    planner = APPlanner3D(Planner3DConfig.from_dict({**PARAMS, 'world': 'obstacles3d'}))
    planner.load_octomap()
    return planner


@pytest.fixture(scope='module')
def plans3d(world3d):
    q, steady = mission('mission3d')
    # The 2D planner at its default maxAcc (2.0): with the mission's 0.4 its potentials, handed over at cruise
    # speed by the escapes, cannot turn away from the projected box in time (the plan passes 0.28 m from it and
    # is refused, COLLISION); the 3D planner flies over it.
    flat = APPlanner2D(PlannerConfig.from_dict({**PARAMS_2D, 'maxAcc': 2.0}))
    return world3d.plan(q, steady), flat.plan(q, steady, load_map('worlds/maps/obstacles3d.yaml'))


def test_the_3d_world_has_its_five_obstacles(world3d):
    vmap = world3d.vmap
    assert len(vmap.obstacles) == 5  # wall, pillar, beam, gate (posts and lintel), low box
    assert vmap.obstacles[0].is_wall and not any(o.is_wall for o in vmap.obstacles[1:])
    assert world3d.timings.read > 0 and world3d.timings.fields > 0


def test_3d_plan_flies_over_through_and_under(world3d, plans3d):
    result, _ = plans3d
    assert result.ok, result.reason
    p = result.trajectory.position
    assert world3d.fields3d.exact_clearance(p).min() >= world3d.clearance_bound - 1e-9
    north, east, height = p[:, 0], p[:, 1], -p[:, 2]
    box = (north > -4.9) & (north < -4.1)
    assert height[box].min() >= 1.0 + world3d.clearance_bound - 1e-9 and np.abs(east[box]).max() < 4.0
    gate = (north > -1.15) & (north < -0.85)
    assert np.abs(east[gate]).max() <= 1.0 - world3d.clearance_bound + 1e-9
    assert height[gate].max() <= 2.4 - world3d.clearance_bound + 1e-9
    beam = (north > 2.3) & (north < 2.7)
    assert height[beam].max() <= 2.0 - world3d.clearance_bound + 1e-9 and np.abs(east[beam]).max() < 4.0


def test_3d_plan_is_at_least_25_percent_shorter_than_the_2d_one(plans3d):
    result, flat = plans3d
    assert result.ok and flat.ok, (result.reason, flat.reason)
    print(f'obstacles3d: 3D plan {result.trajectory.duration:.2f} s, 2D plan {flat.trajectory.duration:.2f} s')
    # Measured: 87.7 s against 136.4 s (36 % shorter); the 2D plan goes round the east ends.
    assert result.trajectory.duration <= 0.75 * flat.trajectory.duration
    assert np.abs(flat.trajectory.position[:, 1]).max() > 4.0


def test_arena_plan_is_as_good_as_the_2d_one():
    q, steady = mission('mission')
    planner = APPlanner3D(Planner3DConfig.from_dict({**PARAMS, 'world': 'arena'}))
    planner.load_octomap()
    result = planner.plan(q, steady)
    flat_planner = APPlanner2D(PlannerConfig.from_dict(PARAMS_2D))
    flat = flat_planner.plan(q, steady, load_map('worlds/maps/arena.yaml'))
    assert result.ok and flat.ok, (result.reason, flat.reason)
    d3, d2 = result.trajectory.duration, flat.trajectory.duration
    c3 = planner.fields3d.exact_clearance(result.trajectory.position).min()
    c2 = flat_planner._clearance(flat.trajectory.position[:, :2]).min()
    print(f'arena: 3D {d3:.2f} s, clearance {c3:.3f} m; 2D {d2:.2f} s, clearance {c2:.3f} m')
    assert abs(d3 - d2) <= 0.05 * d2  # measured 75.5 s against 75.18 s
    assert c3 >= c2 - 0.05  # measured 0.700 m against 0.600 m


@pytest.mark.parametrize('poses, status, words', [
    ([[-9.0, 0.0, -1.5, 0.0]], PlanStatus.BAD_REQUEST, 'at least 2 poses'),
    ([[-9.0, 0.0, -1.5, 0.0], [-4.5, 0.0, -0.5, 0.0]], PlanStatus.BAD_REQUEST, 'inside an obstacle'),
    ([[-9.0, 0.0, -1.5, 0.0], [-4.5, 0.0, -1.2, 0.0]], PlanStatus.BAD_REQUEST, 'under the clearance bound 0.370'),
    ([[-9.0, 0.0, -1.5, 0.0], [-9.0, 0.0, -4.7, 0.0]], PlanStatus.BAD_REQUEST, 'above the ceiling'),
    ([[-9.0, 0.0, -1.5, 0.0], [-9.0, 0.0, 0.2, 0.0]], PlanStatus.BAD_REQUEST, 'below the ground'),
    ([[-9.0, 0.0, -1.5, 0.0], [-12.0, 0.0, -1.5, 0.0]], PlanStatus.BAD_REQUEST, 'off the voxel map'),
    ([[-9.0, 0.0, -1.5, 0.0], [-7.5, 0.0, -1.5, 9.0]], PlanStatus.BAD_REQUEST, 'outside [-2 pi, 2 pi]'),
])
def test_requests_refused_by_name(world3d, poses, status, words):
    result = world3d.plan(poses, [])
    assert result.status is status
    assert words in result.reason
    assert len(result.trajectory) == 0


def test_floor_refusal_and_no_map():
    cfg = Planner3DConfig.from_dict({**PARAMS, 'world': 'obstacles3d', 'minAltitude': 0.5})
    planner = APPlanner3D(cfg, vehicle_radius=0.27)
    result = planner.plan([[-9.0, 0.0, -1.5, 0.0], [-7.0, 0.0, -1.5, 0.0]])
    assert result.status is PlanStatus.NO_MAP
    planner.load_octomap()
    result = planner.plan([[-9.0, 0.0, -1.5, 0.0], [-7.0, 0.0, -0.2, 0.0]])
    assert result.status is PlanStatus.BAD_REQUEST and 'below the floor' in result.reason


def test_config_refuses_unknown_and_inconsistent_parameters():
    from quad_control.planning3d.config import ConfigError
    with pytest.raises(ConfigError, match='did you mean navResolution3D'):
        Planner3DConfig.from_dict({'navResolution3d': 0.2})
    with pytest.raises(ConfigError, match='minAltitude'):
        Planner3DConfig.from_dict({'minAltitude': 5.0, 'maxAltitude': 4.0})
