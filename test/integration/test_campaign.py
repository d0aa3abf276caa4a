"""Campaigns on Dask (quad_control.campaign): the smoke campaign on a LocalCluster (rows, summary and figures
written; the same seed gives the same table; an interrupted campaign resumes), a failing flight is a row, and
an in-process flight equals the same flight through main.launch on a private master."""
import os

import numpy as np
import pytest

from quad_control import PACKAGE_DIR
from quad_control.campaign.flight import fly_mission
from quad_control.campaign.plots import write_figures
from quad_control.campaign.ros_flight import fly_ros
from quad_control.campaign.runner import make_client, run_campaign
from quad_control.campaign.spec import load_spec, parse_spec, sample
from quad_control.campaign.summary import summary_markdown
from quad_control.campaign.table import SCHEMA, read_rows, same_outcome
from quad_control.ros.bag_log import read_bag

SMOKE = os.path.join(PACKAGE_DIR, 'config', 'campaigns', 'smoke.yaml')
HOP = os.path.join(PACKAGE_DIR, 'test', 'integration', 'hop.yaml')


@pytest.fixture(scope='module')
def client():
    c = make_client(workers=2)
    yield c
    cluster = c.cluster
    c.close()
    cluster.close()


@pytest.fixture(scope='module')
def smoke(client, tmp_path_factory):
    out = str(tmp_path_factory.mktemp('smoke'))
    return out, run_campaign(load_spec(SMOKE), out, client=client)


def test_smoke_campaign_writes_rows_summary_and_figures(smoke):
    out, rows = smoke
    assert [r['flight'] for r in rows] == list(range(8))
    assert read_rows(out) == rows
    with open(os.path.join(out, 'flights.csv')) as stream:
        header = stream.readline().strip().replace('"', '').split(',')
    assert header == [n for n in SCHEMA.names if n != 'path_enu']
    for row in rows:
        assert row['error'] == '', row['error']
        assert row['plan_status'] in ('reached', 'escaped'), row['plan_reason']
        assert row['replay'].startswith('roslaunch quad_control main.launch world_name:=')
        # The short mission flies 1 m up and 2 m sideways: measured 1.3-3.4 cm after the take-off.
        assert row['max_error_after_takeoff'] < 0.07, row
        assert 15.0 < row['sim_duration'] < 30.0
    assert {r['world'] for r in rows} == {'arena', 'random'}
    assert sum(r['completed'] for r in rows) >= 3  # measured 5 of 8 (PController over-scaled in the wind fails)
    text = summary_markdown(rows)
    assert '| all | 8 |' in text and 'Wilson 95%' in text and 'roslaunch quad_control main.launch' in text
    for path in write_figures(rows, out):
        assert os.path.getsize(path) > 10_000, path


def test_same_seed_gives_the_same_table_and_a_campaign_resumes(smoke, client, tmp_path):
    out, rows = smoke
    again = str(tmp_path)
    first = run_campaign(load_spec(SMOKE), again, flights=2, client=client)
    assert same_outcome(rows[:2], first, folders=(out, again)) == []
    seen = []
    resumed = run_campaign(load_spec(SMOKE), again, flights=3, client=client, progress=seen.append)
    assert [p.flight for p in seen] == [2]  # only the missing flight flew
    assert same_outcome(rows[:3], resumed, folders=(out, again)) == []


def test_an_impossible_goal_is_a_failed_row_not_a_crash(client, tmp_path):
    mission = tmp_path / 'into_the_wall.yaml'
    # The goal (NED x 7.4, ENU y 7.4) lies inside the north wall.
    mission.write_text('x0: -9.0\ny0: 0.0\nz0: 0.0\nx1: -9.0\ny1: 0.0\nz1: -1.0\nx2: 7.4\ny2: 0.0\nz2: -1.0\n')
    spec = parse_spec({'flights': 2, 'seed': 4, 'mission': str(mission)})
    rows = run_campaign(spec, str(tmp_path / 'out'), client=client)
    assert len(rows) == 2
    for row in rows:
        assert not row['completed'] and row['error'] == ''
        assert row['plan_status'] == 'bad request' and row['reasons'].startswith('plan: bad request')


def test_the_in_process_flight_equals_the_ros_flight(tmp_path):
    """The hop mission with a wind, a model error and a spawn pose of its own, in-process and through main.launch
    (given the mission file the preflight wrote): the same states to 1e-6 m once aligned on the plan's arrival
    (the graph's flight starts when the plan comes)."""
    spec = parse_spec({'flights': 1, 'seed': 0, 'mission': HOP, 'model_scale': 1.1,
                       'wind': {'speed': 0.8, 'direction_deg': 120.0}, 'spawn': {'x': 0.4, 'yaw_deg': 75.0}})
    params = sample(spec, 0)
    flown = fly_mission(params, str(tmp_path))
    assert flown.preflight.columns()['spawn_x'] == 0.4 and flown.preflight.mission.endswith('flight-00000.yaml')
    result, _, _, bag, run, mission, _ = fly_ros(params, str(tmp_path))
    assert mission == flown.preflight.mission
    assert result is not None and result['completed'], run.log_text()[-3000:]
    log, _ = read_bag(bag)
    # The bag holds the t = 0 state twice (republished while the controller connects; the recorder stores
    # it at 1 ns): one sample per stamp, from the step at which the plan started (its first desired point).
    stamps, first = np.unique(log.odom_t, return_index=True)
    start = int(np.searchsorted(stamps, log.desired_t[0] - 1e-6))
    tracked = ~np.isnan(flown.log.desired_yaw)
    mine = flown.log.position[tracked]
    theirs = log.odom_position[first][start:start + len(mine)]
    assert len(theirs) == len(mine) > 10_000
    gap = np.abs(theirs - mine).max()
    print(f'in-process vs ROS: max difference {gap:.3g} m')
    # Both fly from the mission's spawn pose (main.launch's spawn:=mission): measured 0 m. They differed by 2.35 mm
    # while the in-process flight took config/simulator.yaml's spawn_yaw, pi/2 rounded to 1.5707963.
    assert gap <= 1e-6, f'max difference {gap:.3g} m'
    for key in ('max_position_error', 'max_position_error_tracking', 'landing_error'):
        assert abs(result[key] - flown.evaluation.as_dict()[key]) <= 1e-6, key
