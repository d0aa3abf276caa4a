"""Physics of the simulator core (PyBullet, no ROS): free fall, hover, wind drift, yaw dynamics, motor lag."""
import math

import numpy as np
import pytest

from quad_control.sim.simulator import QuadSimulator
from quad_control.vehicle import GRAVITY, load_vehicle


@pytest.fixture(scope='module')
def vehicle():
    return load_vehicle()


@pytest.fixture
def sim(vehicle):
    with QuadSimulator(vehicle, world=None, spawn_enu=(0.0, 0.0, 10.0)) as simulator:
        yield simulator


def hover_speed(vehicle):
    return math.sqrt(vehicle.mass * GRAVITY / 4.0 / vehicle.motor_constant)


def run(sim, seconds, thrust, torque=(0.0, 0.0, 0.0)):
    for _ in range(int(round(seconds / sim.dt))):
        sim.step(thrust, torque)


def test_free_fall_matches_half_g_t_squared(sim):
    start = sim.state().position
    run(sim, 1.0, 0.0)
    state = sim.state()
    assert sim.time == pytest.approx(1.0)
    # NED: falling is +z.
    assert state.position[2] - start[2] == pytest.approx(GRAVITY / 2.0, abs=1e-3)
    assert state.velocity[2] == pytest.approx(GRAVITY * 1.0, abs=1e-9)
    np.testing.assert_allclose(state.position[:2], start[:2], atol=1e-12)


def test_hover_with_exactly_m_g_holds_altitude(sim, vehicle):
    sim.set_rotor_speeds([hover_speed(vehicle)] * 4)
    start = sim.state().position
    run(sim, 5.0, vehicle.mass * GRAVITY)
    np.testing.assert_allclose(sim.state().position, start, atol=1e-3)
    assert not sim.saturated


def test_wind_along_world_x_drifts_as_f_over_m_t_squared_over_two(sim, vehicle):
    sim.set_rotor_speeds([hover_speed(vehicle)] * 4)
    sim.set_wind((1.0, 0.0, 0.0))
    start = sim.state_enu().position
    seconds = 2.0
    run(sim, seconds, vehicle.mass * GRAVITY)
    drift = sim.state_enu().position - start
    expected = 1.0 / vehicle.mass * seconds ** 2 / 2.0
    assert drift[0] == pytest.approx(expected, rel=1e-3)
    assert abs(drift[1]) < 1e-9 and abs(drift[2]) < 1e-3
    # The force acts at the centre of mass: the attitude is untouched.
    np.testing.assert_allclose(sim.state().euler[:2], 0.0, atol=1e-12)


def test_yaw_torque_gives_inverse_inertia_times_torque(sim, vehicle):
    thrust, torque = vehicle.mass * GRAVITY, (0.0, 0.0, 0.01)
    sim.set_rotor_speeds(sim.allocation.allocate(thrust, torque).speeds)  # rotors already at the command
    seconds = 0.5
    run(sim, seconds, thrust, torque)
    rate = sim.state().angular_velocity
    expected = torque[2] / vehicle.inertia[2, 2] * seconds
    assert rate[2] == pytest.approx(expected, rel=1e-6)
    np.testing.assert_allclose(rate[:2], 0.0, atol=1e-9)
    # Positive FRD yaw is clockwise seen from above: the NED heading grows.
    assert sim.state().euler[2] == pytest.approx(0.5 * expected * seconds + math.pi / 2, rel=1e-3)


def test_roll_torque_uses_the_roll_inertia(sim, vehicle):
    thrust, torque = vehicle.mass * GRAVITY, (0.002, 0.0, 0.0)
    sim.set_rotor_speeds(sim.allocation.allocate(thrust, torque).speeds)
    run(sim, 0.1, thrust, torque)
    assert sim.state().angular_velocity[0] == pytest.approx(0.002 / vehicle.inertia[0, 0] * 0.1, rel=1e-6)


def test_thrust_step_shows_the_motor_time_constant(sim, vehicle):
    w0 = hover_speed(vehicle)
    sim.set_rotor_speeds([w0] * 4)
    target = sim.allocation.allocate(1.2 * vehicle.mass * GRAVITY, np.zeros(3)).speeds[0]
    run(sim, 2 * vehicle.time_constant_up, 1.2 * vehicle.mass * GRAVITY)
    np.testing.assert_allclose(sim.rotor_speeds, target - (target - w0) * math.exp(-2), rtol=1e-9)
    # The vertical acceleration follows the lagged thrust, not the command.
    run(sim, 1.0, 1.2 * vehicle.mass * GRAVITY)
    thrust = sim.allocation.speeds_to_wrench(sim.rotor_speeds)[0]
    assert thrust == pytest.approx(1.2 * vehicle.mass * GRAVITY, rel=1e-6)


def test_motors_off_spin_down_with_the_down_time_constant(sim, vehicle):
    w0 = hover_speed(vehicle)
    sim.set_rotor_speeds([w0] * 4)
    run(sim, vehicle.time_constant_down, 0.0)
    np.testing.assert_allclose(sim.rotor_speeds, w0 * math.exp(-1), rtol=1e-9)


def test_non_finite_command_is_refused_without_stepping(sim):
    with pytest.raises(ValueError, match='finite'):
        sim.step(float('nan'), (0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match='3 components'):
        sim.step(1.0, (0.0, 0.0))
    assert sim.steps == 0 and sim.time == 0.0


def test_rests_on_the_ground_of_the_arena_and_touches_only_it(vehicle):
    with QuadSimulator(vehicle, world='arena') as simulator:
        run(simulator, 1.0, 0.0)
        state = simulator.state_enu()
        np.testing.assert_allclose(state.position[:2], [0.0, -9.0], atol=1e-6)
        assert 0.0 < state.position[2] < 0.05  # the centre of mass a few cm above the ground
        assert simulator.contacts() == ['ground_plane']
        assert simulator.ground_bodies == {'ground_plane'}


def test_flying_into_a_pillar_is_a_contact(vehicle):
    # Pillar 1 stands at ENU (0, -5), radius 0.25 m: start 0.5 m south of its surface, pushed north by 3 N.
    with QuadSimulator(vehicle, world='arena', spawn_enu=(0.0, -5.8, 1.0), wind_enu=(0.0, 3.0, 0.0)) as simulator:
        simulator.set_rotor_speeds([hover_speed(vehicle)] * 4)
        touched = set()
        for _ in range(1000):
            simulator.step(vehicle.mass * GRAVITY, (0.0, 0.0, 0.0))
            touched.update(simulator.contacts())
        assert touched == {'pillar_1'}


def test_unknown_world_is_a_clear_error(vehicle):
    with pytest.raises(ValueError, match='unknown world'):
        QuadSimulator(vehicle, world='no_such_world')


def test_gui_without_a_display_is_refused_before_pybullet_ends_the_process(vehicle, monkeypatch):
    monkeypatch.delenv('DISPLAY', raising=False)
    with pytest.raises(RuntimeError, match='DISPLAY'):
        QuadSimulator(vehicle, gui=True)


def test_settled_uav_rests_with_the_clock_at_zero_facing_its_spawn_yaw():
    import math

    from quad_control.sim.simulator import QuadSimulator
    from quad_control.vehicle import load_vehicle
    with QuadSimulator(load_vehicle(), world='arena', spawn_yaw=math.pi / 2) as sim:
        sim.settle(0.3)
        assert sim.time == 0.0 and sim.steps == 0
        rest = sim.state()
        for _ in range(200):
            sim.step(0.0, (0.0, 0.0, 0.0))
        after = sim.state()
        assert np.abs(after.position - rest.position).max() < 1e-9
        assert abs(rest.euler[2]) < 1e-6  # ENU yaw pi/2 is NED yaw 0: heading north


def test_state_is_world_ned_body_frd_and_state_enu_is_pybullets_frames(vehicle):
    """A UAV spawned at ENU (2, -3, 0) heading ENU yaw 0.4, rolling right and climbing: both states name their
    frames honestly, and ``state()`` is ``state_enu().to_ned()``."""
    with QuadSimulator(vehicle, world=None, spawn_enu=(2.0, -3.0, 10.0), spawn_yaw=0.4) as sim:
        sim.set_rotor_speeds([hover_speed(vehicle)] * 4)
        run(sim, 0.2, 1.2 * vehicle.mass * GRAVITY, torque=(1e-3, 0.0, 0.0))  # roll right in FRD
        enu, ned = sim.state_enu(), sim.state()
    assert enu.position[0] > 1.99 and enu.position[1] < -2.99 and enu.velocity[2] > 0.0  # ENU: climbing is +z
    np.testing.assert_allclose(ned.position, [enu.position[1], enu.position[0], -enu.position[2]], atol=1e-12)
    assert ned.velocity[2] < 0.0  # NED: climbing is -z
    assert ned.euler[2] == pytest.approx(math.pi / 2 - 0.4, abs=1e-3)  # NED heading = pi/2 - ENU yaw
    assert ned.angular_velocity[0] > 0.0 and ned.euler[0] > 0.0  # FRD roll right: +x rate, +roll
    assert enu.angular_velocity[0] > 0.0  # FLU shares the x axis; its y and z are FRD's negated
    np.testing.assert_allclose(enu.angular_velocity[1:], -ned.angular_velocity[1:], atol=1e-12)
    back = enu.to_ned()
    for name in ('position', 'velocity', 'rotation', 'angular_velocity'):
        np.testing.assert_array_equal(getattr(back, name), getattr(ned, name))
