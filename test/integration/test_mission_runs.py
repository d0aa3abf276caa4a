"""Whole-mission runs through roslaunch (real nodes, a real master): determinism, the recorded bag, and the
mission flown with the hierarchical Controller. Needs the built workspace (run by script/run_tests.sh)."""
import json
import os
import re

import pytest

from quad_control.evaluation.mission import evaluate
from quad_control.evaluation.runner import fly_mission
from quad_control.ros.bag_log import ODOMETRY, REFERENCE, read_bag, topic_counts

README = os.path.join(os.path.dirname(__file__), '..', '..', 'README.md')
UNITS = {'cm': 0.01, 'rad': 1.0, 's': 1.0, '': 1.0}
# README results-table row -> the evaluation's figures, in the order the row shows them.
README_ROWS = {
    'max / RMS position error, excluding take-off': ('max_position_error_tracking', 'rms_position_error_tracking'),
    'max / RMS yaw error, excluding take-off': ('max_yaw_error_tracking', 'rms_yaw_error_tracking'),
    'max position error, whole flight (take-off included)': ('max_position_error',),
    'landing error at the last waypoint, at rest (3D / horizontal)': ('landing_error', 'landing_error_horizontal'),
    'collisions': ('collisions',),
    'simulated flight': ('sim_duration',),
}


def shown(text):
    """(value in SI units, half of the last digit shown) of each 'number unit' in ``text``, e.g. '2.45 cm'."""
    figures = []
    for number, unit in re.findall(r'(\d+(?:\.\d+)?)\s*(cm|rad|s)?\b', text):
        decimals = len(number.split('.')[1]) if '.' in number else 0
        scale = UNITS[unit]
        figures.append((float(number) * scale, 0.5 * 10.0 ** -decimals * scale))
    return figures


def readme_results():
    """The README's results table: {row label: [(value, rounding), ...]}."""
    with open(README) as stream:
        text = stream.read()
    table = text.split('## Results', 1)[1].split('\n\n', 2)[2]
    rows = {}
    for line in table.splitlines():
        cells = [c.strip() for c in line.strip().strip('|').split('|')]
        if len(cells) == 2 and cells[0] in README_ROWS:
            rows[cells[0]] = shown(cells[1])
    missing = sorted(set(README_ROWS) - set(rows))
    assert not missing, f'README results table lacks the rows {missing}: a renamed row would go unchecked'
    return rows, text


def drift(result, key, value, rounding):
    """'' when ``result[key]`` rounds to ``value`` as the README shows it, else the discrepancy."""
    if abs(result[key] - value) <= rounding * (1 + 1e-9):
        return ''
    return f'README shows {key} = {value:g} (+-{rounding:g}), the run gives {result[key]:g}'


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
    # Odometry at 1 kHz of simulated time from t = 0 to beyond the last desired point, one stamped reference per
    # control step of the flight, one wrench per odometry (the lockstep).
    print('bag counts:', counts, 'samples:', result['samples'])
    # Measured: 76517 odometry, 74157 references (= samples), 76540 wrenches (the recorder subscribes to the
    # odometry last, so it may miss the first few of it, never of the wrench).
    assert counts[ODOMETRY] >= result['samples']
    assert counts[REFERENCE] == result['samples']
    # At shutdown the controller may end a few steps before the simulator (measured: 7 odometry messages of
    # 81478 without their answer once the monitor waits for the UAV at rest), never more than a few.
    assert counts['/hummingbird/command/wrenchNED'] >= counts[ODOMETRY] - 50
    # The bag evaluates to the monitor's live figures.
    log, extras = read_bag(bag)
    # The simulator held t = 0 until the recorder and the monitor listened: the bag has the whole flight, and
    # the monitor evaluated every desired point it holds.
    assert log.odom_t[0] <= 1e-9  # t = 0, stored at 1 ns: rosbag play drops entries at time 0
    assert len(set(log.desired_t.tolist())) == result['samples'] == int(round(result['sim_duration'] * 1000)) + 1
    offline = evaluate(log)
    assert offline.max_position_error_tracking == pytest.approx(result['max_position_error_tracking'], abs=1e-6)
    assert extras['result']['completed']


def test_mission_with_the_hierarchical_controller(tmp_path):
    result, _ = fly(str(tmp_path / 'controller'), 'controller:=Controller')
    assert result['completed'], result
    assert result['collisions'] == 0
    print('Controller mission:', json.dumps(result, indent=1))
    # The README's "With `controller:=Controller` ...: 2.3 cm / 0.0056 rad excluding take-off, no collision."
    _, text = readme_results()
    sentence = re.search(r'With `controller:=Controller`[^:]*: ([^,]*) excluding take-off', text, re.S)
    assert sentence, 'README: the Controller mission sentence is missing'
    (position, position_rounding), (yaw, yaw_rounding) = shown(sentence.group(1))
    drifts = [drift(result, 'max_position_error_tracking', position, position_rounding),
              drift(result, 'max_yaw_error_tracking', yaw, yaw_rounding)]
    assert not any(drifts), '\n'.join(d for d in drifts if d)
    # As many desired points as simulated milliseconds, and a tracking part between take-off and touchdown.
    assert result['samples'] == int(round(result['sim_duration'] * 1000.0)) + 1
    assert result['touchdown_start'] - result['takeoff_end'] >= 66.0  # measured 67.05 s of 74.21 s


def test_readme_results_table_is_what_the_mission_gives(two_runs):
    """The published figures are the evaluation's, within the rounding the README shows."""
    result, _ = two_runs[0]
    rows, _ = readme_results()
    assert set(rows) == set(README_ROWS), f'README results rows missing: {set(README_ROWS) - set(rows)}'
    drifts = []
    for label, keys in README_ROWS.items():
        figures = rows[label]
        assert len(figures) == len(keys), (label, figures)
        drifts += [drift(result, key, value, rounding) for key, (value, rounding) in zip(keys, figures, strict=True)]
    assert not any(drifts), '\n'.join(d for d in drifts if d)
