"""RViz markers of quad_control.ros.markers: trail decimation, waypoint labels, the desired point in ENU, the
OctoMap voxels coloured by height; config/mission.rviz's displays and tools."""
import math
import os

import numpy as np
import pytest
import yaml
from visualization_msgs.msg import Marker

from quad_control import PACKAGE_DIR
from quad_control.mapping.projection import OctreeLeaves, octree_leaves, read_octree
from quad_control.ros import markers, topics


def test_trail_keeps_one_point_per_spacing_whatever_the_batches():
    # 10 m along x at 1 kHz and 1 m/s: 10 001 samples.
    t = np.linspace(0.0, 10.0, 10001)
    path = np.column_stack([t, np.zeros_like(t), -np.ones_like(t)])
    whole = markers.TrailDecimator(spacing=0.05)
    whole.extend(path)
    cut = markers.TrailDecimator(spacing=0.05)
    for chunk in np.array_split(path, 37):
        cut.extend(chunk)
    np.testing.assert_array_equal(whole.points(), cut.points())
    pts = whole.points()
    assert len(pts) == 201  # the first sample, one per 5 cm, and the newest (10.0 coincides with a multiple)
    gaps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assert gaps.max() <= 0.051 + 1e-9 and gaps.min() >= 0.049 - 1e-9  # within one 1 mm sample
    np.testing.assert_array_equal(pts[-1], path[-1])  # the trail reaches the vehicle


def test_trail_ends_at_the_newest_sample_and_skips_non_finite_ones():
    trail = markers.TrailDecimator(spacing=1.0)
    trail.extend([[0, 0, 0], [0.3, 0, 0], [np.nan, 0, 0]])
    np.testing.assert_array_equal(trail.points(), [[0, 0, 0], [0.3, 0, 0]])
    assert len(trail.kept_points()) == 1


def test_trail_beyond_its_bound_coarsens_and_keeps_the_whole_flight():
    trail = markers.TrailDecimator(spacing=0.01, max_points=100)
    x = np.linspace(0.0, 10.0, 20001)
    trail.extend(np.column_stack([x, 0 * x, 0 * x]))
    kept = trail.kept_points()
    assert len(kept) <= 100 and trail.spacing == pytest.approx(0.16)
    assert kept[0, 0] == 0.0 and kept[-1, 0] > 9.8
    trail.clear()
    assert trail.spacing == 0.01 and len(trail.points()) == 0


@pytest.mark.parametrize('bad', [0.0, -1.0, math.nan, math.inf])
def test_trail_refuses_a_bad_spacing(bad):
    with pytest.raises(ValueError, match='spacing'):
        markers.TrailDecimator(spacing=bad)


def test_trail_path_is_in_enu():
    path = markers.trail_path([[1.0, 2.0, -3.0]], None)
    p = path.poses[0].pose.position
    assert path.header.frame_id == 'world' and (p.x, p.y, p.z) == (2.0, 1.0, 3.0)


def test_waypoint_markers_place_label_and_replace_the_previous_request():
    # NED: take-off at (0, -9) ENU, 1 m up with a 2 s hover, then north-east; yaw 0 NED = north.
    wp = np.array([[-9.0, 0.0, 0.0, 0.0], [-9.0, 0.0, -1.0, 0.0], [-5.0, 3.0, -1.0, math.pi / 2]])
    array = markers.waypoint_markers(wp, [2.0], None)
    assert array.markers[0].action == Marker.DELETEALL
    by_ns = {}
    for m in array.markers[1:]:
        by_ns.setdefault(m.ns, []).append(m)
    assert sorted(by_ns) == ['waypoint_labels', 'waypoint_legs', 'waypoint_yaw', 'waypoints']
    spheres = by_ns['waypoints']
    assert [(s.pose.position.x, s.pose.position.y, s.pose.position.z) for s in spheres] == [
        (0.0, -9.0, 0.0), (0.0, -9.0, 1.0), (3.0, -5.0, 1.0)]
    labels = [m.text for m in by_ns['waypoint_labels']]
    assert labels == ['WP0 (0.0, -9.0, 0.0)', 'WP1 (0.0, -9.0, 1.0) hover 2 s', 'WP2 (3.0, -5.0, 1.0)']
    assert all(m.pose.position.z > s.pose.position.z for m, s in zip(by_ns['waypoint_labels'], spheres, strict=True))
    # NED yaw 0 (north) is ENU yaw pi/2; NED pi/2 (east) is ENU 0.
    yaws = [2 * math.atan2(m.pose.orientation.z, m.pose.orientation.w) for m in by_ns['waypoint_yaw']]
    np.testing.assert_allclose(yaws, [math.pi / 2, math.pi / 2, 0.0], atol=1e-12)
    assert len(by_ns['waypoint_legs'][0].points) == 3
    assert all(m.header.frame_id == 'world' for m in array.markers)


def test_desired_markers_in_enu_with_the_heading():
    array = markers.desired_markers([1.0, 2.0, -1.5], math.pi, None)
    sphere, arrow = array.markers
    assert (sphere.pose.position.x, sphere.pose.position.y, sphere.pose.position.z) == (2.0, 1.0, 1.5)
    # NED yaw pi (south) -> ENU -pi/2.
    assert 2 * math.atan2(arrow.pose.orientation.z, arrow.pose.orientation.w) == pytest.approx(-math.pi / 2)


def test_yaw_of_quaternion():
    half = 0.5 * 0.7
    assert markers.yaw_of_quaternion((0.0, 0.0, math.sin(half), math.cos(half))) == pytest.approx(0.7)


def test_height_colors_run_from_blue_to_red():
    rgba = markers.height_colors([0.0, 2.5, 5.0, -1.0, 9.0], 0.0, 5.0, alpha=0.5)
    np.testing.assert_allclose(rgba[0], [0, 0, 1, 0.5])
    np.testing.assert_allclose(rgba[1], [0, 1, 0, 0.5])  # hue 1/3: green half-way
    np.testing.assert_allclose(rgba[2], [1, 0, 0, 0.5])
    np.testing.assert_allclose(rgba[3], rgba[0])  # clipped to the ends
    np.testing.assert_allclose(rgba[4], rgba[2])
    assert ((rgba >= 0) & (rgba <= 1)).all()


def test_octomap_markers_one_cube_list_per_leaf_size():
    leaves = OctreeLeaves(centres=np.array([[0.05, 0.05, 0.05], [0.2, 0.2, 0.2], [1.05, 0.05, 0.05],
                                            [0.05, 0.05, 4.95]]),
                          sizes=np.array([0.1, 0.2, 0.1, 0.1]), occupied=np.array([True, True, False, True]),
                          resolution=0.1)
    array = markers.octomap_markers(leaves, None)
    by_id = {m.id: m for m in array.markers}
    assert sorted(by_id) == [1, 2] and all(m.type == Marker.CUBE_LIST for m in array.markers)
    assert by_id[1].scale.x == pytest.approx(0.1) and by_id[2].scale.x == pytest.approx(0.2)
    assert [(p.x, p.z) for p in by_id[1].points] == [(0.05, 0.05), (0.05, 4.95)]  # the free leaf is left out
    low, high = by_id[1].colors
    assert (low.b, low.r) == (1.0, 0.0) and (high.r, high.b) == (1.0, 0.0)


def test_the_arena_octomap_gives_every_occupied_leaf():
    leaves = octree_leaves(read_octree(os.path.join(PACKAGE_DIR, 'worlds', 'octo', 'arena.bt')))
    array = markers.octomap_markers(leaves, None)
    assert sum(len(m.points) for m in array.markers) == int(leaves.occupied.sum()) > 1000
    z = np.array([p.z for m in array.markers for p in m.points])
    assert 0.0 < z.min() < 0.2 and 4.8 < z.max() < 5.0  # the arena's walls, below the 5 m box top


def _rviz_config(name):
    with open(os.path.join(PACKAGE_DIR, 'config', name)) as stream:
        return yaml.safe_load(stream)


@pytest.mark.parametrize('name', ['mission.rviz', 'mission3d.rviz'])
def test_rviz_config_draws_the_mission_without_a_1khz_subscription(name):
    manager = _rviz_config(name)['Visualization Manager']
    displays = {d['Name']: d for d in manager['Displays']}
    robot = displays['UAV']
    assert robot['Class'] == 'rviz/RobotModel' and robot['Robot Description'] == 'robot_description'
    assert robot['TF Prefix'] == 'hummingbird'
    wanted = {'Trail': topics.VIZ_TRAIL, 'Waypoints': topics.VIZ_WAYPOINTS,
              'Desired point': topics.VIZ_DESIRED, 'OctoMap': topics.VIZ_OCTOMAP, 'Map': topics.MAP}
    for name, topic in wanted.items():
        key = 'Marker Topic' if displays[name]['Class'] == 'rviz/MarkerArray' else 'Topic'
        assert displays[name][key] == topic, name
    subscribed = {d.get('Topic') or d.get('Marker Topic') for d in manager['Displays']} - {None}
    # A display on a 1 kHz topic would wake RViz per step and slow the lockstep loop.
    assert not subscribed & {topics.ODOMETRY_NED, topics.ODOMETRY_ENU, topics.REFERENCE, topics.WRENCH_NED}
    goal = [t for t in manager['Tools'] if t['Class'] == 'rviz/SetGoal']
    assert goal and goal[0]['Topic'] == topics.NAV_GOAL
    assert manager['Global Options']['Fixed Frame'] == markers.FRAME


def test_rebuilt_tf_is_the_enu_flu_pose_of_the_ned_frd_odometry():
    import io

    from nav_msgs.msg import Odometry

    from quad_control import frames
    from quad_control.nodes.visualizer import _odometry_tf

    rotation_ned = frames.euler_to_rotation(0.1, -0.2, 2.5)  # body FRD -> world NED
    msg = Odometry()
    msg.header.stamp.secs, msg.header.stamp.nsecs = 12, 345000000
    msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z = 1.0, 2.0, -3.0
    o = msg.pose.pose.orientation
    o.x, o.y, o.z, o.w = frames.rotation_to_quaternion(rotation_ned)
    buff = io.BytesIO()
    msg.serialize(buff)
    stamp, position, quaternion = _odometry_tf(buff.getvalue())
    assert (stamp.secs, stamp.nsecs) == (12, 345000000) and position == (2.0, 1.0, 3.0)
    np.testing.assert_allclose(frames.quaternion_to_rotation(quaternion), frames.rotation_ned_to_enu(rotation_ned),
                               atol=1e-12)


@pytest.mark.parametrize('name, value', [('rate', 0.0), ('trail_spacing', -0.1), ('trail_max_points', 1),
                                         ('tf_period', 0.0), ('octomap_alpha', 1.5), ('octomap_wait', 0.0)])
def test_visualizer_config_refuses_out_of_bounds_values(name, value):
    from quad_control.nodes.visualizer import VisualizerConfig
    from quad_control.ros.params import ParameterError

    with pytest.raises(ParameterError, match=f'~{name}'):
        VisualizerConfig(**{name: value}).validate()
    assert VisualizerConfig().validate().octomap_source()[0].endswith('worlds/octo/arena.bt')


def test_visualizer_octree_is_the_one_the_map_server_builds(tmp_path):
    """A package world: its .bt, nothing to wait for; a world outside the package: the cache's .bt (map_server's
    folder for the same world bytes), to wait for; an explicit ~octomap wins."""
    from quad_control.mapping.world_map import world_files
    from quad_control.nodes.visualizer import VisualizerConfig

    assert VisualizerConfig(world='obstacles3d').octomap_source()[1] is False
    world = tmp_path / 'mine.world'
    world.write_text(open(os.path.join(PACKAGE_DIR, 'worlds', 'arena.world')).read())
    cache = str(tmp_path / 'cache')
    path, built = VisualizerConfig(world=str(world), cache_dir=cache).octomap_source()
    assert built and path == world_files(str(world), cache).octree and path.startswith(cache)
    assert VisualizerConfig(world=str(world), octomap='/x/y.bt').octomap_source() == ('/x/y.bt', False)
