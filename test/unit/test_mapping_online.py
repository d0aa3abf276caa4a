"""The map built in flight (quad_control.mapping.online): a synthetic scan of a wall into the OctoMap and its
2D projection (free in front of the wall, occupied on it, unknown behind it and where no ray went)."""
import os

import numpy as np
import pytest

from quad_control.mapping.occupancy import FREE, OCCUPIED, UNKNOWN
from quad_control.mapping.online import MapperConfig, OnlineMap
from quad_control.mapping.projection import read_octree


def _wall_scan(x=3.05, origin=(0.0, 0.0, 1.0)):
    """Returns on the plane x = ``x`` for azimuths within +-30 deg and elevations within +-15 deg."""
    az, el = np.meshgrid(np.radians(np.arange(-30, 30.01, 0.5)), np.radians(np.linspace(-15, 15, 16)))
    d = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], axis=-1).reshape(-1, 3)
    r = (x - origin[0]) / d[:, 0]
    return np.asarray(origin) + d * r[:, None], np.asarray(origin, dtype=float)


@pytest.fixture
def mapped():
    config = MapperConfig(origin_x=-2.0, origin_y=-4.0, width=80, height=80, decimation=1)
    online = OnlineMap(config)
    points, origin = _wall_scan()
    assert online.insert(points, origin) == len(points)
    return online, online.project()


def _cell(occupancy, x, y):
    col = int(np.floor((x - occupancy.origin[0]) / occupancy.resolution))
    row = int(np.floor((y - occupancy.origin[1]) / occupancy.resolution))
    return occupancy.data[row, col]


def test_wall_is_occupied_in_front_free_behind_unknown(mapped):
    _, occupancy = mapped
    assert occupancy.data.shape == (80, 80) and occupancy.origin[:2] == (-2.0, -4.0)
    # The wall's cells (x in [3.0, 3.1)) across the scanned width, |y| <= tan(30 deg) * 3 = 1.7 m.
    for y in np.arange(-1.5, 1.51, 0.1):
        assert _cell(occupancy, 3.05, y) == OCCUPIED
        assert _cell(occupancy, 3.45, y) == UNKNOWN  # behind the wall: never seen
    for x in np.arange(0.35, 2.9, 0.1):
        assert _cell(occupancy, x, 0.05) == FREE  # the rays' way to the wall
    assert _cell(occupancy, -1.0, 0.05) == UNKNOWN  # behind the sensor: no ray
    assert _cell(occupancy, 1.5, -3.5) == UNKNOWN  # outside the scanned sector
    occupied_x = occupancy.origin[0] + (np.nonzero(occupancy.data == OCCUPIED)[1] + 0.5) * occupancy.resolution
    np.testing.assert_allclose(occupied_x, 3.05, atol=1e-9)  # nothing else is occupied


def test_repeated_scans_keep_the_geometry_and_voxels(mapped):
    online, first = mapped
    points, origin = _wall_scan()
    online.insert(points, origin)
    np.testing.assert_array_equal(online.project().data, first.data)
    centres, sizes = online.occupied_voxels()
    assert len(centres) > 0
    np.testing.assert_allclose(sizes, 0.1, rtol=1e-6)
    assert np.all(np.abs(centres[:, 0] - 3.05) < 0.051)


def test_written_tree_reads_back(mapped, tmp_path):
    online, occupancy = mapped
    path = os.path.join(tmp_path, 'explored.bt')
    online.write_bt(path)
    tree = read_octree(path)
    assert tree.getResolution() == pytest.approx(0.1)
    assert tree.getNumLeafNodes() == online.tree.getNumLeafNodes()


def test_integration_range_bounds_the_hits():
    online = OnlineMap(MapperConfig(origin_x=-2.0, origin_y=-4.0, width=80, height=80, decimation=1,
                                    max_range=2.0))
    online.insert(*_wall_scan())
    occupancy = online.project()
    assert not (occupancy.data == OCCUPIED).any()  # the wall is 3 m away
    assert _cell(occupancy, 1.5, 0.05) == FREE and _cell(occupancy, 2.6, 0.05) == UNKNOWN


def test_bad_config_is_refused():
    from quad_control.config import ConfigError
    with pytest.raises(ConfigError, match='min_z'):
        MapperConfig(min_z=2.0, max_z=1.0)
    with pytest.raises(ConfigError, match='prob_hit'):
        MapperConfig(prob_hit=0.4)
