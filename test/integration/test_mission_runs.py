"""Whole-mission runs through roslaunch (real nodes, a real master): determinism, the recorded bag, and the
mission flown with the hierarchical Controller. Needs the built workspace (run by script/run_tests.sh)."""
import json
import os

import pytest

from quad_control.evaluation.mission import evaluate
from quad_control.evaluation.runner import fly_mission
from quad_control.ros.bag_log import ODOMETRY, REFERENCE, read_bag, topic_counts

FIGURES = ('max_position_error', 'rms_position_error', 'max_yaw_error', 'max_position_error_tracking',
           'rms_position_error_tracking', 'max_yaw_error_tracking', 'landing_error', 'sim_duration', 'collisions')


def fly(folder, *args):
    result, bag, _ = fly_mission(folder, *args)
    return result, bag


@pytest.fixture(scope='module')
def two_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp('mission')
    return [fly(str(base / f'run{k}')) for k in (1, 2)]


def test_two_runs_give_the_same_figures(two_runs):
    (first, _), (second, _) = two_runs
    assert first['completed'] and second['completed']
    for key in FIGURES:
        assert first[key] == pytest.approx(second[key], rel=1e-9, abs=1e-12), key


def test_recorded_bag_has_the_mission(two_runs):
    result, bag = two_runs[0]
    assert os.path.isfile(bag) and not os.path.exists(bag + '.active')
    counts = topic_counts(bag)
    for topic in ('/trajectory', '/planRequest', '/map', '/mission/result', '/hummingbird/command/wrenchNED'):
        assert counts.get(topic, 0) >= 1, topic
    # Odometry at 1 kHz of simulated time, and one stamped reference per control step while tracking.
    expected = result['sim_duration'] * 1000.0
    assert counts[ODOMETRY] >= 0.95 * expected
    assert counts[REFERENCE] >= 0.5 * expected
    assert counts['/hummingbird/command/wrenchNED'] >= 0.95 * counts[REFERENCE]
    # The bag evaluates to the monitor's live figures.
    log, extras = read_bag(bag)
    # The simulator held t = 0 until the recorder and the monitor listened: the bag has the whole flight, and
    # the monitor evaluated every desired point it holds.
    assert log.odom_t[0] == 0.0
    assert len(set(log.desired_t.tolist())) == result['samples']
    offline = evaluate(log)
    assert offline.max_position_error_tracking == pytest.approx(result['max_position_error_tracking'], abs=1e-6)
    assert extras['result']['completed']


def test_mission_with_the_hierarchical_controller(tmp_path):
    result, _ = fly(str(tmp_path / 'controller'), 'controller:=Controller')
    assert result['completed'], result
    assert result['collisions'] == 0
    print('Controller mission:', json.dumps(result, indent=1))
