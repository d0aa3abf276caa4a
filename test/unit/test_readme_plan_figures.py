"""The README's published plan figures are what the planner gives for the report's mission (config/planner.yaml,
config/mission.yaml, worlds/maps/arena.yaml): the test fails when either drifts, within the rounding shown."""
import os
import re

import pytest
import yaml

from quad_control.mapping.occupancy import load_map
from quad_control.planning.config import PlannerConfig
from quad_control.planning.mission import load_mission
from quad_control.planning.planner import APPlanner2D
from quad_control.planning.summary import plan_summary

ROOT = os.path.join(os.path.dirname(__file__), '..', '..')
COUNTS = {'one': 1, 'two': 2, 'three': 3}
SENTENCE = (r'the plan has (?P<points>[\d,]+) points over (?P<duration>[\d.]+) s, (?P<length>[\d.]+) m, at most '
            r'(?P<speed>[\d.]+) m/s and (?P<acceleration>[\d.]+) m/s\^2, at least (?P<clearance>[\d.]+) m from every '
            r'obstacle, with (?P<escapes>\w+) navigation-function escape')


def rounding(text):
    """Half of the last digit shown in ``text`` (e.g. '73.85' -> 0.005)."""
    return 0.5 * 10.0 ** -(len(text.split('.')[1]) if '.' in text else 0)


@pytest.fixture(scope='module')
def figures():
    with open(os.path.join(ROOT, 'README.md')) as stream:
        match = re.search(SENTENCE, ' '.join(stream.read().split()))
    assert match, 'README: the sentence with the plan figures is missing or reworded'
    with open(os.path.join(ROOT, 'config', 'planner.yaml')) as stream:
        cfg = PlannerConfig.from_dict(yaml.safe_load(stream))
    occupancy = load_map(os.path.join(ROOT, 'worlds', 'maps', 'arena.yaml'))
    waypoints, steady = load_mission(os.path.join(ROOT, 'config', 'mission.yaml'))
    result = APPlanner2D(cfg).plan(waypoints, steady, occupancy)
    assert result.ok, result.reason
    return match.groupdict(), plan_summary(result.trajectory, occupancy, waypoints, result.escapes), cfg


def test_readme_plan_size_and_escapes(figures):
    shown, summary, _ = figures
    assert summary['points'] == int(shown['points'].replace(',', ''))
    assert summary['escapes'] == COUNTS.get(shown['escapes'], shown['escapes'])


@pytest.mark.parametrize('key, figure', [('duration', 'duration'), ('length', 'path_length'),
                                         ('speed', 'max_speed'), ('acceleration', 'max_acceleration'),
                                         ('clearance', 'min_clearance_any')])
def test_readme_plan_figures_within_their_rounding(figures, key, figure):
    shown, summary, _ = figures
    assert summary[figure] == pytest.approx(float(shown[key]), abs=rounding(shown[key]) * (1 + 1e-9)), \
        f'README shows {key} {shown[key]}, the plan gives {summary[figure]}'


def test_readme_speed_and_acceleration_are_the_configured_limits(figures):
    """"at most 0.3 m/s and 2.0 m/s^2" are the planner's maxVel_p and maxAcc, which the plan reaches."""
    shown, summary, cfg = figures
    assert float(shown['speed']) == cfg.maxVel_p and float(shown['acceleration']) == cfg.maxAcc
    assert cfg.maxVel_p * 0.99 <= summary['max_speed'] <= cfg.maxVel_p * (1 + 1e-9)
    assert cfg.maxAcc * 0.99 <= summary['max_acceleration'] <= cfg.maxAcc * (1 + 1e-9)
