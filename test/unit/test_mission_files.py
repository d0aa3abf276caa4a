"""Mission files replace the waypoints (nothing merged), refuse unknown names, and give the spawn pose."""
import math
import os

import numpy as np
import pytest
import yaml

from quad_control.planning.mission import (MissionError, load_mission, parse_spawn, spawn_of_mission,
                                           waypoint_keys)
from quad_control.planning.spawn_tool import main as spawn_main

ROOT = os.path.join(os.path.dirname(__file__), '..', '..')
MISSION = os.path.join(ROOT, 'config', 'mission.yaml')
THREE = os.path.join(ROOT, 'test', 'rostest', 'missions', 'three_waypoints.yaml')


def test_a_three_waypoint_file_gives_three_waypoints():
    waypoints, steady = load_mission(THREE)
    assert waypoints.shape == (3, 4) and steady.tolist() == [1.0, 1.0]
    assert load_mission(MISSION)[0].shape == (4, 4)


def test_unknown_names_in_a_mission_file_are_refused(tmp_path):
    path = tmp_path / 'typo.yaml'
    path.write_text('x0: 0.0\ny0: 0.0\nz0: 0.0\nx1: 1.0\ny1: 0.0\nz1: -1.0\nsteadytime0: 2.0\n')
    with pytest.raises(MissionError, match='typo.yaml: unknown parameter.*steadytime0'):
        load_mission(str(path))


def test_waypoint_keys_are_the_indexed_names_only():
    assert waypoint_keys({'x0': 0, 'yaw3': 1, 'steadyTime1': 2, 'mapTimeout': 3, 'mission_file': 'f'}) == \
        ['steadyTime1', 'x0', 'yaw3']


def test_the_package_mission_spawns_where_simulator_yaml_says():
    with open(os.path.join(ROOT, 'config', 'simulator.yaml')) as stream:
        sim = yaml.safe_load(stream)
    spawn, yaw = spawn_of_mission(load_mission(MISSION)[0])
    assert spawn == sim['spawn']
    assert yaw == pytest.approx(sim['spawn_yaw'], abs=1e-7)


def test_spawn_converts_ned_to_enu():
    spawn, yaw = spawn_of_mission(np.array([[-3.0, 2.0, -0.5, math.pi], [0.0, 0.0, -1.0, 0.0]]))
    assert spawn == [2.0, -3.0, 0.5]
    assert yaw == pytest.approx(-0.5 * math.pi)  # NED pi (south) = ENU -pi/2


@pytest.mark.parametrize('text, expected', [('1 2 0', ([1.0, 2.0, 0.0], None)),
                                            ('[1, -2, 0.5, 0.3]', ([1.0, -2.0, 0.5], 0.3))])
def test_spawn_text(text, expected):
    assert parse_spawn(text) == expected


@pytest.mark.parametrize('text', ['1 2', '1 2 3 4 5', '1 nan 0', 'a b c'])
def test_bad_spawn_text_is_refused(text):
    with pytest.raises(MissionError, match='expected "x y z"'):
        parse_spawn(text)


def test_spawn_tool_prints_the_launch_values(capsys):
    assert spawn_main([MISSION, 'position']) == 0
    assert yaml.safe_load(capsys.readouterr().out) == [0.0, -9.0, 0.0]
    assert spawn_main([THREE, 'yaw', '--spawn', 'mission']) == 0
    assert float(capsys.readouterr().out) == pytest.approx(0.5 * math.pi)
    assert spawn_main([THREE, 'yaw', '--spawn', '1 2 0 0.25']) == 0
    assert float(capsys.readouterr().out) == 0.25
    assert spawn_main([THREE, 'position', '--spawn', '1 2']) == 1
    assert 'mission_spawn' in capsys.readouterr().err
