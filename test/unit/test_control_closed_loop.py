"""Closed loop with the PyBullet simulator core in-process (no ROS): the mission's model error (mass and inertia
10% under the truth) and a 1 N wind along world x (ENU), i.e. along NED y, with the gains of
config/controller.yaml."""
import io
import os

import numpy as np
import pytest
import yaml

from quad_control import PACKAGE_DIR
from quad_control.control.closed_loop import fly, hold
from quad_control.control.config import controller_model, mission_config
from quad_control.control.flight import Phase
from quad_control.control.hierarchical import Controller
from quad_control.control.passivity import PController
from quad_control.control.reference import Reference
from quad_control.control.waypoints import waypoint_trajectory
from quad_control.sim.simulator import QuadSimulator
from quad_control.sim.wind import WindConfig
from quad_control.vehicle import GRAVITY, load_vehicle

with open(os.path.join(PACKAGE_DIR, 'config', 'wind.yaml')) as _stream:
    WIND_ENU = tuple(WindConfig(**yaml.safe_load(_stream)['wind']).force_enu())  # the mission's: 1 N along x


@pytest.fixture(scope='module')
def truth():
    return load_vehicle()


def hover_sim(truth):
    """The UAV in empty space 2 m up, rotors at hover speed, in the wind."""
    sim = QuadSimulator(truth, world=None, spawn_enu=(0.0, 0.0, 2.0), wind_enu=WIND_ENU)
    sim.set_rotor_speeds([np.sqrt(truth.mass * GRAVITY / 4.0 / truth.motor_constant)] * 4)
    return sim



def unmodelled_force(truth, model):
    """Wind (NED) plus the weight the model misses [N]: what the estimator must find at hover."""
    wind_ned = np.array([WIND_ENU[1], WIND_ENU[0], -WIND_ENU[2]])
    return wind_ned + np.array([0.0, 0.0, (truth.mass - model.mass) * GRAVITY])


def test_pcontroller_hover_has_millimetre_error_and_finds_the_unmodelled_force(truth):
    cfg = mission_config('passivity')
    model = controller_model(cfg, vehicle=truth)
    sim = hover_sim(truth)
    try:
        start = sim.state()
        ctrl = PController(cfg, model)
        positions = hold(sim, ctrl, Reference.hover(start.position, start.euler[2]), 10.0)
    finally:
        sim.close()
    steady = np.linalg.norm(positions[-2000:] - start.position, axis=1)
    assert steady.max() <= 3e-11  # measured 1.4e-11 m: the estimate cancels the force to round-off
    expected = unmodelled_force(truth, model)  # (0, 1, 0.702) N
    np.testing.assert_allclose(ctrl.estimate[:3], expected, rtol=0, atol=2.5e-13)  # measured 1.1e-13 N


@pytest.mark.parametrize('kind', ['hierarchical', 'passivity'])
def test_without_estimator_the_steady_error_is_the_one_analysis_predicts(kind, truth):
    """Without estimate or integral, a PD balances the unmodelled force: Controller (3.1) with kp [1/s^2] on
    the model mass, e = f / (m kp) sideways and (m_true / m - 1) g / kp vertically; PController (3.9) with
    K_P [N/m], e = f / K_P."""
    cfg = mission_config(kind, estimator=False, kpi=0.0)
    model = controller_model(cfg, vehicle=truth)
    sim = hover_sim(truth)
    try:
        start = sim.state()
        ctrl = (Controller if kind == 'hierarchical' else PController)(cfg, model)
        positions = hold(sim, ctrl, Reference.hover(start.position, start.euler[2]), 10.0)
    finally:
        sim.close()
    error = positions[-500:].mean(axis=0) - start.position
    if kind == 'hierarchical':
        expected = np.array([0.0, WIND_ENU[0] / (model.mass * cfg.kp),
                             (truth.mass / model.mass - 1.0) * GRAVITY / cfg.kp])
    else:
        expected = unmodelled_force(truth, model) / cfg.kp
    np.testing.assert_allclose(error, expected, rtol=0, atol=1.2e-9)  # measured 6.0e-10 m (Controller)
    assert np.linalg.norm(error) > 5 * 0.005  # well above the estimator's 5 mm (Controller 3.1 cm at kp 60.75)


def test_one_metre_step_settles_with_an_overshoot_below_four_percent(truth):
    cfg = mission_config('passivity')
    sim = hover_sim(truth)
    try:
        start = sim.state()
        ctrl = PController(cfg, controller_model(cfg, vehicle=truth))
        hold(sim, ctrl, Reference.hover(start.position, start.euler[2]), 2.0)  # estimator settled
        goal = start.position + np.array([1.0, 0.0, 0.0])
        positions = hold(sim, ctrl, Reference.hover(goal, start.euler[2]), 8.0)
    finally:
        sim.close()
    progress = positions[:, 0] - start.position[0]
    assert progress.max() - 1.0 <= 0.04  # measured 0.0255 m
    assert np.all(np.linalg.norm(positions[-1000:] - goal, axis=1) < 5e-9)  # settled; measured 2.6e-9 m


# Per law: position [m] and yaw [rad] errors airborne, landing error horizontal [m] (measured beside).
TAKE_OFF_BOUNDS = {'passivity': (1e-3, 2.5e-5, 0.012),      # 5.05e-4, 1.27e-5, 0.0071
                   'hierarchical': (0.018, 5.5e-5, 0.02)}  # 0.0100, 2.88e-5, 0.0118


@pytest.mark.parametrize('kind', ['passivity', 'hierarchical'])
def test_take_off_move_and_land(kind, truth):
    """From the ground of the arena: 1 m up, 1.5 m north with a quarter yaw turn, down to 5 cm, land."""
    cfg = mission_config(kind)
    sim = QuadSimulator(truth, world='arena', spawn_enu=(0.0, -9.0, 0.0), wind_enu=WIND_ENU)
    try:
        start = sim.state()
        x, y, z, yaw = (*start.position, start.euler[2])
        poses = [(x, y, z, yaw), (x, y, -1.0, yaw), (x + 1.5, y, -1.0, 0.0), (x + 1.5, y, -0.05, 0.0)]
        traj = waypoint_trajectory(poses, steady_times=[0.5, 1.5, 1.0, 0.5])
        ctrl = (Controller if kind == 'hierarchical' else PController)(cfg, controller_model(cfg, vehicle=truth))
        log = fly(sim, ctrl, traj, cfg, traj.duration + 5.0)
    finally:
        sim.close()
    airborne = log.mask(Phase.TRACKING) & (log.time > 6.0) & (start.position[2] - log.position[:, 2] > 0.1)
    # The samples judged: the trajectory's time above 10 cm after 6 s, one per 1 ms step (measured 16998 and
    # 16984 of the 17.0 s), so that a flight that never got there cannot pass on a handful of samples.
    high = (np.cumsum(traj.dt) > 6.0) & (start.position[2] - traj.position[:, 2] > 0.1)
    assert airborne.sum() * sim.dt >= 0.98 * high.sum() * 0.01  # waypoint_trajectory's dt
    max_position, max_yaw, max_landing = TAKE_OFF_BOUNDS[kind]
    assert np.nanmax(log.position_error[airborne]) <= max_position
    assert np.nanmax(log.yaw_error[airborne]) <= max_yaw
    assert log.phase[-1] is Phase.MOTORS_OFF and log.thrust[-1] == 0.0
    assert np.linalg.norm(log.position[-1, :2] - poses[-1][:2]) <= max_landing
    assert abs(log.position[-1, 2] - start.position[2]) < 0.002  # back on the ground; measured 1.0 mm


class WireSimulator:
    """The simulator as the controller node sees it: each state goes out as the serialized
    /hummingbird/odometryNED the simulator node publishes (stamped with its step count in integer nanoseconds)
    and comes back through the node's decoder; the bytes are kept."""

    def __init__(self, sim):
        self.sim, self.raws = sim, []
        self.dt = sim.dt

    @property
    def time(self):
        return self.sim.time

    def state(self):
        import rospy

        from quad_control.ros.odometry import state_to_odometry
        from quad_control.ros.wire.raw_odometry import odometry_state

        secs, nsecs = divmod(self.sim.steps * int(round(self.sim.dt * 1e9)), 1_000_000_000)
        buff = io.BytesIO()
        state_to_odometry(self.sim.state(), rospy.Time(secs, nsecs)).serialize(buff)
        self.raws.append(buff.getvalue())
        return odometry_state(self.raws[-1])[2]

    def step(self, thrust, torque):
        self.sim.step(thrust, torque)


def test_the_controller_node_answers_the_in_process_loop_s_states_with_the_same_commands(truth):
    """The in-process loop (closed_loop.fly) and the controller node's per-message path (bytes -> stamp and
    state -> ControlTick) give the same wrench, phase and desired point at every step, bit for bit, over a
    hop of 20 cm and a landing until the motors are off."""
    pytest.importorskip('rospy')
    from quad_control.control.tick import ControlTick
    from quad_control.nodes.controller import answer_odometry

    cfg = mission_config('passivity')
    sim = WireSimulator(QuadSimulator(truth, world='arena', spawn_enu=(0.0, -9.0, 0.0), wind_enu=WIND_ENU))
    try:
        start = sim.sim.state()
        x, y, z, yaw = (*start.position, start.euler[2])
        poses = [(x, y, z, yaw), (x + 0.1, y, -0.2, yaw), (x + 0.1, y, -0.05, yaw)]
        traj = waypoint_trajectory(poses, steady_times=[0.1, 0.1, 0.1])
        log = fly(sim, PController(cfg, controller_model(cfg, vehicle=truth)), traj, cfg, traj.duration + 5.0)
    finally:
        sim.sim.close()
    assert {Phase.TRACKING, Phase.LANDING} <= set(log.phase) and log.phase[-1] is Phase.MOTORS_OFF

    tick = ControlTick(PController(cfg, controller_model(cfg, vehicle=truth)), cfg)
    tick.set_trajectory(traj)  # the node's /trajectory callback, before the first odometry
    thrust, torque, phases, desired = [], [], [], []
    for k, raw in enumerate(sim.raws):
        secs, nsecs, out = answer_odometry(tick, raw, wall=1e-3 * k)
        assert (secs, nsecs) == divmod(1_000_000 * k, 1_000_000_000)
        thrust.append(out.thrust)
        torque.append(np.array(out.torque))
        phases.append(out.phase)
        desired.append(out.reference.position.copy() if out.reference is not None else np.full(3, np.nan))
    assert len(thrust) == len(log.thrust) > 3000
    assert np.array_equal(thrust, log.thrust) and np.array_equal(torque, log.torque)
    assert phases == log.phase
    assert np.array_equal(desired, log.desired_position, equal_nan=True)
