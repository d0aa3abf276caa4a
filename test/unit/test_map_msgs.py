"""OccupancyGrid <-> OccupancyMap conversion (no ROS master needed)."""
import numpy as np
import pytest

from quad_control.mapping.occupancy import OccupancyMap

nav_msgs = pytest.importorskip('nav_msgs.msg')
map_msgs = pytest.importorskip('quad_control.ros.map_msgs')


def sample_map():
    data = np.zeros((3, 4), dtype=np.int8)
    data[0, 1] = 100
    data[2, 3] = -1
    return OccupancyMap(data, 0.1, (-10.0, -5.0, 0.0))


def test_round_trip_keeps_rows_resolution_and_origin():
    grid = map_msgs.occupancy_to_msg(sample_map())
    assert grid.header.frame_id == 'world'
    assert (grid.info.width, grid.info.height) == (4, 3)
    assert grid.data[1] == 100  # row-major from row 0 (lowest y), as nav_msgs/OccupancyGrid
    back = map_msgs.occupancy_from_msg(grid)
    assert np.array_equal(back.data, sample_map().data)
    assert back.resolution == 0.1  # float32 on the wire, restored
    assert back.origin == pytest.approx((-10.0, -5.0, 0.0))


def test_empty_grid_means_no_map():
    assert map_msgs.occupancy_from_msg(nav_msgs.OccupancyGrid()) is None


@pytest.mark.parametrize('mutate, field', [
    (lambda g: setattr(g, 'data', list(g.data)[:-1]), 'cells'),
    (lambda g: setattr(g.info, 'resolution', 0.0), 'resolution'),
    (lambda g: setattr(g, 'data', [120] * len(g.data)), 'values'),
])
def test_inconsistent_grid_is_refused_naming_the_field(mutate, field):
    grid = map_msgs.occupancy_to_msg(sample_map())
    mutate(grid)
    with pytest.raises(map_msgs.MapMessageError, match=field):
        map_msgs.occupancy_from_msg(grid)
