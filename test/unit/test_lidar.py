"""The LIDAR model (quad_control.sim.lidar) against analytic ranges in PyBullet, noise off."""
import os
import signal

import numpy as np
import pybullet
import pytest

from quad_control.sim.lidar import (LidarSpec, SlicedLidar, beam_directions, cast_ranges, cast_revolution, measure,
                                   pybullet_caster)
from quad_control.sim.lidar_worker import LidarWorker


@pytest.fixture
def client():
    cid = pybullet.connect(pybullet.DIRECT)
    yield cid
    pybullet.disconnect(cid)


def _box(cid, half, position):
    shape = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half, physicsClientId=cid)
    return pybullet.createMultiBody(0, shape, basePosition=position, physicsClientId=cid)


def _cylinder(cid, radius, height, position):
    shape = pybullet.createCollisionShape(pybullet.GEOM_CYLINDER, radius=radius, height=height, physicsClientId=cid)
    return pybullet.createMultiBody(0, shape, basePosition=position, physicsClientId=cid)


def test_directions_cover_the_field_of_view():
    spec = LidarSpec()
    d = beam_directions(spec)
    assert d.shape == (900 * 16, 3)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0, atol=1e-12)
    elevation = np.degrees(np.arcsin(d[:, 2]))
    assert elevation.min() == pytest.approx(-15.0) and elevation.max() == pytest.approx(15.0)
    assert np.degrees(np.arctan2(d[16, 1], d[16, 0])) == pytest.approx(0.4)


def test_wall_ranges_are_analytic(client):
    # A wall whose face is the plane x = 5 (ENU); a sensor at the origin sees it at 5 / (cos el cos az).
    _box(client, [0.5, 50, 50], [5.5, 0, 0])
    spec = LidarSpec(noise=0.0, horizontal_step=2.0)
    d = beam_directions(spec)
    ranges = cast_ranges(pybullet_caster(client), np.zeros(3), d, spec.min_range, spec.max_range)
    facing = d[:, 0] > 5.0 / spec.max_range
    expected = 5.0 / d[facing, 0]
    np.testing.assert_allclose(ranges[facing], expected, atol=2e-3)
    assert np.all(np.isinf(ranges[d[:, 0] <= 0]))


def test_cylinder_ranges_are_analytic(client):
    # A vertical cylinder of radius 0.5 at (4, 0): a horizontal beam at azimuth a meets it at
    # 4 cos a - sqrt(0.25 - 16 sin^2 a).
    _cylinder(client, 0.5, 10.0, [4.0, 0.0, 0.0])
    spec = LidarSpec(noise=0.0, beams=1, min_elevation=0.0, max_elevation=0.0, horizontal_step=0.4)
    d = beam_directions(spec)
    ranges = cast_ranges(pybullet_caster(client), np.zeros(3), d, spec.min_range, spec.max_range)
    az = np.arctan2(d[:, 1], d[:, 0])
    inside = np.abs(np.sin(az)) * 4.0 < 0.5 - 1e-3
    inside &= np.cos(az) > 0
    expected = 4.0 * np.cos(az[inside]) - np.sqrt(0.25 - 16.0 * np.sin(az[inside]) ** 2)
    assert inside.sum() == 35  # |az| < asin(1/8) = 7.18 deg: 17 steps of 0.4 deg on each side, and 0
    # PyBullet's cylinder is a polygonal hull: within 1 cm of the circle at this size.
    np.testing.assert_allclose(ranges[inside], expected, atol=0.01)
    assert np.all(np.isinf(ranges[~inside & (np.abs(az) > np.radians(7.5))]))


def test_own_body_is_seen_through(client):
    # A sensor 7 cm above a dynamic frame of 0.8 x 0.8 m: a beam 11 deg down meets the frame's top 0.36 m out,
    # unless the rays see the static bodies only (the default).
    shape = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[0.4, 0.4, 0.03], physicsClientId=client)
    pybullet.createMultiBody(1.0, shape, basePosition=[0, 0, 0], physicsClientId=client)
    _box(client, [0.5, 50, 50], [5.5, 0, 0])
    d = np.array([[1.0, 0.0, -0.2]]) / np.linalg.norm([1.0, 0.0, -0.2])
    origin = np.array([0.0, 0.0, 0.1])
    blocked = cast_ranges(pybullet_caster(client, mask=-1), origin, d, 0.1, 30.0)
    assert blocked[0] == pytest.approx(0.07 / 0.2 / d[0, 0], abs=2e-3)
    seen = cast_ranges(pybullet_caster(client), origin, d, 0.1, 30.0)
    assert seen[0] == pytest.approx(5.0 / d[0, 0], abs=2e-3)


def test_noise_and_dropout():
    spec = LidarSpec(noise=0.01, max_range=30.0)
    true = np.concatenate([np.full(20000, 10.0), [np.inf, 30.5, 0.05]])
    measured = measure(true, spec, np.random.default_rng(3))
    assert np.isnan(measured[-3:]).all()
    assert np.std(measured[:-3]) == pytest.approx(0.01, rel=0.05)
    assert abs(np.mean(measured[:-3]) - 10.0) < 3e-4
    np.testing.assert_array_equal(measure(true, spec, None)[:-3], true[:-3])


def test_sliced_scan_in_sensor_frame(client):
    # A wall at x = 5; a sensor 1 m up, rotated by 90 deg about z (sensor x = world y): the points of a full
    # revolution, in the sensor frame, lie on the plane y_sensor = -5 relative... i.e. world x = 5.
    _box(client, [0.5, 50, 50], [5.5, 0, 0])
    spec = LidarSpec(noise=0.0, horizontal_step=1.0)
    lidar = SlicedLidar(spec, 100, pybullet_caster(client), offset=(0.0, 0.0, 0.05))
    assert lidar.max_rays_per_step in (3 * 16, 4 * 16)
    rotation = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    scans = [lidar.step(np.array([0.0, 0.0, 1.0]), rotation) for _ in range(100)]
    assert all(s is None for s in scans[:-1])
    scan = scans[-1]
    np.testing.assert_allclose(scan.position, [0.0, 0.0, 1.05])
    world = scan.points @ scan.rotation.T + scan.position
    np.testing.assert_allclose(world[:, 0], 5.0, atol=2e-3)
    # Every beam with a forward component reaching the wall within range returns.
    d = beam_directions(spec) @ rotation.T
    assert len(scan.points) == int((d[:, 0] > 5.0 / 30.0).sum())
    assert scan.rays == 360 * 16


def _moving_poses(steps):
    """A UAV flying along x and yawing, one pose per step of a revolution."""
    t = np.arange(steps) * 1e-3
    positions = np.stack([-2.0 + 3.0 * t, 0.2 * t, 1.0 + 0.5 * t], axis=1)
    yaw, roll = 0.3 + 2.0 * t, 0.05 * np.sin(40 * t)
    rotations = np.array([[[np.cos(a), -np.sin(a) * np.cos(r), np.sin(a) * np.sin(r)],
                           [np.sin(a), np.cos(a) * np.cos(r), -np.cos(a) * np.sin(r)],
                           [0.0, np.sin(r), np.cos(r)]] for a, r in zip(yaw, roll, strict=True)])
    return positions, rotations


def test_a_revolution_cast_at_once_equals_the_sliced_cast_with_noise(client):
    # The LIDAR process casts a revolution in one batch from the poses the stepping thread recorded: the same
    # rays, the same returns and the same noise draws as casting a sector per step.
    _box(client, [0.5, 50, 50], [5.5, 0, 0])
    _cylinder(client, 0.4, 4.0, [0.0, 3.0, 1.0])
    spec = LidarSpec(horizontal_step=0.8, noise=0.01)
    positions, rotations = _moving_poses(100)
    sliced = SlicedLidar(spec, 100, pybullet_caster(client), rng=np.random.default_rng(7), offset=(0, 0, 0.05))
    scans = [sliced.step(p, r) for p, r in zip(positions, rotations, strict=True)]
    at_once = cast_revolution(spec, 100, pybullet_caster(client), positions, rotations,
                              rng=np.random.default_rng(7), offset=(0, 0, 0.05))
    assert len(at_once.points) > 1000
    np.testing.assert_array_equal(at_once.points, scans[-1].points)
    np.testing.assert_array_equal(at_once.position, scans[-1].position)
    assert at_once.rays == scans[-1].rays


def test_the_lidar_process_answers_every_revolution_in_order(tmp_path):
    world = tmp_path / 'wall.world'
    world.write_text("""<?xml version="1.0"?>
<sdf version="1.6"><world name="wall"><model name="wall"><static>true</static><pose>5.5 0 1 0 0 0</pose>
<link name="link"><collision name="c"><geometry><box><size>1 100 4</size></box></geometry></collision>
</link></model></world></sdf>
""")
    spec = LidarSpec(horizontal_step=1.0, noise=0.01)
    got, errors = [], []
    worker = LidarWorker(str(world), spec, 100, 3, (0.0, 0.0, 0.05), lambda i, scan, dt: got.append((i, scan)),
                         errors.append, max_pending=1)
    positions, rotations = _moving_poses(100)
    try:
        for index in range(3):
            assert worker.submit(index, positions, rotations)
    finally:
        worker.close()
    assert [i for i, _ in got] == [0, 1, 2] and not errors
    # The same as in this process with the same seed: the child's noise stream goes on from scan to scan.
    cid = pybullet.connect(pybullet.DIRECT)
    try:
        _box(cid, [0.5, 50, 2], [5.5, 0, 1])
        rng = np.random.default_rng(3)
        for _, scan in got:
            here = cast_revolution(spec, 100, pybullet_caster(cid), positions, rotations, rng, (0.0, 0.0, 0.05))
            np.testing.assert_allclose(scan.points, here.points, atol=1e-6)  # float32 on the wire
    finally:
        pybullet.disconnect(cid)


def test_a_lidar_process_that_dies_is_reported_once(tmp_path):
    world = tmp_path / 'empty.world'
    world.write_text('<?xml version="1.0"?><sdf version="1.6"><world name="e"></world></sdf>\n')
    errors = []
    worker = LidarWorker(str(world), LidarSpec(), 100, 0, (0.0, 0.0, 0.0), lambda *a: None, errors.append)
    worker._proc.kill()
    worker._reader.join(10.0)
    positions, rotations = _moving_poses(100)
    assert not worker.submit(0, positions, rotations)
    assert len(errors) == 1 and 'LIDAR process ended' in errors[0], errors
    worker.close()


def test_an_interrupt_of_the_process_group_leaves_the_lidar_process_to_its_parent(tmp_path):
    # roslaunch stops a node by SIGINT to its group: the child must outlive it until the parent closes it.
    world = tmp_path / 'empty.world'
    world.write_text('<?xml version="1.0"?><sdf version="1.6"><world name="e"></world></sdf>\n')
    got, errors = [], []
    worker = LidarWorker(str(world), LidarSpec(horizontal_step=5.0), 100, 0, (0.0, 0.0, 0.0),
                         lambda i, scan, dt: got.append(i), errors.append, max_pending=1)
    positions, rotations = _moving_poses(100)
    try:
        os.kill(worker.pid, signal.SIGINT)
        assert worker.submit(0, positions, rotations) and worker.submit(1, positions, rotations)
    finally:
        worker.close()
    assert got == [0, 1] and not errors, (got, errors)


def test_a_lidar_process_for_a_missing_world_does_not_start(tmp_path):
    with pytest.raises(RuntimeError, match='LIDAR process did not start'):
        LidarWorker(str(tmp_path / 'nowhere.world'), LidarSpec(), 100, 0, (0.0, 0.0, 0.0), lambda *a: None,
                    lambda text: None)
