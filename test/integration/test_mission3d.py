"""APPlanner3D flies its missions through main.launch (real nodes, a real master, headless, as fast as possible):
config/mission3d.yaml on worlds/obstacles3d (over the low box, through the gate, under the beam: only a 3D plan
keeps that line), then the report's mission on the default arena. The flown path is read from the recorded bag.
Needs the built workspace (run by script/run_tests.sh --integration). Each launch runs on a master of its own,
on a free port (quad_control.evaluation.runner), so the file runs alone or next to the other integration tests.

Wall time measured at load 8-13 on 2 cores: the 3D mission (86.3 s simulated) 121 s, the arena mission (75.0 s
simulated) 87 s, the module 228 s (about 50 and 45 s for the flights on a quieter machine).
"""
import os
import time
from xml.etree import ElementTree

import numpy as np
import pytest
from scipy.spatial import cKDTree

from quad_control.evaluation.runner import fly_mission
from quad_control.mapping.octomap_builder import default_octomap_path
from quad_control.planning3d.octree import read_voxels
from quad_control.planning3d.voxels import voxel_map
from quad_control.ros.bag_log import read_bag

ROOT = os.path.join(os.path.dirname(__file__), '..', '..')
MISSION_3D = os.path.abspath(os.path.join(ROOT, 'config', 'mission3d.yaml'))
CLEARANCE = 0.37
"""The plan's clearance bound [m] (planTest3D): rotor tips 0.27 m (URDF) + clearanceMargin 0.1 m."""
TRACKING = 0.06
"""Bound on the tracking error [m] of the flights (3D measured 3.45 cm; the flown path may be that far off the
plan, so the flown clearance is bounded by CLEARANCE - TRACKING, still beyond the rotor tips)."""


def height_above_ground(position):
    """Height [m] above the ground of (N, 3) world NED positions."""
    return -position[:, 2]


def clearance(points, vmap):
    """(N,) distance [m] from each of ``points`` (N, 3) world NED to the nearest occupied voxel's box."""
    centres = vmap.centres(np.argwhere(vmap.occupied))
    _, idx = cKDTree(centres).query(points, k=8)
    gap = np.maximum(np.abs(points[:, None, :] - centres[idx]) - 0.5 * vmap.resolution, 0.0)
    return np.linalg.norm(gap, axis=-1).min(axis=1)


@pytest.fixture(scope='module')
def mission3d(tmp_path_factory):
    folder = str(tmp_path_factory.mktemp('mission3d'))
    start = time.monotonic()
    result, bag, _ = fly_mission(folder, 'planner:=APPlanner3D', 'world_name:=obstacles3d', f'mission:={MISSION_3D}')
    print(f'3D mission: {time.monotonic() - start:.0f} s wall for {result["sim_duration"]:.1f} s simulated')
    log, _ = read_bag(bag)
    return result, log


def test_the_3d_mission_completes_without_a_collision(mission3d):
    result, log = mission3d
    assert result['completed'], result['reasons']
    assert result['collisions'] == 0, result['collision_bodies']
    assert result['waypoints_reached'] == 4
    # The whole flight is in the bag: odometry from t = 0 to the evaluation's end.
    assert log.odom_t[0] <= 1e-9 and log.odom_t[-1] >= result['rest_time'] - 0.01


def test_the_3d_mission_flies_over_the_box_through_the_gate_under_the_beam(mission3d):
    """planTest3D's checks on the plan, applied to the flown path (world NED: north = ENU y), with the plan's
    clearance bound less the tracking bound."""
    _, log = mission3d
    position = log.odom_position
    north, east, height = position[:, 0], position[:, 1], height_above_ground(position)
    margin = CLEARANCE - TRACKING
    # The low box: north in [-4.9, -4.1], east in [-7, 4], 1 m high.
    over = (north > -4.9) & (north < -4.1)
    assert over.any(), 'the flight never crossed the low box'
    print(f'over the box: height >= {height[over].min():.3f} m, |east| <= {np.abs(east[over]).max():.3f} m')
    assert height[over].min() > 1.0 + margin
    assert np.abs(east[over]).max() < 4.0
    # The gate: north in [-1.15, -0.85], opening east in [-1, 1], 2.4 m high.
    gate = (north > -1.15) & (north < -0.85)
    assert gate.any(), 'the flight never crossed the gate'
    print(f'through the gate: |east| <= {np.abs(east[gate]).max():.3f} m, height <= {height[gate].max():.3f} m')
    assert np.abs(east[gate]).max() < 1.0 - margin
    assert height[gate].max() < 2.4 - margin
    # The beam: north in [2.3, 2.7], underside 2 m above the ground.
    beam = (north > 2.3) & (north < 2.7)
    assert beam.any(), 'the flight never crossed the beam'
    print(f'under the beam: height <= {height[beam].max():.3f} m, |east| <= {np.abs(east[beam]).max():.3f} m')
    assert height[beam].max() < 2.0 - margin
    assert np.abs(east[beam]).max() < 4.0
    # Every flown point (every 10th of the 1 kHz odometry: 1 cm apart at most at the plan's speed) keeps its
    # distance from the octomap's occupied voxels.
    flown = clearance(position[::10], voxel_map(read_voxels(default_octomap_path('obstacles3d'))))
    print(f'least clearance of the flown path: {flown.min():.3f} m')
    assert flown.min() >= margin


def two_d_mission_bounds():
    """The 2D mission's bounds, as test/rostest/mission.test gives them to its check (PController, the arena)."""
    path = os.path.join(os.path.dirname(__file__), '..', 'rostest', 'mission.test')
    test = ElementTree.parse(path).getroot().find('test')
    return {p.get('name'): float(p.get('value')) for p in test.findall('param')}


def within_the_2d_mission_bounds(result):
    bounds = two_d_mission_bounds()
    assert result['max_position_error_tracking'] <= bounds['max_position_error']
    assert result['rms_position_error_tracking'] <= bounds['max_rms_position_error']
    assert result['max_yaw_error_tracking'] <= bounds['max_yaw_error']
    assert result['landing_error'] <= bounds['max_landing_error']


def test_the_3d_mission_tracks_and_lands_within_bounds(mission3d):
    result, _ = mission3d
    print({k: round(result[k], 5) for k in ('max_position_error_tracking', 'rms_position_error_tracking',
                                            'max_yaw_error_tracking', 'landing_error')})
    # Within the 2D mission's bounds (mission.test: 1.2 cm / 0.3 cm / 0.004 rad / 3.5 cm). Measured with the
    # jerk-limited plan: 0.78 / 0.14 cm (excluding take-off), yaw 0.0034 rad, landing at rest 2.05 cm.
    within_the_2d_mission_bounds(result)


def test_applanner3d_flies_the_arena_mission(tmp_path):
    """APPlanner3D on the default world (the arena, its octree worlds/octo/arena.bt) with the report's mission."""
    start = time.monotonic()
    result, _, _ = fly_mission(str(tmp_path / 'arena3d'), 'planner:=APPlanner3D')
    print(f'arena with APPlanner3D: {time.monotonic() - start:.0f} s wall;',
          {k: round(result[k], 5) for k in ('max_position_error_tracking', 'max_yaw_error_tracking',
                                            'landing_error', 'sim_duration')})
    assert result['completed'], result['reasons']
    assert result['collisions'] == 0, result['collision_bodies']
    assert result['waypoints_reached'] == 4
    # Measured: 0.80 / 0.14 cm, yaw 0.0033 rad, landing 2.02 cm (APPlanner2D's: 0.75 / 0.15 cm, 0.0022 rad).
    within_the_2d_mission_bounds(result)
