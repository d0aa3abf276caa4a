"""More closed-loop behaviours with the PyBullet core in-process (no ROS), with the gains of config/controller.yaml
and the mission's model error (mass and inertia 10 % under the truth): winds in other directions and strengths,
yaw through +-pi, a trajectory replaced in flight, a trajectory arriving late, and a plan made on another world.

Each bound is about 1.5-2x the value measured when it was set (the measured value is beside it). The runs call
three entry points only: :func:`closed_loop.fly`, :func:`fly_schedule` below (fly with trajectories arriving
during the run) and the core's ``compute``, so that a change of the loop's API touches few lines.
"""
import os

import numpy as np
import pytest
import yaml

from quad_control import PACKAGE_DIR
from quad_control.control.closed_loop import fly, hold
from quad_control.control.config import controller_model, mission_config
from quad_control.control.flight import FlightManager, Phase
from quad_control.control.hierarchical import Controller
from quad_control.control.passivity import PController
from quad_control.control.reference import BLEND_SPEED, Reference
from quad_control.control.waypoints import waypoint_trajectory
from quad_control.frames import enu_to_ned
from quad_control.mapping.occupancy import OccupancyMap
from quad_control.planning.config import PlannerConfig
from quad_control.planning.planner import APPlanner2D
from quad_control.sim.simulator import QuadSimulator
from quad_control.sim.wind import WindConfig
from quad_control.vehicle import GRAVITY, load_vehicle

LAWS = {'passivity': PController, 'hierarchical': Controller}
with open(os.path.join(PACKAGE_DIR, 'config', 'wind.yaml')) as _stream:
    MISSION_WIND_ENU = tuple(WindConfig(**yaml.safe_load(_stream)['wind']).force_enu())  # 1 N along world x


@pytest.fixture(scope='module')
def truth():
    return load_vehicle()


def make_controller(kind, truth):
    cfg = mission_config(kind)
    return cfg, LAWS[kind](cfg, controller_model(cfg, vehicle=truth))


def hover_sim(truth, wind_enu):
    """The UAV in empty space 2 m up, rotors at hover speed."""
    sim = QuadSimulator(truth, world=None, spawn_enu=(0.0, 0.0, 2.0), wind_enu=wind_enu)
    sim.set_rotor_speeds([np.sqrt(truth.mass * GRAVITY / 4.0 / truth.motor_constant)] * 4)
    return sim



def fly_schedule(sim, controller, config, schedule, duration):
    """:func:`closed_loop.fly` with trajectories arriving during the run: ``schedule`` is a list of
    (time [s], TrajectoryArrays); each is handed to the flight manager at the first step at or after its time.

    Returns (time (N,), position (N, 3) NED, desired position (N, 3) NED (NaN with the motors off), phases);
    like fly, the run ends 0.5 s after the motors went off.
    """
    flight = FlightManager(config)
    pending = sorted(schedule, key=lambda item: item[0])
    times, positions, desired, phases = [], [], [], []
    settle = int(round(0.5 / sim.dt))
    for _ in range(int(round(duration / sim.dt))):
        if len(phases) > settle and phases[-settle] is Phase.MOTORS_OFF and not pending:
            break
        state, t = sim.state(), sim.time
        while pending and t >= pending[0][0]:
            flight.set_trajectory(pending.pop(0)[1])
        ref = flight.step(state, t)
        if flight.restarted:
            controller.reset()
        if ref is None:
            command = (0.0, (0.0, 0.0, 0.0))
        else:
            command = controller.compute(state, ref, sim.dt, grounded=flight.grounded(state))
        sim.step(*command)
        times.append(t)
        positions.append(state.position)
        desired.append(ref.position.copy() if ref is not None else np.full(3, np.nan))
        phases.append(flight.phase)
    return np.array(times), np.array(positions), np.array(desired), phases


def arena_sim(truth, **kwargs):
    """The UAV resting on the arena's ground at the mission's start, in the mission's wind."""
    return QuadSimulator(truth, world='arena', spawn_enu=(0.0, -9.0, 0.0), wind_enu=MISSION_WIND_ENU, **kwargs)


# ---- winds -----------------------------------------------------------------------------------------------

WINDS_ENU = {
    'along y': (0.0, 1.0, 0.0),
    'diagonal': (np.sqrt(0.5), np.sqrt(0.5), 0.0),
    'with a vertical part': (0.6, 0.0, 0.8),
    '2 N': (2.0, 0.0, 0.0),
}


def unmodelled_acceleration(truth, model, wind_enu):
    """What the model misses at hover, per unit model mass [m/s^2], world NED: the wind and the extra weight."""
    return (enu_to_ned(np.asarray(wind_enu)) + np.array([0.0, 0.0, (truth.mass - model.mass) * GRAVITY])) \
        / model.mass


@pytest.mark.parametrize('wind', WINDS_ENU, ids=list(WINDS_ENU))
def test_pcontroller_estimate_equals_the_wind(wind, truth):
    """Eq. (3.8) converges to the wind plus the weight the model misses, in any direction, and the vehicle holds
    its point (5 s: 50 time constants 1/c0)."""
    cfg, ctrl = make_controller('passivity', truth)
    sim = hover_sim(truth, WINDS_ENU[wind])
    try:
        start = sim.state()
        positions = hold(sim, ctrl, Reference.hover(start.position, start.euler[2]), 5.0)
    finally:
        sim.close()
    expected = unmodelled_acceleration(truth, ctrl, WINDS_ENU[wind]) * ctrl.mass  # [N]
    np.testing.assert_allclose(ctrl.estimate[:3], expected, rtol=0, atol=4e-7)  # measured 1.9e-7 N at most
    assert np.abs(ctrl.estimate[3:]).max() <= 1e-8  # no external torque; measured 4.4e-9 N m at most
    assert np.linalg.norm(positions[-1000:] - start.position, axis=1).max() <= 2.6e-6  # measured 1.3e-6 m


@pytest.mark.parametrize('wind', WINDS_ENU, ids=list(WINDS_ENU))
def test_controller_integral_holds_the_wind_below_its_limit(wind, truth):
    """Eq. (3.1)'s integral settles at the unmodelled acceleration / kpi, inside its anti-windup bound (a
    saturated integral would leave a steady error), and the vehicle holds its point (15 s: the slow pole is
    at -0.6 rad/s)."""
    cfg, ctrl = make_controller('hierarchical', truth)
    sim = hover_sim(truth, WINDS_ENU[wind])
    try:
        start = sim.state()
        positions = hold(sim, ctrl, Reference.hover(start.position, start.euler[2]), 15.0)
    finally:
        sim.close()
    expected = unmodelled_acceleration(truth, ctrl, WINDS_ENU[wind]) / cfg.kpi  # [m s]
    np.testing.assert_allclose(ctrl.position_integral, expected, rtol=0, atol=2e-5)  # measured 1.0e-5 m s
    assert np.abs(ctrl.position_integral).max() < 0.5 * cfg.integral_limit  # 0.52 m s at 2 N of the limit's 2
    assert np.linalg.norm(positions[-1000:] - start.position, axis=1).max() <= 1.8e-5  # measured 8.6e-6 m


# ---- yaw through +-pi --------------------------------------------------------------------------------------

# Per law: position error airborne after 3 s [m], yaw error [rad], landing error horizontal [m] (measured).
YAW_BOUNDS = {'passivity': (0.004, 5e-4, 0.02),       # 0.0020, 2.5e-4, 0.0104
              'hierarchical': (0.15, 1.8e-3, 0.04)}   # 0.073, 9.0e-4, 0.0197


@pytest.mark.parametrize('kind', LAWS)
def test_yaw_through_pi_takes_the_short_way(kind, truth):
    """Take off facing NED yaw 2.8, turn to -2.8 (0.68 rad through +pi), back to 2.8 (through -pi), land 0.5 m
    north: the heading never makes the 5.6 rad turn the other way, and the tracking holds across the wrap."""
    cfg, ctrl = make_controller(kind, truth)
    sim = arena_sim(truth, spawn_yaw=np.pi / 2.0 - 2.8)  # ENU yaw of NED yaw 2.8
    try:
        start = sim.state()
        x, y, z, yaw = (*start.position, start.euler[2])
        assert yaw == pytest.approx(2.8)
        poses = [(x, y, z, yaw), (x, y, -0.5, yaw), (x, y, -0.5, -2.8), (x, y, -0.5, 2.8), (x + 0.5, y, -0.05, 2.8)]
        traj = waypoint_trajectory(poses, steady_times=[0.2, 0.5, 0.5, 0.5, 0.2], max_yaw_rate=1.0)
        log = fly(sim, ctrl, traj, cfg, traj.duration + 4.0)
    finally:
        sim.close()
    airborne = log.mask(Phase.TRACKING) & (start.position[2] - log.position[:, 2] > 0.1) & (log.time > 3.0)
    assert airborne.sum() >= 6500  # measured 7081-7098 samples
    max_position, max_yaw, max_landing = YAW_BOUNDS[kind]
    assert np.nanmax(log.position_error[airborne]) <= max_position
    assert np.nanmax(log.yaw_error[airborne]) <= max_yaw
    heading = np.unwrap(log.yaw)
    flying = ~log.mask(Phase.LANDED, Phase.MOTORS_OFF)
    # The short way, 2 * (pi - 2.8) = 0.68; measured 0.69-0.695.
    assert heading[flying].max() - heading[flying].min() <= 0.75
    # On the ground the heading turns a little while the motors spin down on one foot (measured 0.070 rad,
    # PController; the yaw moment fades with the thrust).
    assert np.abs(heading[~flying] - heading[flying][-1]).max() <= 0.11
    assert log.phase[-1] is Phase.MOTORS_OFF
    assert np.linalg.norm(log.position[-1, :2] - poses[-1][:2]) <= max_landing


# ---- a trajectory replaced in flight ---------------------------------------------------------------------

# Per law: position error airborne after 3 s [m], landing error horizontal at the new goal [m] (measured).
REPLACE_BOUNDS = {'passivity': (0.03, 0.01),      # 0.0166, 0.0049
                  'hierarchical': (0.12, 0.02)}   # 0.067, 0.0103


@pytest.mark.parametrize('kind', LAWS)
def test_a_new_trajectory_in_flight_is_joined_without_a_jump_and_flown_to_its_goal(kind, truth):
    """6 s after take-off, during the move north, a trajectory to another point arrives: the desired point moves
    on continuously (no step beyond what the blend's speed allows in 1 ms) and the vehicle lands at the new goal,
    not the old one."""
    cfg, ctrl = make_controller(kind, truth)
    sim = arena_sim(truth)
    try:
        start = sim.state()
        x, y, z, yaw = (*start.position, start.euler[2])
        first = waypoint_trajectory([(x, y, z, yaw), (x, y, -0.6, yaw), (x + 1.0, y, -0.6, yaw),
                                     (x + 1.0, y, -0.05, yaw)], steady_times=[0.2, 0.5, 0.5, 0.2])
        goal = (x + 0.3, y + 0.8)
        second = waypoint_trajectory([(*goal, -0.8, yaw), (*goal, -0.05, yaw)], steady_times=[0.5, 0.2])
        t, position, desired, phases = fly_schedule(sim, ctrl, cfg, [(0.0, first), (6.0, second)], 20.0)
    finally:
        sim.close()
    assert first.duration > 6.0 + 5.0  # the first trajectory was still being flown
    switch = int(np.searchsorted(t, 6.0))
    assert phases[switch - 1] is Phase.TRACKING and phases[switch] is Phase.TRACKING
    steps = np.linalg.norm(np.diff(desired, axis=0), axis=1)
    assert np.nanmax(steps) <= 1.25 * BLEND_SPEED * sim.dt  # measured 0.37 mm per ms
    assert np.nanmax(steps[switch - 5:switch + 5]) <= 1.25 * BLEND_SPEED * sim.dt
    max_error, max_landing = REPLACE_BOUNDS[kind]
    airborne = (t > 3.0) & (start.position[2] - position[:, 2] > 0.1)
    assert np.nanmax(np.linalg.norm(position - desired, axis=1)[airborne]) <= max_error
    assert phases[-1] is Phase.MOTORS_OFF
    assert np.linalg.norm(position[-1, :2] - goal) <= max_landing
    assert abs(position[-1, 2] - start.position[2]) <= 0.002  # on the ground again; measured 1.0 mm


def test_blend_speed_is_the_planner_speed():
    """The replacement blend closes an offset no faster than the planner flies (config/planner.yaml)."""
    with open(os.path.join(PACKAGE_DIR, 'config', 'planner.yaml')) as stream:
        planner = PlannerConfig.from_dict(yaml.safe_load(stream))
    assert BLEND_SPEED == planner.maxVel_p


# ---- a trajectory arriving late ------------------------------------------------------------------------

@pytest.mark.parametrize('kind', LAWS)
def test_a_late_trajectory_gives_the_identical_wrench_sequence(kind, truth):
    """The same flight commanded at t = 0 and 3.7 s after the start (the vehicle resting, motors off, as the
    simulator node holds it) is the same bit for bit: thrust, torque and trajectory."""
    logs = []
    for late in (0.0, 3.7):
        cfg, ctrl = make_controller(kind, truth)
        sim = arena_sim(truth)
        try:
            sim.settle(0.5)
            for _ in range(int(round(late / sim.dt))):
                sim.step(0.0, (0.0, 0.0, 0.0))
            start = sim.state()
            x, y, z, yaw = (*start.position, start.euler[2])
            traj = waypoint_trajectory([(x, y, z, yaw), (x, y, -0.3, yaw), (x + 0.1, y, -0.05, yaw)],
                                       steady_times=[0.2, 0.2, 0.2])
            log = fly(sim, ctrl, traj, cfg, traj.duration + 3.0)
        finally:
            sim.close()
        assert log.time[0] == pytest.approx(late)
        assert log.phase[-1] is Phase.MOTORS_OFF
        logs.append(log)
    on_time, late_log = logs
    assert len(on_time.thrust) == len(late_log.thrust) > 4000  # measured 4686 (PController), 4520 (Controller)
    assert np.array_equal(on_time.thrust, late_log.thrust)
    assert np.array_equal(on_time.torque, late_log.torque)
    assert np.array_equal(on_time.position, late_log.position)
    assert on_time.thrust.max() > 0.0


# ---- a plan on another world ---------------------------------------------------------------------------

CRATE_ENU = (1.2, 0.35)  # centre of a 0.4 m x 0.4 m x 2 m crate beside the straight path [m]
CRATE_HALF = 0.2
CRATE_WORLD = f"""<?xml version="1.0"?>
<sdf version="1.6">
  <world name="crate">
    <model name="ground_plane"><static>true</static><link name="link"><collision name="collision">
      <geometry><plane><normal>0 0 1</normal><size>20 20</size></plane></geometry></collision></link></model>
    <model name="crate"><static>true</static><pose>{CRATE_ENU[0]} {CRATE_ENU[1]} 1.0 0 0 0</pose>
      <link name="link"><collision name="collision"><geometry><box><size>0.4 0.4 2</size></box></geometry>
      </collision></link></model>
  </world>
</sdf>
"""
# Per law: position error airborne after 5 s [m], landing error horizontal [m] (measured).
CRATE_BOUNDS = {'passivity': (0.035, 0.045),      # 0.0196, 0.0270 (downwind)
                'hierarchical': (0.05, 0.025)}    # 0.0293, 0.0139


@pytest.fixture(scope='module')
def crate_plan(tmp_path_factory):
    """A 5 m x 4 m map (origin ENU (-1.5, -2), not the arena's) with the crate, and the mission's planner
    (config/planner.yaml) asked from the origin up 0.6 m, 2.4 m east past the crate, down to 5 cm."""
    world = tmp_path_factory.mktemp('crate') / 'crate.world'
    world.write_text(CRATE_WORLD)
    resolution, origin, shape = 0.1, (-1.5, -2.0, 0.0), (40, 50)
    x = origin[0] + (np.arange(shape[1]) + 0.5) * resolution
    y = origin[1] + (np.arange(shape[0]) + 0.5) * resolution
    east, north = np.meshgrid(x, y)
    data = np.zeros(shape, dtype=np.int8)
    data[(np.abs(east - CRATE_ENU[0]) < CRATE_HALF) & (np.abs(north - CRATE_ENU[1]) < CRATE_HALF)] = 100
    with open(os.path.join(PACKAGE_DIR, 'config', 'planner.yaml')) as stream:
        params = {k: v for k, v in yaml.safe_load(stream).items() if not k.startswith('show')}
    waypoints = np.array([(0.0, 0.0, 0.0, 0.0), (0.0, 0.0, -0.6, 0.0), (0.0, 2.4, -0.6, 0.0),
                          (0.0, 2.4, -0.05, 0.0)])
    result = APPlanner2D(PlannerConfig.from_dict(params)).plan(waypoints, [0.5, 0.5, 0.5],
                                                               OccupancyMap(data, resolution, origin))
    assert result.ok, result.reason
    assert 20.0 < result.trajectory.duration < 32.0  # measured 26.13 s, 9270 points, 5 escapes
    return str(world), waypoints, result.trajectory


@pytest.mark.parametrize('kind', LAWS)
def test_a_plan_on_another_world_is_flown_by_both_controllers(kind, truth, crate_plan):
    world, waypoints, traj = crate_plan
    cfg, ctrl = make_controller(kind, truth)
    sim = QuadSimulator(truth, world=world, spawn_enu=(0.0, 0.0, 0.0), wind_enu=MISSION_WIND_ENU)
    try:
        start = sim.state()
        log = fly(sim, ctrl, traj, cfg, traj.duration + 5.0)
        contacts = set(sim.contacts())
    finally:
        sim.close()
    assert contacts <= {'ground_plane'}
    airborne = log.mask(Phase.TRACKING) & (start.position[2] - log.position[:, 2] > 0.1)
    assert airborne.sum() >= 0.95 * 21300  # measured 21310-21614 samples of 1 ms
    max_error, max_landing = CRATE_BOUNDS[kind]
    assert np.nanmax(log.position_error[airborne & (log.time > 5.0)]) <= max_error
    # Clearance from the crate (NED north, east = ENU y, x): measured 0.63 m.
    gap = np.maximum(np.abs(log.position[:, 1] - CRATE_ENU[0]), np.abs(log.position[:, 0] - CRATE_ENU[1]))
    assert (gap - CRATE_HALF).min() >= 0.4
    assert log.phase[-1] is Phase.MOTORS_OFF
    assert np.linalg.norm(log.position[-1, :2] - waypoints[-1, :2]) <= max_landing
