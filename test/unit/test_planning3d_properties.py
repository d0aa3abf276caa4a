"""The 3D planner's contract on random voxel worlds: a collision-free trajectory reaching every waypoint within
the step, time and kinematic bounds (speed, acceleration, jerk, with consistent positions, velocities and
accelerations), or a named failure with no trajectory."""
import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from quad_control.planning.planner import PlanStatus
from quad_control.planning3d.config import Planner3DConfig
from quad_control.planning3d.octree import OctreeVoxels
from quad_control.planning3d.planner import APPlanner3D

RES = 0.1
SHAPE = (50, 40, 30)  # north 5 m, east 4 m, up 3 m
RADIUS = 0.27  # rotor tips [m]: the bound is RADIUS + clearanceMargin
CFG = Planner3DConfig(kr=1.0, etaObst=0.6, etaWall=0.6, maxVel_p=0.3, maxVel_o=0.5, sampleTimeMin=0.002,
                      sampleTimeMax=0.01, navFuncRadius=1.5, navEta=0.4, navVelocity=0.25, navSampleTime=0.01,
                      maxAltitude=2.8, maxSteps=300000, maxPlanTime=10.0, etaFloor=0.2, etaCeiling=0.2)


def random_world(seed):
    """Boxes of random size and place in a closed room (its walls one voxel thick)."""
    rng = np.random.default_rng(seed)
    occ = np.zeros(SHAPE, dtype=bool)
    occ[[0, -1], :, :] = occ[:, [0, -1], :] = True
    for _ in range(int(rng.integers(1, 5))):
        lo = rng.integers([3, 3, 0], [SHAPE[0] - 8, SHAPE[1] - 8, SHAPE[2] - 8])
        size = rng.integers([2, 2, 3], [12, 25, 25])
        occ[lo[0]:lo[0] + size[0], lo[1]:lo[1] + size[1], lo[2]:lo[2] + size[2]] = True
    enu = np.ascontiguousarray(occ.transpose(1, 0, 2))
    return OctreeVoxels(enu, np.ones_like(enu), RES, np.zeros(3)), rng


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10 ** 6))
def test_plan_is_collision_free_and_reaches_the_goal_or_fails_by_name(seed):
    voxels, rng = random_world(seed)
    planner = APPlanner3D(CFG, vehicle_radius=RADIUS)
    planner.set_voxels(voxels)
    start = rng.uniform([0.5, 0.5, 0.5], [1.2, 3.5, 2.3])
    goal = rng.uniform([3.8, 0.5, 0.5], [4.5, 3.5, 2.3])
    q = np.array([[start[0], start[1], -start[2], 0.0], [goal[0], goal[1], -goal[2], 1.0]])
    result = planner.plan(q, [0.5])
    assert result.plan_time <= CFG.maxPlanTime + 1.0
    assert result.steps <= CFG.maxSteps + 1024
    if not result.ok:
        assert result.status in set(PlanStatus) - {PlanStatus.REACHED, PlanStatus.ESCAPED}
        assert result.reason and len(result.trajectory) == 0
        return
    traj = result.trajectory
    assert np.allclose(traj.position[0], q[0, :3])
    assert math.dist(traj.position[-1], q[1, :3]) <= CFG.p_eps + 1e-9
    clearance = planner.fields3d.exact_clearance(traj.position)
    assert clearance.min() >= planner.clearance_bound - 1e-9
    speed = np.linalg.norm(traj.velocity, axis=1)
    assert speed.max() <= CFG.maxVel_p + 1e-9
    assert np.linalg.norm(traj.acceleration, axis=1).max() <= CFG.maxAcc + 1e-6
    assert np.abs(traj.acceleration[:, 2]).max() <= CFG.maxVerticalAcc + 1e-6
    height = -traj.position[:, 2]
    assert height.min() >= CFG.minAltitude - 1e-9 and height.max() <= CFG.maxAltitude + 1e-9
    # Jerk-limited (the 2D planner's inner loop): constant jerk between points, at most maxJerk (linear and
    # yaw), and positions, velocities and accelerations of that motion; at rest at both ends.
    dt = traj.dt[1:]
    a0, a1 = traj.acceleration[:-1], traj.acceleration[1:]
    assert np.linalg.norm(a1 - a0, axis=1).max() <= CFG.maxJerk * dt.max() * (1 + 1e-9)
    assert (np.linalg.norm(a1 - a0, axis=1) / dt).max() <= CFG.maxJerk * (1 + 1e-9)
    assert (np.abs(np.diff(traj.yaw_acceleration)) / dt).max() <= CFG.maxJerk * (1 + 1e-9)
    assert np.abs(np.diff(traj.velocity, axis=0) - 0.5 * dt[:, None] * (a0 + a1)).max() <= 1e-12
    assert np.abs(np.diff(traj.position, axis=0) - dt[:, None] * traj.velocity[:-1]
                  - dt[:, None] ** 2 * (2 * a0 + a1) / 6).max() <= 1e-12
    assert not np.any(traj.acceleration[0]) and not np.any(traj.velocity[-1]) and not np.any(traj.acceleration[-1])


def test_a_wall_across_the_room_is_flown_over():
    occ = np.zeros(SHAPE, dtype=bool)
    occ[[0, -1], :, :] = occ[:, [0, -1], :] = True
    occ[24:28, :, :12] = True  # 1.2 m high, wall to wall: the only way is over it
    enu = np.ascontiguousarray(occ.transpose(1, 0, 2))
    planner = APPlanner3D(CFG, vehicle_radius=RADIUS)
    planner.set_voxels(OctreeVoxels(enu, np.ones_like(enu), RES, np.zeros(3)))
    result = planner.plan([[1.0, 2.0, -1.0, 0.0], [4.0, 2.0, -1.0, 0.0]], [0.0])
    assert result.ok, result.reason
    over = (result.trajectory.position[:, 0] > 2.4) & (result.trajectory.position[:, 0] < 2.8)
    assert (-result.trajectory.position[over, 2]).min() >= 1.2 + planner.clearance_bound - 1e-9
    assert result.escapes and result.escapes[0].duration > 0


def test_a_goal_inside_a_closed_box_is_unreachable():
    occ = np.zeros(SHAPE, dtype=bool)
    occ[[0, -1], :, :] = occ[:, [0, -1], :] = True
    occ[25:45, 10:30, 5:25] = True
    occ[26:44, 11:29, 6:24] = False  # a hollow closed box, 1.8 x 1.8 x 1.8 m inside
    enu = np.ascontiguousarray(occ.transpose(1, 0, 2))
    planner = APPlanner3D(CFG, vehicle_radius=RADIUS)
    planner.set_voxels(OctreeVoxels(enu, np.ones_like(enu), RES, np.zeros(3)))
    result = planner.plan([[1.0, 2.0, -1.0, 0.0], [3.5, 2.0, -1.5, 0.0]], [0.0])
    assert result.status is PlanStatus.UNREACHABLE
    assert 'no free path connects them' in result.reason
