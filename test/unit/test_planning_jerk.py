"""Jerk bound and consistency of every segment type: take-off, cruise and landing (potentials), escape path,
settling at a segment's end and hovering between segments, in 2D (APPlanner2D) and 3D (APPlanner3D and the 3D
escape path: the same inner loop). Each is checked against finite differences: the accelerations' differences
are the jerk (at most maxJerk, linear and yaw), and the velocities and positions are those of constant jerk
between samples."""
import numpy as np
import pytest

from quad_control.mapping.occupancy import OccupancyMap
from quad_control.planning.config import PlannerConfig
from quad_control.planning.follower import follow_path
from quad_control.planning.kinematics import COLUMNS, Budget, Samples, at_rest, settle
from quad_control.planning.outcome import Segment
from quad_control.planning.planner import APPlanner2D
from quad_control.planning3d.config import Planner3DConfig
from quad_control.planning3d.octree import OctreeVoxels
from quad_control.planning3d.planner import APPlanner3D

MISSION = dict(sampleTimeMin=0.002, sampleTimeMax=0.01, etaWall=1.2, etaObst=1.75, kr=3.0, maxVel_p=0.3,
               maxVel_o=0.5, navFuncRadius=3.0, navEta=0.5, navVelocity=0.25, navSampleTime=0.01, navRatio=2)


def assert_jerk_limited(rows, cfg, start=None):
    """``rows`` (N, 13) samples in kinematics.COLUMNS order (after ``start``, the state before the first)."""
    rows = np.asarray(rows)
    if start is not None:
        rows = np.vstack([np.concatenate([[0.0], start]), rows])
    col = {name: rows[:, k] for k, name in enumerate(COLUMNS)}
    dt = col['dt'][1:, None]
    p = np.stack([col['x'], col['y'], col['z']], axis=1)
    v = np.stack([col['vx'], col['vy'], col['vz']], axis=1)
    a = np.stack([col['ax'], col['ay'], col['az']], axis=1)
    jerk = np.linalg.norm(np.diff(a, axis=0), axis=1) / dt[:, 0]
    assert jerk.max() <= cfg.maxJerk * (1 + 1e-9)
    assert np.linalg.norm(a, axis=1).max() <= cfg.maxAcc * (1 + 1e-9)
    if cfg.maxVel_p > 0:
        assert np.linalg.norm(v, axis=1).max() <= cfg.maxVel_p * (1 + 1e-9)
    assert np.abs(np.diff(v, axis=0) - 0.5 * dt * (a[1:] + a[:-1])).max() <= 1e-12
    assert np.abs(np.diff(p, axis=0) - dt * v[:-1] - dt ** 2 * (2 * a[:-1] + a[1:]) / 6).max() <= 1e-12
    yaw_jerk = np.abs(np.diff(col['aw'])) / dt[:, 0]
    assert yaw_jerk.max() <= cfg.maxJerk * (1 + 1e-9)
    assert np.abs(np.diff(col['wz']) - 0.5 * dt[:, 0] * (col['aw'][1:] + col['aw'][:-1])).max() <= 1e-12
    return jerk.max(), yaw_jerk.max()


@pytest.fixture(scope='module')
def flight():
    """Take-off, cruise past a pillar (an escape), landing, on a 10 m x 10 m map; hover 0.5 s between."""
    centres = (np.arange(100) + 0.5) * 0.1
    cx, cy = np.meshgrid(centres, centres)
    data = np.where(np.hypot(cx - 5.0, cy - 5.0) < 0.3, 100, 0).astype(np.int8)
    cfg = PlannerConfig(**MISSION)
    planner = APPlanner2D(cfg, vehicle_radius=0.27)
    # NED: up 1 m at ENU (5, 2) turning to face north-west, across the pillar to ENU (5, 8), down to 5 cm.
    waypoints = np.array([[2.0, 5.0, 0.0, 0.0], [2.0, 5.0, -1.0, -0.8], [8.0, 5.0, -1.0, 0.0],
                          [8.0, 5.0, -0.05, 0.0]])
    result = planner.plan(waypoints, [0.5, 0.5, 0.5], OccupancyMap(data, 0.1, (0.0, 0.0, 0.0)))
    assert result.ok and result.escapes, result.reason
    return cfg, result


def rows_of(traj):
    return np.column_stack([traj.dt, traj.position, np.unwrap(traj.yaw), traj.velocity, traj.yaw_rate,
                            traj.acceleration, traj.yaw_acceleration])


def test_take_off_cruise_and_landing_are_jerk_limited(flight):
    cfg, result = flight
    rows = rows_of(result.trajectory)
    ends = [0] + result.segment_ends
    for k in range(3):
        segment = rows[ends[k]:ends[k + 1] + 1]
        jerk, yaw_jerk = assert_jerk_limited(segment, cfg)
        assert jerk >= 0.99 * cfg.maxJerk  # each segment starts from rest: the jerk bound is what shapes it
        assert segment[0, 9:].tolist() == [0.0] * 4 and segment[-1, 5:].tolist() == [0.0] * 8
    # The take-off turns the yaw by 0.8 rad while climbing: the yaw jerk bound binds too.
    assert assert_jerk_limited(rows[:ends[1] + 1], cfg)[1] >= 0.99 * cfg.maxJerk


def test_the_acceleration_never_steps_at_a_start(flight):
    cfg, result = flight
    traj = result.trajectory
    # The report's planner jumped to maxAcc in one sample at each start; here it grows by maxJerk dt at most.
    first = np.nonzero(np.linalg.norm(traj.acceleration, axis=1) > 0)[0][0]
    assert np.linalg.norm(traj.acceleration[first]) <= cfg.maxJerk * traj.dt[first] * (1 + 1e-9)
    assert np.linalg.norm(traj.acceleration, axis=1).max() > 1.0  # and yet it does accelerate


def test_hovering_joins_segments_at_rest(flight):
    cfg, result = flight
    traj = result.trajectory
    for end in result.segment_ends[:-1]:
        hover = slice(end, end + 51)  # 0.5 s at sampleTimeMax
        assert not np.any(traj.velocity[hover]) and not np.any(traj.acceleration[hover])
        assert np.all(traj.position[hover] == traj.position[end])
    assert_jerk_limited(rows_of(traj), cfg)  # the joins included


def test_escape_path_is_jerk_limited():
    cfg = PlannerConfig(**MISSION)
    samples = Samples()
    start = at_rest(0.0, 0.0, -1.0, 0.0)
    polyline = np.array([[0.0, 0.0], [1.0, 0.5], [2.0, 0.0], [2.5, 1.5]])  # three turns
    state, outcome = follow_path(start, polyline, (2.5, 1.5, -1.0, 0.5), True, cfg, samples, Budget(10**6, 10.0))
    assert outcome is Segment.DONE
    rows = np.frombuffer(samples.values).reshape(-1, len(COLUMNS))
    jerk, _ = assert_jerk_limited(rows, cfg, start)
    assert jerk >= 0.99 * cfg.maxJerk


@pytest.mark.parametrize('hold', [False, True])
def test_settling_brings_rates_and_accelerations_to_zero_within_the_bounds(hold):
    cfg = PlannerConfig(**MISSION)
    # Moving at 0.25 m/s, accelerating sideways and turning: what a potentials or escape segment may leave.
    start = (1.0, 2.0, -1.0, 0.3, 0.2, -0.15, 0.01, 0.4, -0.5, 0.8, 0.1, -0.6)
    samples = Samples()
    state, outcome = settle(start, 0.0, cfg, samples, Budget(10**6, 10.0), hold_position=hold)
    assert outcome is Segment.REACHED
    assert state[4:] == (0.0,) * 8
    rows = np.frombuffer(samples.values).reshape(-1, len(COLUMNS))
    assert_jerk_limited(rows, cfg, start)
    if hold:
        # The yaw error decays as exp(-ka t) from 0.3 rad to o_eps: ln(30) = 3.4 s (measured 3.9 s).
        assert abs(state[3]) <= cfg.o_eps and len(rows) * cfg.sampleTimeMin < 6.0
    else:
        # From 0.25 m/s and 0.95 m/s^2 at 10 m/s^3 the rates are braked within 0.6 s (measured 0.35 s).
        assert len(rows) * cfg.sampleTimeMin < 0.6


def test_3d_escape_path_is_jerk_limited():
    cfg = PlannerConfig(**MISSION)
    samples = Samples()
    start = at_rest(0.0, 0.0, -1.0, 0.0)
    # Up, across and down in 3D: the carrot leads along every axis (no height attraction).
    polyline = np.array([[0.0, 0.0, -1.0], [0.5, 0.0, -2.0], [1.5, 0.5, -2.0], [2.0, 0.5, -1.2]])
    state, outcome = follow_path(start, polyline, (2.0, 0.5, -1.2, 0.3), True, cfg, samples, Budget(10**6, 10.0))
    assert outcome is Segment.DONE
    assert np.linalg.norm(np.subtract(state[:3], polyline[-1])) <= cfg.navErrTolerance
    rows = np.frombuffer(samples.values).reshape(-1, len(COLUMNS))
    jerk, _ = assert_jerk_limited(rows, cfg, start)
    assert jerk >= 0.99 * cfg.maxJerk
    assert -rows[:, 3].min() >= 1.9  # it did climb to the polyline's 2 m leg


@pytest.fixture(scope='module')
def flight3d():
    """APPlanner3D: take-off, over a wall that spans the room (a 3D escape), landing; hover 0.5 s between."""
    shape = (50, 40, 30)  # north 5 m, east 4 m, up 3 m at 0.1 m
    occ = np.zeros(shape, dtype=bool)
    occ[[0, -1], :, :] = occ[:, [0, -1], :] = True
    occ[24:28, :, :12] = True  # 1.2 m high, wall to wall
    enu = np.ascontiguousarray(occ.transpose(1, 0, 2))
    cfg = Planner3DConfig(**{**MISSION, 'etaObst': 0.6, 'etaWall': 0.6, 'navFuncRadius': 1.5}, maxAltitude=2.8,
                          etaFloor=0.2, etaCeiling=0.2)
    planner = APPlanner3D(cfg, vehicle_radius=0.27)
    planner.set_voxels(OctreeVoxels(enu, np.ones_like(enu), 0.1, np.zeros(3)))
    waypoints = np.array([[1.0, 2.0, 0.0, 0.0], [1.0, 2.0, -1.0, 0.6], [4.0, 2.0, -1.0, 0.0],
                          [4.0, 2.0, -0.05, 0.0]])
    result = planner.plan(waypoints, [0.5, 0.5, 0.5])
    assert result.ok and result.escapes, result.reason
    return cfg, result


def test_3d_take_off_escape_and_landing_are_jerk_limited(flight3d):
    cfg, result = flight3d
    rows = rows_of(result.trajectory)
    ends = [0] + result.segment_ends
    for k in range(3):
        segment = rows[ends[k]:ends[k + 1] + 1]
        jerk, _ = assert_jerk_limited(segment, cfg)
        assert jerk >= 0.99 * cfg.maxJerk
        assert segment[0, 9:].tolist() == [0.0] * 4 and segment[-1, 5:].tolist() == [0.0] * 8
    assert_jerk_limited(rows, cfg)  # the hovering joins included
