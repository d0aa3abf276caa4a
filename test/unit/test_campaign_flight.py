"""A campaign flight that cannot plan, raises or runs out of time is a failed row with its reason; the table
round-trips through Parquet and CSV; the summary's interval is Wilson's."""
import math
import os

import pyarrow.csv as pa_csv
import pytest

from quad_control import PACKAGE_DIR
from quad_control.campaign.flight import RESULT_COLUMNS, run_flight
from quad_control.campaign.spec import parse_spec, sample
from quad_control.campaign.summary import summary_markdown, wilson_interval, worst
from quad_control.campaign.table import SCHEMA, read_rows, same_outcome, write_table

HOP = os.path.join(PACKAGE_DIR, 'test', 'integration', 'hop.yaml')


def mission(tmp_path, text, name='mission.yaml'):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def params(path, **spec):
    return sample(parse_spec({'flights': 1, 'seed': 3, 'mission': path, **spec}), 0)


def test_an_impossible_goal_is_a_failed_row(tmp_path):
    # The goal (NED x 7.4 -> ENU y 7.4) lies inside the arena's north wall.
    path = mission(tmp_path, 'x0: -9.0\ny0: 0.0\nz0: 0.0\nx1: -9.0\ny1: 0.0\nz1: -1.0\nx2: 7.4\ny2: 0.0\nz2: -1.0\n')
    row = run_flight(params(path), str(tmp_path))
    assert set(row) == set(SCHEMA.names)
    assert row['plan_status'] == 'bad request' and not row['completed'] and row['error'] == ''
    assert row['reasons'].startswith('plan: bad request: ')
    assert math.isnan(row['max_error']) and row['collisions'] == -1
    assert row['replay'].startswith('roslaunch quad_control main.launch world_name:=arena ')


def test_a_flight_that_raises_is_a_row_naming_the_exception(tmp_path):
    # A world without a ground: nothing under the spawn point, fly_mission refuses it (as the simulator node).
    world = tmp_path / 'floating.world'
    world.write_text('<?xml version="1.0"?><sdf version="1.6"><world name="w"><model name="box"><static>true'
                     '</static><pose>3 3 0.5 0 0 0</pose><link name="l"><collision name="c"><geometry><box>'
                     '<size>1 1 1</size></box></geometry></collision></link></model></world></sdf>')
    row = run_flight(params(HOP, world=str(world)), str(tmp_path))
    assert not row['completed'] and row['error'].startswith('ValueError: world ')
    assert 'nothing under the spawn point' in row['reasons'] and row['wall_s'] >= 0


def test_a_flight_over_its_time_limit_is_a_row(tmp_path):
    row = run_flight(params(HOP, time_limit=1e-3), str(tmp_path))
    assert not row['completed'] and row['error'].startswith('FlightTimeout: time_limit: ')
    assert row['reasons'].startswith('time_limit: wall-time limit exceeded at t = 1.0 s')


def test_wilson_interval():
    # Reference values: Wilson score interval, z = 1.96 (e.g. 5/10 -> 0.2366, 0.7634; 0/10 -> 0, 0.2775).
    assert wilson_interval(5, 10) == pytest.approx((0.236593, 0.763407), abs=1e-6)
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.277533), abs=1e-6)
    assert wilson_interval(10, 10) == pytest.approx((0.722467, 1.0), abs=1e-6)


def fake_row(flight, completed, error_cm):
    row = {**dict.fromkeys(SCHEMA.names, ''), **RESULT_COLUMNS}
    row.update(flight=flight, seed=flight, layout_index=-1, model_scale=1.0, wind_speed=1.0,
               wind_direction_deg=0.0, wind_x=1.0, wind_y=0.0, wind_z=0.0, motor_time_constant_scale=1.0,
               world='arena', controller='PController', completed=completed, max_error=error_cm / 50,
               max_error_after_takeoff=error_cm / 100, reasons='' if completed else 'collision: pillar_1 at t = 3 s',
               replay=f'roslaunch quad_control main.launch world_name:=arena # {flight}', collisions=0)
    return row


def test_the_table_round_trips_and_the_summary_names_the_worst(tmp_path):
    rows = [fake_row(k, k != 2, 1.0 + k) for k in range(5)]
    parquet, csv = write_table(rows[::-1], str(tmp_path))
    back = read_rows(str(tmp_path))
    assert [r['flight'] for r in back] == list(range(5))  # sorted by flight
    assert same_outcome(rows, back) == [] and list(back[0]) == SCHEMA.names
    changed = [dict(r) for r in rows]
    changed[1]['landing_error'] = 0.5
    assert same_outcome(rows, changed) == ['flight 1: landing_error nan != 0.5']
    table = pa_csv.read_csv(csv)
    assert 'path_enu' not in table.column_names and table.num_rows == 5
    assert [r['flight'] for r in worst(rows, 2)] == [2, 4]
    text = summary_markdown(rows)
    assert '| all | 5 | 4 | 80.0% | 37.6-96.4% |' in text
    assert '- collision: 1' in text and '# 2' in text.split('worst flights')[1]


def test_the_summary_breaks_the_flights_down_by_wind_speed_and_model_scale():
    rows = []
    for k, (wind, scale, completed) in enumerate([(0.2, 0.7, True), (0.7, 0.7, True), (0.9, 1.0, False),
                                                  (2.6, 1.0, False)]):
        row = fake_row(k, completed, 2.0 + k)
        row.update(wind_speed=wind, model_scale=scale, landing_error_horizontal=0.01 * (k + 1),
                   touchdown_speed=0.1)
        rows.append(row)
    text = summary_markdown(rows)
    wind = text.split('By wind speed')[1].split('By model scale')[0]
    # max_error is error_cm / 50 [m]: 4, 6, 8, 10 cm; 0.5 N bins, the empty ones left out
    assert '| 0-0.5 | 1 | 1 | 100.0% | 20.7-100.0% | 4 / 4 | 1 / 1 | 0.1 / 0.1 |' in wind
    assert '| 0.5-1 | 2 | 1 | 50.0% | 9.5-90.5% | 7 / 7.8 | 2.5 / 2.9 | 0.1 / 0.1 |' in wind
    assert '| 2.5-3 | 1 | 0 | 0.0% | 0.0-79.3% | 10 / 10 | 4 / 4 | 0.1 / 0.1 |' in wind
    assert '1-1.5' not in wind and '1.5-2' not in wind
    scale = text.split('By model scale')[1].split('Errors over')[0]
    # 0.7 / 0.1 is 6.999... in floating point: 0.7 is still in 0.7-0.8
    assert '| 0.7-0.8 | 2 | 2 |' in scale and '| 1-1.1 | 2 | 0 |' in scale and '0.6-0.7' not in scale
    for row in rows:
        row['model_scale'] = 1.0  # a condition the spec holds constant gets no table
    assert 'By model scale' not in summary_markdown(rows) and 'By wind speed' in summary_markdown(rows)
    # By what the feet allow: 0.2, 0.7, 0.9 N from any side, 2.6 N from some sides only
    feet = summary_markdown(rows, ground_winds=(1.77, 5.6)).split('By what the landing feet allow')[1]
    assert '| at most 1.77 N: on its feet from any side | 3 | 2 | 66.7% |' in feet
    assert '| 1.77-5.60 N: from some sides only | 1 | 0 | 0.0% |' in feet and 'above 5.60' not in feet
    assert 'By what the landing feet' not in summary_markdown(rows, ground_winds=(3.0, 5.6))
    assert 'By what the landing feet' not in summary_markdown(rows)
