"""Campaign specs: parsing refuses what it cannot use, naming the key; each flight's draw depends only on the
spec, the seed and its index."""
import dataclasses
import math
import os

import numpy as np
import pytest

from quad_control import PACKAGE_DIR
from quad_control.campaign.spec import POSE_ATTEMPTS, SpecError, load_spec, parse_spec, sample

HOP = os.path.join(PACKAGE_DIR, 'test', 'integration', 'hop.yaml')
BASE = {'flights': 50, 'seed': 7, 'mission': HOP, 'controller': {'choice': ['PController', 'Controller']},
        'model_scale': [0.7, 1.3], 'wind': {'speed': [0.0, 3.0], 'direction_deg': [0.0, 360.0], 'z': 0.0},
        'world': {'choice': ['arena', {'random': {'pillars': 3, 'seed': 2, 'layouts': 4}}]},
        'gains': {'PController': {'kp': {'normal': [10.0, 1.0]}}, 'Controller': {'kp': [7.0, 9.0]}}}


def test_the_shipped_campaigns_parse():
    smoke = load_spec(os.path.join(PACKAGE_DIR, 'config', 'campaigns', 'smoke.yaml'))
    robust = load_spec(os.path.join(PACKAGE_DIR, 'config', 'campaigns', 'robustness.yaml'))
    assert (smoke.flights, robust.flights) == (8, 200)
    assert robust.wind_speed.args == (0.0, 3.0) and robust.model_scale.args == (0.7, 1.3)
    assert os.path.samefile(robust.mission.args[0], os.path.join(PACKAGE_DIR, 'config', 'mission.yaml'))


def test_same_seed_same_draws_whatever_the_flight_count():
    a, b = parse_spec(BASE), parse_spec({**BASE, 'flights': 3})
    assert [sample(a, k) for k in range(3)] == [sample(b, k) for k in range(3)]
    other = parse_spec({**BASE, 'seed': 8})
    assert sample(a, 0) != sample(other, 0)
    assert len({sample(a, k).seed for k in range(50)}) == 50


def test_draws_follow_their_distributions():
    spec = parse_spec(BASE)
    flights = [sample(spec, k) for k in range(50)]
    scales = np.array([f.model_scale for f in flights])
    assert scales.min() >= 0.7 and scales.max() <= 1.3 and scales.std() > 0.1
    for f in flights:
        assert math.isclose(math.hypot(f.wind_x, f.wind_y), f.wind_speed, abs_tol=1e-12)
        assert 0.0 <= f.wind_speed <= 3.0 and f.wind_z == 0.0
        assert set(f.gains) == {'kp'}
        if f.controller == 'Controller':
            assert 7.0 <= f.gains['kp'] <= 9.0
        if f.world == 'random':
            assert f.layout['pillars'] == 3 and f.layout_index == f.flight % 4
        else:
            assert f.world == 'arena' and f.layout is None
    assert {f.controller for f in flights} == {'PController', 'Controller'}
    assert {f.world for f in flights} == {'arena', 'random'}


@pytest.mark.parametrize('change, key', [
    ({'flihgts': 3}, 'flihgts'),
    ({'flights': 0}, 'flights'),
    ({'model_scale': [1.2, 0.8]}, 'model_scale'),
    ({'model_scale': [0.0, 1.0]}, 'model_scale'),
    ({'controller': 'LQR'}, 'controller'),
    ({'wind': {'speed': [0, 1], 'dir': 3}}, 'wind'),
    ({'wind': {'speed': {'normal': [1.0]}}}, 'wind.speed'),
    ({'gains': {'PController': {'kq': 1.0}}}, 'gains.PController'),
    ({'world': 'atlantis'}, 'world'),
    ({'world': {'random': {'pillars': 3, 'radius': [0.5, 0.1]}}}, 'world.random'),
    ({'world': {'random': {'pilars': 3}}}, 'world.random'),
    ({'mission': 'nowhere.yaml'}, 'mission'),
    ({'time_limit': -1}, 'time_limit'),
])
def test_a_bad_spec_is_refused_naming_the_key(change, key):
    with pytest.raises(SpecError, match=key.replace('.', r'\.')):
        parse_spec({**BASE, **change})


def test_a_spec_file_error_names_the_file(tmp_path):
    path = tmp_path / 'bad.yaml'
    path.write_text('flights: [1\n')
    with pytest.raises(SpecError, match='bad.yaml'):
        load_spec(str(path))


SHORT = os.path.join(PACKAGE_DIR, 'config', 'campaigns', 'short_mission.yaml')


def test_spawn_and_goal_draws_follow_their_distributions_from_a_generator_of_their_own():
    plain = parse_spec({**BASE, 'mission': SHORT})
    spec = parse_spec({**BASE, 'mission': SHORT, 'spawn': {'x': [-1.0, 1.0], 'yaw_deg': {'choice': [0, 90]}},
                       'goal': {'x': 3.0, 'y': [-6.0, -5.0]}})
    for k in range(5):
        flight = sample(spec, k)
        # The other parameters are drawn as without the poses (the same table for an unchanged spec).
        assert dataclasses.replace(flight, poses=()) == sample(plain, k)
        assert len(flight.poses) == POSE_ATTEMPTS
        poses = np.array(flight.poses)
        assert np.all((-1 <= poses[:, 0]) & (poses[:, 0] <= 1)) and np.all(np.isnan(poses[:, 1]))
        assert set(poses[:, 2]) <= {0.0, 90.0} and np.all(poses[:, 3] == 3.0)
        assert np.all((-6 <= poses[:, 4]) & (poses[:, 4] <= -5)) and poses[:, 0].std() > 0.2
    assert sample(plain, 0).poses == () and sample(plain, 0).planner == 'APPlanner2D'


def test_bad_spawn_goal_and_planner_keys_are_refused_naming_them():
    for data, words in [({'spawn': {'z': 1.0}}, 'spawn: unknown axes'),
                        ({'spawn': [0.0, 1.0]}, 'spawn: expected'),
                        ({'goal': {'x': [2.0, 1.0]}}, 'goal.x: range'),
                        ({'goal': {'x': 1.0}, 'mission': HOP}, 'lands where it takes off'),
                        ({'planner': 'RRT'}, "planner: unknown 'RRT'"),
                        ({'planner': 'APPlanner3D'}, 'random layout has none'),
                        ({'planner': 'APPlanner3D', 'world': 'deadend'}, 'needs the octree')]:
        with pytest.raises(SpecError, match=words):
            parse_spec({**BASE, 'mission': SHORT, **data})
    spec = parse_spec({**BASE, 'mission': SHORT, 'world': 'arena', 'planner': {'choice': ['APPlanner2D',
                                                                                         'APPlanner3D']}})
    assert {sample(spec, k).planner for k in range(20)} == {'APPlanner2D', 'APPlanner3D'}
