"""PlannerConfig (table 2.1 names and defaults) and the Manager's mission parameters."""
import math

import numpy as np
import pytest

from quad_control.planning.config import ConfigError, PlannerConfig
from quad_control.planning.mission import MissionError, waypoints_from_params

TABLE_2_1 = {
    'showPath': False, 'showPathPoints': False, 'eta': 1.0, 'etaObst': 1.0, 'etaWall': 1.0, 'gamma': 2.0,
    'goalDistAvg': 0.1, 'goalDistMin': 0.05, 'ka': 1.0, 'kr': 1.0, 'maxVel_o': 0.0, 'maxVel_p': 0.0,
    'maxVerticalAcc': 5.0, 'navErrTolerance': 0.005, 'navEta': 0.5, 'navFuncRadius': 3.0, 'navMaxDisp': 0.01,
    'navMaxFt': 0.1, 'navRatio': 1, 'navVelocity': 1.0, 'o_eps': 0.01, 'p_eps': 0.01, 'qDiffMin': 0.0,
    'qDiffMax': 0.0, 'rate': 100.0, 'sampleTime': 0.01, 'sampleTimeMin': 0.001, 'sampleTimeMax': 0.01,
}


def test_every_table_parameter_has_its_default():
    cfg = PlannerConfig()
    for name, value in TABLE_2_1.items():
        assert getattr(cfg, name) == value, name
    assert cfg.nav_sample_time == cfg.sampleTimeMin  # navSampleTime's default is sampleTimeMin
    assert cfg.maxAcc == 2.0
    assert cfg.sample_times == (0.001, 0.0055, 0.01)


def test_eta_sets_both_ranges_and_sample_time_makes_it_constant():
    cfg = PlannerConfig.from_dict({'eta': 1.5, 'sampleTime': 0.004})
    assert (cfg.etaObst, cfg.etaWall) == (1.5, 1.5)
    assert cfg.sample_times == (0.004, 0.004, 0.004)


@pytest.mark.parametrize('params, name', [
    ({'gamma': 2.5}, 'gamma'), ({'sampleTimeMin': 0.02}, 'sampleTimeMin'), ({'ka': 0.0}, 'ka'),
    ({'navRatio': 0}, 'navRatio'), ({'maxVel_p': -1.0}, 'maxVel_p'), ({'kr': math.nan}, 'kr'),
    ({'etaObts': 1.0}, 'unknown parameter etaObts; did you mean etaObst'),
])
def test_invalid_parameters_are_named(params, name):
    with pytest.raises(ConfigError, match=name):
        PlannerConfig.from_dict(params)


def test_mission_parameters_default_yaw_and_steady_time():
    params = {'x0': -9, 'y0': 0, 'z0': 0, 'yaw0': 0.5, 'x1': -9, 'y1': 0, 'z1': -1, 'x2': 6, 'y2': 0,
              'z2': -1, 'yaw2': 0.0, 'steadyTime1': 2.0}
    waypoints, steady = waypoints_from_params(params)
    assert waypoints.tolist() == [[-9, 0, 0, 0.5], [-9, 0, -1, 0.5], [6, 0, -1, 0.0]]
    assert steady.tolist() == [0.0, 2.0]


@pytest.mark.parametrize('params, match', [
    ({'x0': 0, 'y0': 0, 'z0': 0}, 'at least 2'),
    ({'x0': 0, 'y0': 0, 'z0': 0, 'x1': 1, 'z1': 0}, 'y1'),
    ({'x0': 0, 'y0': 0, 'z0': 0, 'x1': 1, 'y1': 0, 'z1': 'up'}, 'z1'),
    ({'x0': 0, 'y0': 0, 'z0': 0, 'x1': 1, 'y1': 0, 'z1': 0, 'x3': 1}, 'x3'),
    ({'x0': 0, 'y0': 0, 'z0': 0, 'x1': 1, 'y1': 0, 'z1': 0, 'steadyTime1': 1.0}, 'steadyTime1'),
])
def test_bad_mission_parameters_are_named(params, match):
    with pytest.raises(MissionError, match=match):
        waypoints_from_params(params)


def test_mission_file_is_the_report_mission():
    import os

    from quad_control.planning.mission import load_mission
    waypoints, _ = load_mission(os.path.join(os.path.dirname(__file__), '..', '..', 'config', 'mission.yaml'))
    expected = [[-9, 0, 0, 0], [-9, 0, -1, -np.pi / 2], [6, 0, -1, 0], [6, 0, -0.05, 0]]
    assert waypoints == pytest.approx(np.array(expected))
