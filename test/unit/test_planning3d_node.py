"""APPlanner3D refuses a bad start at once: a mistyped 3D parameter, a missing octomap and an inconsistent
altitude band each end the node with one FATAL line naming the fault, exit 1 (over a private ROS master)."""
import pytest
import test_config_nodes
import test_world_building_tools

ros_env = test_world_building_tools.ros_env  # the private rosmaster of the world-building tools' tests
pytestmark = test_config_nodes.pytestmark


@pytest.mark.parametrize('name, args, words', [
    ('planner3d_a', ('_navResolution3d:=0.2',), 'unknown parameter ~navResolution3d; did you mean ~navResolution3D?'),
    ('planner3d_b', ('_octomap_file:=/nonexistent/world.bt',), 'octomap /nonexistent/world.bt does not exist'),
    ('planner3d_c', ('_minAltitude:=5.0',), 'minAltitude (5.0 m) must be below maxAltitude (4.5 m)'),
])
def test_planner3d_refuses_a_bad_start(ros_env, name, args, words):
    status, output = test_config_nodes.start_node(ros_env, 'APPlanner3D', name, 'planner3d.yaml', None, *args)
    assert status == 1, output
    assert words in output and 'FATAL' in output and 'Traceback' not in output
