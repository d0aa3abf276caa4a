"""The LIDAR model (quad_control.sim.lidar) against analytic ranges in PyBullet, noise off."""
import numpy as np
import pybullet
import pytest

from quad_control.sim.lidar import LidarSpec, SlicedLidar, beam_directions, cast_ranges, measure, pybullet_caster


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
