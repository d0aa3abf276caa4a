"""Forces in 3D: the repulsion of Eq. (2.2) from the 3D fields (direction and magnitude against the analytic
box), the floor and ceiling planes, and the integration loop against the plain lookup and kinematics step."""
import math

import numpy as np
import pytest

from quad_control.planning.kinematics import COLUMNS, Budget, Samples, at_rest, step
from quad_control.planning.outcome import Segment
from quad_control.planning.potentials import repulsive_magnitude
from quad_control.planning3d.config import Planner3DConfig
from quad_control.planning3d.distance import DistanceFields3D
from quad_control.planning.integrator import run_potentials
from quad_control.planning3d.lookup import FieldLookup3D, Planes, plane_force
from quad_control.planning3d.octree import OctreeVoxels
from quad_control.planning3d.voxels import voxel_map

RES = 0.1


def box_world():
    occ = np.zeros((60, 40, 40), dtype=bool)  # north 6 m, east 4 m, up 4 m
    occ[25:35, 15:25, 0:10] = True  # a box north [2.5, 3.5], east [1.5, 2.5], 1 m high
    enu = np.ascontiguousarray(occ.transpose(1, 0, 2))
    return voxel_map(OctreeVoxels(enu, np.ones_like(enu), RES, np.zeros(3)))


@pytest.fixture(scope='module')
def lookup():
    return FieldLookup3D(DistanceFields3D(box_world(), 1.0, 1.0), kr=1.0, gamma=2.0)


@pytest.mark.parametrize('point, direction', [
    ((3.0, 2.0, -1.5), (0.0, 0.0, -1.0)),   # 0.5 m above the top: pushed up (NED -z)
    ((2.0, 2.0, -0.5), (-1.0, 0.0, 0.0)),   # 0.5 m south of the south face: pushed south
    ((3.0, 3.0, -0.5), (0.0, 1.0, 0.0)),    # 0.5 m east of the east face: pushed east
])
def test_repulsion_points_away_with_the_magnitude_of_eq_2_2(lookup, point, direction):
    fn, fe, fd, level = lookup.repulsion(*point)
    force = np.array([fn, fe, fd])
    expected = repulsive_magnitude(0.5, 1.0, 1.0, 2.0)  # kr / eta^2 (1/eta - 1/eta0) = 4
    assert np.linalg.norm(force) == pytest.approx(expected, rel=0.03)
    assert np.dot(force, direction) / np.linalg.norm(force) > 0.999
    assert level == 0


def test_repulsion_over_an_edge_points_diagonally(lookup):
    # 0.3 m above and 0.3 m south of the box's upper south edge (north 2.5, up 1.0): away from the edge.
    fn, fe, fd, _ = lookup.repulsion(2.2, 2.0, -1.3)
    unit = np.array([fn, fe, fd]) / math.hypot(fn, fe, fd)
    assert np.allclose(unit, [-math.sqrt(0.5), 0.0, -math.sqrt(0.5)], atol=0.03)
    eta = math.hypot(0.3, 0.3)
    assert math.hypot(fn, fe, fd) == pytest.approx(float(repulsive_magnitude(eta, 1.0, 1.0, 2.0)), rel=0.05)


def test_no_repulsion_beyond_the_range(lookup):
    fn, fe, fd, level = lookup.repulsion(0.3, 2.0, -0.5)  # 2.2 m south of the box: beyond twice the range
    assert (fn, fe, fd) == (0.0, 0.0, 0.0)
    assert level == 2


def test_floor_and_ceiling_planes():
    planes = Planes(floor=0.0, floor_eta0=0.5, ceiling=4.0, ceiling_eta0=0.5)
    assert plane_force(0.25, planes, 1.0, 2.0) == pytest.approx(float(repulsive_magnitude(0.25, 0.5, 1.0, 2.0)))
    assert plane_force(3.75, planes, 1.0, 2.0) == pytest.approx(-float(repulsive_magnitude(0.25, 0.5, 1.0, 2.0)))
    assert plane_force(2.0, planes, 1.0, 2.0) == 0.0
    cfg = Planner3DConfig(etaFloor=0.3, etaCeiling=0.3, maxAltitude=4.0)
    landing = Planes.for_goal(cfg, -0.05)  # a goal 5 cm above the ground: the floor's range is cut to 5 cm
    assert landing.floor_eta0 == pytest.approx(0.05)
    assert plane_force(0.05, landing, 1.0, 2.0) == 0.0  # so the goal is an equilibrium
    assert Planes.for_goal(cfg, -1.5).floor_eta0 == pytest.approx(0.3)


def test_loop_takes_the_steps_of_the_lookup_and_kinematics(lookup):
    cfg = Planner3DConfig(ka=1.0, kr=1.0, etaObst=1.0, etaWall=1.0, maxVel_p=0.3, sampleTimeMin=0.002,
                          sampleTimeMax=0.01, etaFloor=0.0, etaCeiling=0.0)
    state = at_rest(1.0, 2.0, -1.8, 0.0)
    goal = (5.0, 2.1, -1.5, 0.3)
    samples = Samples()
    planes = Planes.for_goal(cfg, goal[2])
    budget = Budget(400, 10.0)
    run_potentials(state, goal, cfg, lookup, samples, budget, planes)
    got = np.frombuffer(samples.values, dtype=float).reshape(-1, len(COLUMNS))
    assert len(got) >= 300
    # Reference: the same step from the plain pieces (no braking bound is active this far from the box).
    ref = state
    for row in got[:300]:
        fn, fe, fd, _ = lookup.repulsion(*ref[:3])
        e = np.subtract(goal[:3], ref[:3])
        attraction = cfg.ka * e / max(np.linalg.norm(e), 1.0)
        force = attraction + [fn, fe, fd]
        force *= min(1.0, cfg.maxVel_p / np.linalg.norm(force))
        wz = cfg.ka * (goal[3] - ref[3])
        ref = step(ref, force, min(wz, cfg.maxVel_o) if cfg.maxVel_o else wz, row[0], cfg)
        assert np.allclose(row[1:], ref, atol=1e-9)


def test_loop_reaches_a_goal_beyond_the_box_or_stalls_in_front_of_it(lookup):
    cfg = Planner3DConfig(kr=1.0, etaObst=1.0, etaWall=1.0, maxVel_p=0.3, etaFloor=0.0, etaCeiling=0.0)
    samples = Samples()
    budget = Budget(10 ** 6, 30.0)
    # Straight at the box at half its height: the repulsion opposes the attraction, a local minimum.
    state, outcome = run_potentials(at_rest(0.5, 2.0, -0.5, 0.0), (5.0, 2.0, -0.5, 0.0), cfg, lookup, samples,
                                    budget, Planes.for_goal(cfg, -0.5))
    assert outcome is Segment.STUCK
    assert 1.2 < state[0] < 2.5  # stalled south of the box, inside its range
    # Above the box, the same line is free: reached.
    state, outcome = run_potentials(at_rest(0.5, 2.0, -2.6, 0.0), (5.0, 2.0, -2.6, 0.0), cfg, lookup, Samples(),
                                    Budget(10 ** 6, 30.0), Planes.for_goal(cfg, -2.6))
    assert outcome is Segment.REACHED
    assert math.dist(state[:3], (5.0, 2.0, -2.6)) <= cfg.p_eps
