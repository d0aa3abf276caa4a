"""The explorer's test of the remaining trajectory (quad_control.planning.validity)."""
import numpy as np
import pytest

from quad_control.mapping.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyMap
from quad_control.planning.validity import ClearanceField, Hazard, check_remaining, progress_index


def _map(fill=FREE):
    # 10 x 10 m of 0.1 m cells, origin ENU (-5, -5).
    return OccupancyMap(data=np.full((100, 100), fill, dtype=np.int8), resolution=0.1, origin=(-5.0, -5.0, 0.0))


def _line(north0, north1, east=0.0, n=201, down=-1.0):
    """Samples NED from north0 to north1 at a constant east and height."""
    north = np.linspace(north0, north1, n)
    return np.stack([north, np.full(n, east), np.full(n, down)], axis=1)


def test_free_map_is_safe():
    verdict = check_remaining(_line(-4, 4), 0, ClearanceField(_map()), clearance=0.35, near_distance=2.0)
    assert verdict.safe and verdict.index is None and verdict.clearance == np.inf


def test_a_new_wall_ahead_is_found_where_the_clearance_is_lost():
    occupancy = _map()
    occupancy.data[60, :] = OCCUPIED  # ENU y in [1.0, 1.1): NED north 1.0..1.1
    positions = _line(-4, 4)  # 0.04 m per sample
    verdict = check_remaining(positions, 0, ClearanceField(occupancy), clearance=0.35, near_distance=2.0)
    assert verdict.hazard is Hazard.OBSTACLE
    # Exactly, the first sample nearer than 0.35 m to the wall (edge at north 1.0) is at 0.65; measured on
    # 0.1 m cells (the cell centre of the sample), 0.70: within one cell.
    assert 0.65 <= positions[verdict.index, 0] <= 0.75
    assert verdict.clearance < 0.0  # the path crosses it
    # Past the wall, the rest is safe.
    later = check_remaining(positions, 150, ClearanceField(occupancy), clearance=0.35, near_distance=2.0)
    assert later.safe and later.clearance == pytest.approx(positions[150, 0] - 1.1, abs=0.06)


def test_a_wall_beside_the_path_keeps_it_safe_when_far_enough():
    occupancy = _map()
    occupancy.data[:, 55] = OCCUPIED  # ENU x in [0.5, 0.6): 0.5 m east of the path
    field = ClearanceField(occupancy)
    assert check_remaining(_line(-4, 4), 0, field, clearance=0.35, near_distance=2.0).safe
    verdict = check_remaining(_line(-4, 4), 0, field, clearance=0.55, near_distance=2.0)
    assert verdict.hazard is Hazard.OBSTACLE and verdict.index == 0
    assert verdict.clearance == pytest.approx(0.5, abs=0.06)


def test_unknown_counts_only_close_ahead():
    occupancy = _map(UNKNOWN)
    occupancy.data[:, 45:55] = FREE  # a known corridor along the path, north of the UAV up to ENU y = 0
    occupancy.data[50:, :] = UNKNOWN
    field = ClearanceField(occupancy)
    positions = _line(-4, 4)
    # The UAV at north -3: the unknown starts 3 m ahead, beyond near_distance: safe (unknown is free far away).
    assert check_remaining(positions, 25, field, clearance=0.35, near_distance=2.0).safe
    # At north -1.5 it is 1.5 m ahead: unsafe, at the first unknown sample.
    verdict = check_remaining(positions, 62, field, clearance=0.35, near_distance=2.0)
    assert verdict.hazard is Hazard.UNKNOWN_AHEAD and positions[verdict.index, 0] == pytest.approx(0.0, abs=0.05)
    # The UAV's own cell being unknown (its blind spot) does not count.
    occupancy.data[20, 50] = UNKNOWN
    assert check_remaining(positions, 25, ClearanceField(occupancy), clearance=0.35, near_distance=2.0).safe


def test_leaving_the_map_is_unsafe():
    verdict = check_remaining(_line(0, 6), 0, ClearanceField(_map()), clearance=0.35, near_distance=2.0)
    assert verdict.hazard is Hazard.OFF_MAP and _line(0, 6)[verdict.index, 0] >= 5.0
    assert 'leaves the map' in verdict.describe(_line(0, 6))


def test_progress_index():
    cumulative = np.cumsum([0.0, 0.01, 0.01, 0.02, 0.01])
    assert progress_index(cumulative, 0.0) == 1  # dt[0] = 0: sample 0 is due at once
    assert progress_index(cumulative, 0.025) == 3
    assert progress_index(cumulative, 10.0) == 4
