"""The whole pipeline (issue 6): SDF world -> .bt -> 2D map, checked against the worlds' exact geometry.

The issue's check runs both ways: every occupied cell lies within one cell (0.1 m) of a wall or pillar
(nothing invented), and every cell a wall or pillar overlaps lies within 0.1 m of an occupied cell (nothing
missing). The distances are measured from the SDF shapes, independently of PyBullet and OctoMap.
"""
import os

import numpy as np
import pytest
import yaml
from test_world_building_helpers import arena_like, box, footprint_distance, map_errors, upright_shapes, write_world

from quad_control import PACKAGE_DIR
from quad_control.frames import enu_to_ned
from quad_control.mapping.occupancy import FREE, load_map
from quad_control.mapping.octomap_builder import OctomapBuildConfig, build_octomap
from quad_control.mapping.projection import ProjectionConfig, build_map
from quad_control.planning.config import PlannerConfig
from quad_control.planning.planner import APPlanner2D
from quad_control.world import resolve_world

CELL = 0.1
MISSION_NED = [(-9, 0, 0, 0), (-9, 0, -1, -np.pi / 2), (6, 0, -1, 0), (6, 0, -0.05, 0)]  # docs/ROS_API.md, Manager
UAV_RADIUS = 0.17 + 0.1  # arm (docs/ROS_API.md, Vehicle) plus a rotor's radius [m]


def pipeline(world, folder):
    """buildOcto + buildMap with the launch files' defaults, into ``folder``; (map, voxel grid, .bt path)."""
    octo = os.path.join(folder, 'w.bt')
    _, grid = build_octomap(OctomapBuildConfig(world=world, output=octo))
    path, occupancy = build_map(ProjectionConfig(octomap=octo, output=os.path.join(folder, 'w')))
    return load_map(path), grid, octo


@pytest.fixture(scope='module')
def arena(tmp_path_factory):
    return pipeline('arena', str(tmp_path_factory.mktemp('arena')))


def test_arena_map_has_the_spec_grid(arena):
    occupancy, _, _ = arena
    assert occupancy.data.shape == (201, 201)
    assert occupancy.resolution == CELL and occupancy.origin == (-10.0, -10.0, 0.0)
    assert set(np.unique(occupancy.data)) == {FREE, 100}  # the box is all known: no unknown cell


def test_arena_map_matches_walls_and_pillars_within_one_cell(arena):
    occupancy, _, _ = arena
    invented, missing = map_errors(occupancy, upright_shapes(resolve_world('arena')))
    # Cells overlapping a body are occupied: an occupied centre is at most half a diagonal off it.
    assert invented <= np.sqrt(2) / 2 * CELL + 1e-9
    assert missing <= CELL + 1e-9


def test_arena_pillars_and_walls_each_in_place(arena):
    occupancy, _, _ = arena
    for x, y in [(0, -5), (-1, 0), (1.5, 3)]:  # docs/ROS_API.md, Arena: pillars of radius 0.25 m
        row, col = occupancy.cell_of((x, y))
        block = occupancy.occupied()[row - 3:row + 3, col - 3:col + 3]
        # A 0.25 m disc centred on a cell corner overlaps 8 cells per quadrant (3 x 3 but the far corner cell).
        assert block[1:5, 1:5].all() and block.sum() == 32
    rows = np.nonzero(occupancy.occupied()[:, occupancy.cell_of((0, 0))[1]])[0]
    y = occupancy.center_of(np.stack([rows, np.zeros_like(rows)], axis=1))[:, 1]
    np.testing.assert_allclose(y[y > 7], [7.35, 7.45])  # the north wall's 0.15 m spans cells 7.3 .. 7.5


def test_arena_octree_is_volumetric_and_ends_at_the_bodies_tops(arena):
    _, grid, _ = arena
    heights = grid.occupied.sum(axis=(0, 1))
    assert heights[50] == 0 and heights[0] == heights[49] > 0  # 5 m bodies: layers 0 .. 4.9 m, not 5.0
    assert np.all(heights[:50] == heights[0])  # the same section at every height: solid walls and pillars


def test_shipped_arena_map_is_this_pipelines_output(arena):
    occupancy, _, octo = arena
    with open(octo, 'rb') as fresh, open(os.path.join(PACKAGE_DIR, 'worlds', 'octo', 'arena.bt'), 'rb') as shipped:
        assert fresh.read() == shipped.read()
    shipped = load_map(os.path.join(PACKAGE_DIR, 'worlds', 'maps', 'arena.yaml'))
    np.testing.assert_array_equal(shipped.data, occupancy.data)
    assert shipped.origin == occupancy.origin and shipped.resolution == occupancy.resolution
    with open(os.path.join(PACKAGE_DIR, 'worlds', 'maps', 'arena.yaml')) as stream:
        assert yaml.safe_load(stream)['image'] == 'arena.pgm'  # relative, as fixMap.py leaves it


@pytest.fixture(scope='module')
def other_world(tmp_path_factory):
    """Walls as the arena, pillars elsewhere, and a box turned by 0.6 rad: a world the map was never made for."""
    folder = tmp_path_factory.mktemp('other')
    crate = box('crate', (-3.0, -3.5, 0.4, 0, 0, 0.6), (1.2, 0.4, 0.8))
    world = write_world(folder / 'other.world', arena_like([(0.4, -4.2), (-2.2, 1.0), (2.0, 3.4)], [crate]))
    occupancy, _, _ = pipeline(world, str(folder))
    return world, occupancy


def test_other_world_map_matches_its_bodies_within_one_cell(other_world):
    world, occupancy = other_world
    invented, missing = map_errors(occupancy, upright_shapes(world))
    assert invented <= np.sqrt(2) / 2 * CELL + 1e-9
    assert missing <= CELL + 1e-9
    assert occupancy.occupied()[occupancy.cell_of((0, -5))[0], occupancy.cell_of((0, -5))[1]] == 0  # moved


def test_planner_plans_a_collision_free_mission_on_the_other_world(other_world):
    world, occupancy = other_world
    with open(os.path.join(PACKAGE_DIR, 'config', 'planner.yaml')) as stream:
        config = PlannerConfig.from_dict(yaml.safe_load(stream))
    result = APPlanner2D(config).plan(MISSION_NED, [1.0, 1.0, 1.0], occupancy)
    assert result.ok, result.reason
    path_enu = enu_to_ned(result.trajectory.position)[:, :2]
    np.testing.assert_allclose(path_enu[-1], [0.0, 6.0], atol=0.02)
    clearance = footprint_distance(path_enu, upright_shapes(world))
    assert clearance.min() > UAV_RADIUS, f'the path passes {clearance.min():.3f} m from a body'
