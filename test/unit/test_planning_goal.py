"""Goals during the flight (quad_control.planning.goal): frames, yaw, refusals, and the request they make."""
import math

import numpy as np
import pytest

from quad_control.planning.goal import GoalError, goal_ned, goal_request


def quaternion(yaw):
    return (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))


def test_an_enu_goal_is_converted_to_ned():
    # RViz's fixed frame is world (ENU): east 2, north -7, facing west (ENU yaw pi) = NED (-7, 2), yaw -pi/2.
    x, y, yaw = goal_ned('world', (2.0, -7.0), quaternion(math.pi))
    assert (x, y) == (-7.0, 2.0)
    assert yaw == pytest.approx(-0.5 * math.pi, abs=1e-12)
    # Facing north in ENU (pi/2) is NED yaw 0.
    assert goal_ned('/world', (0.0, 0.0), quaternion(0.5 * math.pi))[2] == pytest.approx(0.0, abs=1e-12)


def test_a_ned_goal_is_taken_as_it_is():
    x, y, yaw = goal_ned('worldNED', (3.0, -1.0), quaternion(2.5))
    assert (x, y) == (3.0, -1.0) and yaw == pytest.approx(2.5, abs=1e-12)


@pytest.mark.parametrize('frame, position, q, words', [
    ('map', (0.0, 0.0), quaternion(0.0), "frame 'map'"),
    ('world', (math.nan, 0.0), quaternion(0.0), 'non-finite'),
    ('world', (0.0, 0.0), (0.0, 0.0, 0.0, 0.0), 'zero quaternion'),
])
def test_bad_goals_are_refused_with_the_reason(frame, position, q, words):
    with pytest.raises(GoalError, match=words):
        goal_ned(frame, position, q)


def test_the_request_keeps_the_altitude_and_descends_to_land():
    current = np.array([-9.0, 0.0, -1.0, 0.3])
    waypoints, steady = goal_request(current, (-7.0, 2.0, -1.5), land_z=-0.05, steady_time=1.0)
    np.testing.assert_array_equal(waypoints, [[-9.0, 0.0, -1.0, 0.3], [-7.0, 2.0, -1.0, -1.5],
                                              [-7.0, 2.0, -0.05, -1.5]])
    np.testing.assert_array_equal(steady, [1.0, 1.0])
    # Without landing, or already below the landing height: no descent.
    assert goal_request(current, (-7.0, 2.0, 0.0))[0].shape == (2, 4)
    assert goal_request(np.array([0.0, 0.0, -0.02, 0.0]), (1.0, 1.0, 0.0), land_z=-0.05)[0].shape == (2, 4)
