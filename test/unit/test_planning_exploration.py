"""The Explorer's mission pieces (quad_control.planning.exploration): waypoints, progress, replans, budget."""
import numpy as np
import pytest

from quad_control.config import ConfigError
from quad_control.planning.exploration import (ExplorerConfig, ReplanBudget, landing_in_place, mission_waypoints,
                                               passed, replan_request)


def test_waypoints_climb_fly_and_descend():
    config = ExplorerConfig(goal_x=6.0, goal_y=1.0, goal_z=-1.2, goal_yaw=0.5)
    wps = mission_waypoints(config, np.array([-9.0, 0.0, -0.03, 0.0]))
    np.testing.assert_allclose(wps, [[-9, 0, -1.2, 0.5], [6, 1, -1.2, 0.5], [6, 1, -0.05, 0.5]])


def test_waypoints_are_passed_in_order_within_the_tolerance():
    wps = mission_waypoints(ExplorerConfig(), np.array([-9.0, 0.0, 0.0, 0.0]))
    assert passed(wps, 0, np.array([-9.0, 0.0, -0.5]), 0.15) == 0
    assert passed(wps, 0, np.array([-9.0, 0.1, -0.95]), 0.15) == 1
    # The goal is not counted before the climb, even when the UAV stands on it.
    assert passed(wps, 0, np.array([6.0, 0.0, -1.0]), 0.15) == 0
    assert passed(wps, 1, np.array([6.0, 0.0, -1.0]), 0.15) == 2
    assert passed(wps, 2, np.array([6.0, 0.0, -0.1]), 0.15) == 3


def test_replan_starts_at_the_uav_and_keeps_what_remains():
    wps = mission_waypoints(ExplorerConfig(), np.array([-9.0, 0.0, 0.0, 0.0]))
    pose = np.array([-3.0, 1.0, -1.0, 0.2])
    poses, steady = replan_request(wps, 1, pose, 1.0)
    np.testing.assert_allclose(poses, [[-3, 1, -1, 0.2], [6, 0, -1, 0], [6, 0, -0.05, 0]])
    np.testing.assert_allclose(steady, [1.0, 1.0])
    poses, _ = replan_request(wps, 3, pose, 1.0)
    assert len(poses) == 2 and poses[-1, 2] == -0.05


def test_landing_in_place_descends_where_the_uav_is():
    poses, steady = landing_in_place(np.array([1.0, 2.0, -1.0, 0.3]), -0.05)
    np.testing.assert_allclose(poses, [[1, 2, -1, 0.3], [1, 2, -0.05, 0.3]])
    assert steady.tolist() == [0.0]


def test_budget_bounds_replans_and_refusals():
    budget = ReplanBudget(replans=2, retries=1)
    budget.replan()
    budget.replan()
    assert budget.exhausted() is None
    budget.refused()
    assert budget.exhausted() is None
    budget.refused()
    assert 'goal unreachable' in budget.exhausted()
    budget.accepted()
    assert budget.exhausted() is None
    budget.replan()
    assert 'replan budget exhausted (2 replans)' == budget.exhausted()


def test_config_refuses_a_goal_below_the_ground():
    with pytest.raises(ConfigError, match='goal_z'):
        ExplorerConfig(goal_z=0.5)
