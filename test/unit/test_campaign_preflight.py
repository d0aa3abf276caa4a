"""A campaign flight's preflight: the sampled spawn and goal move the mission's take-off and landing columns,
a draw the planner refuses (inside a pillar) is recorded with its reason and drawn again, every draw refused
is a failed row, and the mission flown is the file main.launch is given."""
import math
import os

import numpy as np
import pytest

from quad_control import PACKAGE_DIR
from quad_control.campaign.flight import run_flight
from quad_control.campaign.preflight import PoseError, moved_mission, preflight
from quad_control.campaign.spec import parse_spec, sample
from quad_control.planning.mission import load_mission, spawn_of_mission

SHORT = os.path.join(PACKAGE_DIR, 'config', 'campaigns', 'short_mission.yaml')
PILLAR_2 = (-1.0, 0.0)
"""ENU (x, y) of the arena's pillar_2 (radius 0.25 m)."""


def params(**spec):
    return sample(parse_spec({'flights': 1, 'seed': 5, 'mission': SHORT, **spec}), 0)


def test_spawn_and_goal_move_the_take_off_and_landing_columns():
    waypoints, _ = load_mission(SHORT)  # NED: (-9, 0) up to 1 m, then 2 m east to (-9, 2), down
    moved = moved_mission(waypoints, (1.5, -8.0, 0.0, 3.0, -7.0))
    np.testing.assert_array_equal(moved[:2, :2], [[-8.0, 1.5], [-8.0, 1.5]])
    np.testing.assert_array_equal(moved[2:, :2], [[-7.0, 3.0], [-7.0, 3.0]])
    np.testing.assert_array_equal(moved[:, 2], waypoints[:, 2])  # heights kept
    assert moved[0, 3] == pytest.approx(math.pi / 2)  # ENU heading 0 (east) is NED yaw pi/2
    spawn, yaw = spawn_of_mission(moved)
    assert spawn == [1.5, -8.0, 0.0] and yaw == pytest.approx(0.0, abs=1e-15)
    same = moved_mission(waypoints, (math.nan,) * 5)
    np.testing.assert_array_equal(same, waypoints)


def test_a_draw_inside_a_pillar_is_refused_with_its_reason_and_drawn_again(tmp_path):
    flight = params(seed=2, spawn={'x': {'choice': [PILLAR_2[0], 0.5]}, 'y': PILLAR_2[1], 'yaw_deg': 75.0})
    refused = [k for k, pose in enumerate(flight.poses) if pose[0] == PILLAR_2[0]]
    first_free = min(k for k in range(len(flight.poses)) if k not in refused)
    pre = preflight(flight, str(tmp_path))
    assert len(pre.refusals) == first_free == 3  # seed 2 draws the pillar three times first
    assert all('pose 0' in r and ('inside an obstacle' in r or 'clearance' in r) for r in pre.refusals), pre.refusals
    np.testing.assert_array_equal(pre.waypoints[0, :2], [0.0, 0.5])
    # ENU heading 75 deg is NED yaw 15 deg; the mission gives only yaw0, so every pose takes it (as the Manager
    # reads the file).
    np.testing.assert_allclose(pre.waypoints[:, 3], math.radians(15.0), rtol=0, atol=1e-15)
    # The mission flown is the file main.launch is given: it loads to the same waypoints, bit for bit.
    np.testing.assert_array_equal(load_mission(pre.mission)[0], pre.waypoints)
    columns = pre.columns()
    assert (columns['spawn_x'], columns['spawn_y']) == (0.5, 0.0)
    assert columns['spawn_yaw_deg'] == pytest.approx(75.0) and columns['flown_mission'] == pre.mission


def test_every_draw_refused_is_a_failed_row(tmp_path):
    with pytest.raises(PoseError, match='all 20 draws refused'):
        preflight(params(spawn={'x': PILLAR_2[0], 'y': PILLAR_2[1]}), str(tmp_path))
    row = run_flight(params(goal={'x': PILLAR_2[0], 'y': PILLAR_2[1]}), str(tmp_path))
    assert not row['completed'] and row['error'].startswith('PoseError: spawn/goal: all 20 draws refused')
    assert row['reasons'].startswith('spawn/goal: ')
    assert 'pose 2 at NED (0.000, -1.000) is inside an obstacle' in row['reasons']


def test_random_layouts_are_drawn_around_each_flights_spawn_and_goal(tmp_path):
    layout = {'random': {'pillars': 8, 'boxes': 4, 'keep_out': 1.2, 'seed': 3, 'layouts': 1}}
    spec = parse_spec({'flights': 3, 'seed': 2, 'mission': SHORT, 'world': layout,
                       'goal': {'x': [-3.0, 3.0], 'y': [-6.0, 0.0]}})
    maps = set()
    for k in range(3):
        pre = preflight(sample(spec, k), str(tmp_path))
        maps.add(pre.map_yaml)
        goal_enu = pre.waypoints[-1, [1, 0]]
        occupied = pre.occupancy.data > 50
        # No occupied cell within the keep-out (less a cell's diagonal) of the goal.
        ys, xs = np.nonzero(occupied)
        origin = pre.occupancy.origin
        cells = np.column_stack([origin[0] + (xs + 0.5) * 0.1, origin[1] + (ys + 0.5) * 0.1])
        assert np.min(np.linalg.norm(cells - goal_enu, axis=1)) > 1.2 - 0.08
    assert len(maps) == 3  # one layout index, three different layouts: one file each


def test_applanner3d_plans_over_the_worlds_octree_and_the_replay_names_it(tmp_path):
    from quad_control.campaign.flight import launch_args
    from quad_control.planning3d.planner import APPlanner3D
    flight = params(world='arena', planner='APPlanner3D', spawn={'x': 0.5})
    pre = preflight(flight, str(tmp_path))
    assert isinstance(pre.planner, APPlanner3D) and pre.planner.has_map
    result = pre.planner.plan(pre.waypoints, pre.steady, pre.occupancy)
    assert result.ok, result.reason
    # Starts at the spawn (NED y = ENU x 0.5) and ends at the mission's landing point.
    np.testing.assert_allclose(result.trajectory.position[0, :2], [-9.0, 0.5], atol=1e-9)
    np.testing.assert_allclose(result.trajectory.position[-1, :2], [-9.0, 2.0], atol=1e-3)
    args = launch_args(flight, pre.world, pre.map_yaml, str(tmp_path / 'replay'), pre.mission)
    assert 'planner:=APPlanner3D' in args and f'mission:={pre.mission}' in args
