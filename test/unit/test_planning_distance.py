"""Distance fields: exact distance to the obstacle's squares and its gradient, for a box and a disc."""
import numpy as np
import pytest

from quad_control.mapping.analyzer import MapAnalyzer
from quad_control.mapping.occupancy import OccupancyMap
from quad_control.planning import potentials
from quad_control.planning.config import PlannerConfig
from quad_control.planning.distance import DistanceFields, exact_clearance
from quad_control.planning.field_lookup import FieldLookup
from quad_control.planning.integrator import run_potentials
from quad_control.planning.kinematics import Budget, Samples, step

RES = 0.1
ORIGIN = (-5.0, -5.0, 0.0)  # ENU; 101 x 101 cells
BOX_ENU = (-1.0, 1.0, 0.5, 1.5)   # x0, x1, y0, y1: the box's cells exactly cover it
DISC_ENU, RADIUS = np.array([0.0, -2.0]), 0.5


def make_map():
    data = np.zeros((101, 101), dtype=np.int8)
    centres_x = ORIGIN[0] + (np.arange(101) + 0.5) * RES
    centres_y = ORIGIN[1] + (np.arange(101) + 0.5) * RES
    cx, cy = np.meshgrid(centres_x, centres_y)
    data[(cx > BOX_ENU[0]) & (cx < BOX_ENU[1]) & (cy > BOX_ENU[2]) & (cy < BOX_ENU[3])] = 100
    data[np.hypot(cx - DISC_ENU[0], cy - DISC_ENU[1]) < RADIUS] = 100
    return OccupancyMap(data, RES, ORIGIN)


@pytest.fixture(scope='module')
def fields():
    analysis = MapAnalyzer().analyze(make_map())
    assert len(analysis.obstacles) == 2  # the box is met first (higher y): it is the "wall"
    return analysis, DistanceFields(analysis, eta_wall=1.5, eta_obst=1.5)


def box_distance_ned(points):
    """Analytic distance and unit gradient to the box, NED (north = ENU y, east = ENU x)."""
    lo = np.array([BOX_ENU[2], BOX_ENU[0]])
    hi = np.array([BOX_ENU[3], BOX_ENU[1]])
    offset = points - np.clip(points, lo, hi)
    dist = np.linalg.norm(offset, axis=1)
    return dist, offset / np.maximum(dist, 1e-12)[:, None]


def random_points(rng, n, centre_ned, lo, hi):
    angle = rng.uniform(0, 2 * np.pi, n)
    radius = rng.uniform(lo, hi, n)
    return centre_ned + np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=1)


def test_box_distance_exact_at_cell_centres(fields):
    analysis, dist = fields
    north = ORIGIN[1] + (np.arange(101) + 0.5) * RES
    east = ORIGIN[0] + (np.arange(101) + 0.5) * RES
    n, e = np.meshgrid(north[50:75], east[30:70], indexing='ij')
    pts = np.stack([n.ravel(), e.ravel()], axis=1)
    eta, _ = dist.sample(pts)
    expected, _ = box_distance_ned(pts)
    assert np.max(np.abs(eta[:, 0] - expected)) < 1e-9


def test_box_distance_and_gradient_between_centres(fields):
    _, dist = fields
    rng = np.random.default_rng(1)
    pts = random_points(rng, 400, np.array([1.0, 0.0]), 1.1, 2.2)
    expected, grad = box_distance_ned(pts)
    pts, expected, grad = pts[expected > 0.3], expected[expected > 0.3], grad[expected > 0.3]
    eta, gradient = dist.sample(pts)
    assert np.max(np.abs(eta[:, 0] - expected)) < 0.01
    unit = gradient[:, 0] / np.linalg.norm(gradient[:, 0], axis=1, keepdims=True)
    assert np.max(np.linalg.norm(unit - grad, axis=1)) < 0.15
    # Along the box's long side the gradient is exactly the face normal.
    eta, gradient = dist.sample(np.array([[2.0, 0.05], [0.0, 0.3]]))
    assert eta[:, 0] == pytest.approx([0.5, 0.5], abs=1e-9)
    assert gradient[0, 0] == pytest.approx([1.0, 0.0], abs=1e-9)
    assert gradient[1, 0] == pytest.approx([-1.0, 0.0], abs=1e-9)


def test_disc_distance_and_gradient(fields):
    analysis, dist = fields
    centre_ned = DISC_ENU[::-1]
    rng = np.random.default_rng(2)
    pts = random_points(rng, 300, centre_ned, RADIUS + 0.3, RADIUS + 1.4)
    radial = pts - centre_ned
    expected = np.linalg.norm(radial, axis=1) - RADIUS
    eta, gradient = dist.sample(pts)
    # The disc is rasterised into 0.1 m squares: its boundary is within half a cell of the circle.
    assert np.max(np.abs(eta[:, 1] - expected)) < 0.5 * RES * np.sqrt(2)
    unit = gradient[:, 1] / np.linalg.norm(gradient[:, 1], axis=1, keepdims=True)
    # Against the exact distance to the rasterised disc (its faces are flat), by central differences.
    h = 1e-4
    def exact(p):
        return exact_clearance(p, analysis)[:, 1]

    numeric = np.stack([exact(pts + [h, 0]) - exact(pts - [h, 0]), exact(pts + [0, h]) - exact(pts - [0, h])],
                       axis=1) / (2 * h)
    cosine = np.sum(unit * numeric, axis=1)
    assert np.median(cosine) > np.cos(0.02)
    # Near a staircase corner of the raster the exact gradient turns by about cell / distance within one cell,
    # which bilinear interpolation smooths: at 0.3 m from the disc that is 1/3 rad at most.
    assert np.min(cosine) > np.cos(0.4)
    # Far from it the disc looks round: the gradient is radial.
    far = expected > 1.0
    cosine = np.sum(unit[far] * radial[far] / np.linalg.norm(radial[far], axis=1, keepdims=True), axis=1)
    assert np.min(cosine) > np.cos(0.2)  # the raster's flat faces still tilt it a little


def test_exact_clearance_matches_the_box(fields):
    analysis, _ = fields
    rng = np.random.default_rng(3)
    pts = random_points(rng, 200, np.array([1.0, 0.0]), 1.05, 3.0)
    expected, _ = box_distance_ned(pts)
    assert exact_clearance(pts, analysis)[:, 0] == pytest.approx(expected, abs=1e-9)


def test_fields_outside_the_window_have_no_influence(fields):
    _, dist = fields
    eta, gradient = dist.sample(np.array([[-4.5, 4.5]]))
    assert np.isinf(eta).all() and not gradient.any()


def test_lookup_forces_match_eq_2_2(fields):
    _, dist = fields
    cfg = PlannerConfig(kr=3.0, gamma=3.0)
    lookup = FieldLookup(dist, cfg.kr, cfg.gamma)
    rng = np.random.default_rng(4)
    pts = np.concatenate([random_points(rng, 100, np.array([1.0, 0.0]), 1.2, 2.5),
                          random_points(rng, 100, DISC_ENU[::-1], 0.9, 2.0)])
    eta, gradient = dist.sample(pts)
    unit = gradient / np.maximum(np.linalg.norm(gradient, axis=-1, keepdims=True), 1e-12)
    eta0 = np.array([f.eta0 for f in dist.fields])
    expected = potentials.repulsive_force(np.where(np.isfinite(eta), eta, 1e9), unit, eta0, cfg.kr,
                                          cfg.gamma).sum(axis=1)
    got = np.array([lookup.repulsion(p[0], p[1])[:2] for p in pts])
    assert got == pytest.approx(expected, rel=1e-9, abs=1e-12)
    assert np.any(np.linalg.norm(got, axis=1) > 0.1)  # the sample does exercise the repulsion


@pytest.mark.parametrize('state', [
    (0.4, 1.8, -1.0, 0.2, 0.1, -0.05, 0.0, 0.0, 0.3, -0.2, 0.1, 0.05),  # moving and accelerating
    (0.4, 1.8, -1.0, 0.2, 0.27, 0.1, 0.02, 0.0, 1.2, -0.4, 0.1, 0.0),  # near the speed cap, pushing outwards
    (0.4, 1.8, -1.0, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),  # at rest
])
def test_integration_loop_takes_the_documented_step(fields, state):
    _, dist = fields
    cfg = PlannerConfig(kr=3.0, etaObst=1.5, etaWall=1.5, maxVel_p=0.3, ka=1.0)
    lookup = FieldLookup(dist, cfg.kr, cfg.gamma)
    goal = (4.0, 1.8, -1.0, 0.0)
    samples = Samples()
    run_potentials(state, goal, cfg, lookup, samples, Budget(1, 10.0))  # stops after the first bound check
    cols = samples.as_arrays()
    names = ('x', 'y', 'z', 'yaw', 'vx', 'vy', 'vz', 'wz', 'ax', 'ay', 'az', 'aw')
    # The loop's first 300 steps are those of kinematics.step towards the capped total force (2.3).
    for k in range(300):
        rn, re, level = lookup.repulsion(state[0], state[1])
        force = potentials.total_force(np.array(goal[:3]) - state[:3], [rn, re], cfg.ka, cfg.maxVel_p)
        state = step(state, force, cfg.ka * (goal[3] - state[3]), cfg.sample_times[level], cfg)
        assert [cols[name][k] for name in names] == pytest.approx(state, rel=1e-9, abs=1e-12)
        assert cols['dt'][k] == cfg.sample_times[level]
