"""MapAnalyzer: connected obstacles in the report's scan order (top-left of the image first = the wall)."""
import os

import numpy as np
import pytest

from quad_control.mapping.analyzer import MapAnalyzer
from quad_control.mapping.occupancy import OccupancyMap, load_map

ARENA = os.path.join(os.path.dirname(__file__), '..', '..', 'worlds', 'maps', 'arena.yaml')
PILLARS_ENU = np.array([(1.5, 3.0), (-1.0, 0.0), (0.0, -5.0)])  # docs/ROS_API.md, Arena, in scan order (north first)


@pytest.fixture(scope='module')
def arena():
    occupancy = load_map(ARENA)
    return occupancy, MapAnalyzer().analyze(occupancy)


def centroid_enu(occupancy, analysis, label):
    rows, cols = np.nonzero(analysis.labels == label)
    return occupancy.center_of(np.stack([rows, cols], axis=1)).mean(axis=0)


def test_arena_has_one_wall_then_three_pillars(arena):
    occupancy, analysis = arena
    assert len(analysis.obstacles) == 4
    assert [o.is_wall for o in analysis.obstacles] == [True, False, False, False]
    assert len(analysis.walls) == 1 and len(analysis.pillars) == 3


def test_wall_is_the_u_of_three_walls(arena):
    occupancy, analysis = arena
    rows, cols = np.nonzero(analysis.labels == 1)
    xy = occupancy.center_of(np.stack([rows, cols], axis=1))
    # North wall centred at y = 7.425, west/east walls at x = -+7.425, each 15 m long (docs/ROS_API.md, Arena).
    assert xy[:, 1].max() == pytest.approx(7.45, abs=0.1)
    assert xy[:, 0].min() == pytest.approx(-7.45, abs=0.1)
    assert xy[:, 0].max() == pytest.approx(7.45, abs=0.1)
    assert xy[:, 1].min() == pytest.approx(-7.45, abs=0.1)


def test_pillars_found_at_their_centres_in_scan_order(arena):
    occupancy, analysis = arena
    for obstacle, expected in zip(analysis.pillars, PILLARS_ENU, strict=True):
        assert np.linalg.norm(centroid_enu(occupancy, analysis, obstacle.label) - expected) < 0.1
        # A disc of radius 0.25 m covers about pi r^2 / 0.01 = 20 cells (rasterisation: 12..40).
        assert 12 <= obstacle.cells <= 40


def test_scan_starts_at_the_top_left_of_the_image():
    data = np.zeros((10, 10), dtype=np.int8)
    data[1, 8] = 100      # low y: last in the scan even though it is first in memory order
    data[8, 1] = 100      # highest-y row with an obstacle, left: first in the scan -> the wall
    data[8, 6] = 100
    analysis = MapAnalyzer().analyze(OccupancyMap(data, 0.1, (0.0, 0.0, 0.0)))
    assert analysis.labels[8, 1] == 1 and analysis.obstacles[0].is_wall
    assert analysis.labels[8, 6] == 2
    assert analysis.labels[1, 8] == 3


def test_diagonal_cells_are_one_obstacle_and_unknown_is_free():
    data = np.zeros((6, 6), dtype=np.int8)
    data[1, 1] = data[2, 2] = data[3, 3] = 100
    data[0, 5] = -1
    data[5, 0] = 50  # occupied means > 50
    analysis = MapAnalyzer().analyze(OccupancyMap(data, 0.1, (0.0, 0.0, 0.0)))
    assert len(analysis.obstacles) == 1
    assert analysis.obstacles[0].cells == 3


def test_empty_map_has_no_obstacle():
    analysis = MapAnalyzer().analyze(OccupancyMap(np.zeros((5, 7), dtype=np.int8), 0.1))
    assert analysis.obstacles == [] and not analysis.labels.any()
