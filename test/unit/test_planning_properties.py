"""Property-based: on random maps and requests the planner returns within its bounds, with either a trajectory
that reaches the goal, keeps the clearance bound (vehicle radius + margin) from every occupied cell and
respects the speed (3D norm), acceleration and jerk bounds with positions, velocities and accelerations that
agree (constant jerk between samples), or a named failure and no trajectory."""
import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from quad_control.mapping.occupancy import OccupancyMap
from quad_control.planning.config import PlannerConfig
from quad_control.planning.distance import exact_clearance
from quad_control.planning.planner import APPlanner2D, PlanStatus

SIZE, RES = 100, 0.1  # a 10 m x 10 m map, ENU origin (0, 0)
MISSION = dict(sampleTimeMin=0.002, sampleTimeMax=0.01, etaWall=1.2, etaObst=1.0, ka=1.0, kr=3.0, maxVel_p=0.5,
               maxVel_o=0.5, navFuncRadius=2.0, navEta=0.4, navVelocity=0.25, navSampleTime=0.01, navRatio=2,
               maxSteps=400000, maxPlanTime=20.0)


def random_map(rng, count):
    data = np.zeros((SIZE, SIZE), dtype=np.int8)
    centres = (np.arange(SIZE) + 0.5) * RES
    cx, cy = np.meshgrid(centres, centres)
    for _ in range(count):
        x, y = rng.uniform(1.0, 9.0, 2)
        if rng.random() < 0.5:
            r = rng.uniform(0.15, 0.8)
            data[np.hypot(cx - x, cy - y) < r] = 100
        else:
            hx, hy = rng.uniform(0.1, 1.5, 2)
            data[(np.abs(cx - x) < hx) & (np.abs(cy - y) < hy)] = 100
    return OccupancyMap(data, RES, (0.0, 0.0, 0.0))


def free_pose(rng, occupancy):
    """A random NED pose with 0.5 m of clearance inside the map (or the last try)."""
    occupied = occupancy.data > 50
    for _ in range(200):
        east, north = rng.uniform(0.5, 9.5, 2)
        r, c = int(north / RES), int(east / RES)
        if not occupied[max(r - 5, 0):r + 6, max(c - 5, 0):c + 6].any():
            break
    return [north, east, -rng.uniform(0.5, 2.0), rng.uniform(-np.pi, np.pi)]


@settings(max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), count=st.integers(0, 5), poses=st.integers(2, 3))
def test_planner_returns_a_safe_plan_or_a_named_failure(seed, count, poses):
    rng = np.random.default_rng(seed)
    occupancy = random_map(rng, count)
    cfg = PlannerConfig(**MISSION)
    planner = APPlanner2D(cfg)
    waypoints = np.array([free_pose(rng, occupancy) for _ in range(poses)])
    result = planner.plan(waypoints, [0.2] * (poses - 1), occupancy)
    assert isinstance(result.status, PlanStatus) and result.reason
    assert result.steps <= cfg.maxSteps + 1024
    if not result.ok:
        assert result.status is not PlanStatus.REACHED and len(result.trajectory) == 0
        if result.status is PlanStatus.COLLISION or 'clearance bound' in result.reason:
            assert f'{planner.clearance_bound:.3f} m' in result.reason  # names the bound it missed
        return
    traj = result.trajectory
    assert traj.is_finite()
    for k, end in enumerate(result.segment_ends):
        assert np.linalg.norm(traj.position[end] - waypoints[k + 1, :3]) <= cfg.p_eps
    if planner.analysis.obstacles:
        # The rotor tips (0.27 m from the centre) keep clearanceMargin from every occupied cell.
        assert planner.clearance_bound >= 0.37 - 1e-12
        assert exact_clearance(traj.position[:, :2], planner.analysis).min() >= planner.clearance_bound
    assert np.linalg.norm(traj.velocity, axis=1).max() <= cfg.maxVel_p * (1 + 1e-9)
    assert np.linalg.norm(traj.acceleration, axis=1).max() <= cfg.maxAcc * (1 + 1e-9)
    assert np.abs(traj.acceleration[:, 2]).max() <= cfg.maxVerticalAcc
    assert np.abs(traj.yaw_rate).max() <= cfg.maxVel_o * (1 + 1e-9)
    assert np.abs(traj.yaw_acceleration).max() <= cfg.maxAcc * (1 + 1e-9)
    dt = traj.dt[1:]
    jerk = np.diff(traj.acceleration, axis=0) / dt[:, None]
    assert np.linalg.norm(jerk, axis=1).max() <= cfg.maxJerk * (1 + 1e-9)
    assert np.abs(np.diff(traj.yaw_acceleration) / dt).max() <= cfg.maxJerk * (1 + 1e-9)
    a0, a1 = traj.acceleration[:-1], traj.acceleration[1:]
    assert np.abs(np.diff(traj.velocity, axis=0) - 0.5 * dt[:, None] * (a0 + a1)).max() <= 1e-12
    assert np.abs(np.diff(traj.position, axis=0) - dt[:, None] * traj.velocity[:-1]
                  - dt[:, None] ** 2 * (2 * a0 + a1) / 6).max() <= 1e-12
    assert not np.any(traj.velocity[-1]) and not np.any(traj.acceleration[-1])  # ends at rest
