"""Flying unknown worlds (explore.launch: LIDAR, OctoMapper, Explorer; no prior map), whole missions through
roslaunch on a private master: the arena to the report's goal, and the dead-end world, where the way first
planned is closed by a wall seen only once close, so the UAV must replan. The final map is checked against the
world's SDF geometry where it was seen, both ways, as the world-building tests do. A LIDAR that stops in flight
ends the exploration with a landing in place."""
import os
import re
import signal
import sys
import threading
import time

import numpy as np
import pytest
from scipy.ndimage import binary_dilation, distance_transform_edt

sys.path.insert(0, os.path.join(os.path.dirname(__file__), '..', 'unit'))
from test_world_building_helpers import covered_cells, footprint_distance, upright_shapes  # noqa: E402

from quad_control.evaluation.runner import launch_mission  # noqa: E402
from quad_control.mapping.occupancy import UNKNOWN, load_map  # noqa: E402
from quad_control.world import resolve_world  # noqa: E402

CELL = 0.1


def explore(folder, world):
    run = launch_mission(folder, f'world_name:={world}', launch='explore.launch', record=False, timeout=1800.0)
    if run.result is None:
        raise RuntimeError(f'no evaluation; end of {run.log_path}:\n{run.log_text()[-4000:]}')
    return run


def map_errors_where_seen(folder, world):
    """(largest distance [m] from an occupied cell to the world's bodies, largest distance from a seen body
    cell to an occupied cell, number of seen body cells). A body cell is seen when it is known, or when an
    occupied cell lies within one cell of it (the far side of a thin wall is behind its own near side). A free
    cell known next to a body does not make it seen: a ray grazing a wall crosses the free cells along it and
    ends farther on, and which scans the octomapper integrates depends on the load (a run under load once left
    0.7 m of a wall unknown beside known free cells)."""
    occupancy = load_map(os.path.join(folder, 'explored.yaml'))
    shapes = upright_shapes(resolve_world(world))
    occupied = occupancy.occupied()
    rows, cols = np.nonzero(occupied)
    invented = footprint_distance(occupancy.center_of(np.stack([rows, cols], axis=1)), shapes).max(initial=0.0)
    near_occupied = binary_dilation(occupied, structure=np.ones((3, 3), dtype=bool))
    seen = covered_cells(occupancy, shapes) & ((occupancy.data != UNKNOWN) | near_occupied)
    to_occupied = distance_transform_edt(~occupied, sampling=occupancy.resolution)
    return float(invented), float(to_occupied[seen].max(initial=0.0)), int(seen.sum())


@pytest.fixture(scope='module')
def arena(tmp_path_factory):
    folder = str(tmp_path_factory.mktemp('explore-arena'))
    return folder, explore(folder, 'arena')


@pytest.fixture(scope='module')
def deadend(tmp_path_factory):
    folder = str(tmp_path_factory.mktemp('explore-deadend'))
    return folder, explore(folder, 'deadend')


def test_arena_reaches_the_reports_goal_without_collision(arena):
    folder, run = arena
    result = run.result
    assert run.status == 0, run.log_text()[-3000:]
    assert result['completed'] and result['collisions'] == 0
    assert result['landing_error_horizontal'] < 0.05
    assert os.path.isfile(os.path.join(folder, 'explored.bt'))


def test_arena_map_matches_the_world_where_seen(arena):
    folder, _ = arena
    invented, missing, seen = map_errors_where_seen(folder, 'arena')
    assert seen > 300  # the pillars and the walls' faces along the route
    # Within one cell both ways (arena run: 0.05 m and 0.141 m, a diagonal neighbour).
    assert invented <= CELL + 1e-9
    assert missing <= CELL * np.sqrt(2) + 1e-9


def test_deadend_replans_and_reaches_the_goal(deadend):
    folder, run = deadend
    log = run.log_text()
    replans = re.findall(r'Explorer: replan \d+ \(remaining trajectory unsafe: ([^)]*)', log)
    assert replans, log[-3000:]
    assert run.status == 0 and run.result['completed'] and run.result['collisions'] == 0, log[-3000:]


def test_deadend_map_matches_the_world_where_seen(deadend):
    folder, _ = deadend
    invented, missing, seen = map_errors_where_seen(folder, 'deadend')
    assert seen > 300
    # Within one cell both ways (arena run: 0.05 m and 0.141 m, a diagonal neighbour).
    assert invented <= CELL + 1e-9
    assert missing <= CELL * np.sqrt(2) + 1e-9


def test_a_lidar_that_stops_in_flight_lands_the_uav_where_it_is(tmp_path):
    # The LIDAR's process is killed at t >= 10 s: the simulator reports lidar_failed, the Explorer gives up
    # (its map can no longer show what lies ahead) and lands in place; the monitor fails the mission on the
    # fault, the launch ends with status 3, and nothing collides.
    folder = str(tmp_path)
    killed = {}

    def kill_the_lidar():
        log_path = os.path.join(folder, 'roslaunch.log')
        deadline = time.monotonic() + 600.0
        while time.monotonic() < deadline and 'pid' not in killed:
            text = open(log_path).read() if os.path.exists(log_path) else ''
            pid = re.search(r'cast in process (\d+)', text)
            times = [float(t) for t in re.findall(r'mission: t=([0-9.]+)s', text)]
            if pid and times and times[-1] >= 10.0:
                os.kill(int(pid.group(1)), signal.SIGKILL)
                killed['pid'], killed['t'] = int(pid.group(1)), times[-1]
            time.sleep(0.2)

    killer = threading.Thread(target=kill_the_lidar, daemon=True)
    killer.start()
    run = launch_mission(folder, 'world_name:=arena', launch='explore.launch', record=False, timeout=900.0)
    killer.join(5.0)
    log = run.log_text()
    assert 'pid' in killed, log[-3000:]
    assert 'lidar_failed: the LIDAR process ended (killed by signal 9)' in log, log[-3000:]
    assert re.search(r'Explorer: failed: the map cannot grow any more', log), log[-3000:]
    assert 'Explorer: landing in place' in log, log[-3000:]
    result = run.result
    assert run.status == 3 and result is not None and not result['completed'], log[-3000:]
    codes = {reason.split(':')[0] for reason in result['reasons']}
    assert 'fault' in codes and 'collision' not in codes and 'not_landed' not in codes, result['reasons']
    assert result['collisions'] == 0
