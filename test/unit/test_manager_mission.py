"""The Manager's waypoints: a mission file replaces the waypoint parameters; both at once is refused."""
import os

import pytest

pytest.importorskip('rospy')
from quad_control.nodes.manager import mission_waypoints  # noqa: E402
from quad_control.ros.node import NodeError  # noqa: E402

THREE = os.path.join(os.path.dirname(__file__), '..', 'rostest', 'missions', 'three_waypoints.yaml')
PARAMS = {'x0': 0.0, 'y0': 0.0, 'z0': 0.0, 'x1': 1.0, 'y1': 0.0, 'z1': -1.0}


def test_the_file_is_read_alone():
    waypoints, steady, source = mission_waypoints({'mission_file': THREE, 'mapTimeout': 5.0})
    assert waypoints.shape == (3, 4) and source == THREE


def test_the_parameters_without_a_file():
    waypoints, _, source = mission_waypoints(dict(PARAMS))
    assert waypoints.shape == (2, 4) and source == 'the private parameters'


def test_a_file_and_waypoint_parameters_are_refused():
    with pytest.raises(NodeError, match='~mission_file .* is set and so are the waypoint parameters ~x0'):
        mission_waypoints({'mission_file': THREE, **PARAMS})


def test_a_missing_file_is_named():
    with pytest.raises(NodeError, match='absent.yaml: cannot read mission'):
        mission_waypoints({'mission_file': '/nowhere/absent.yaml'})
