"""The simulator's failsafe descent (quad_control/sim/failsafe.py) in the PyBullet core, and what a command must
be and who may send it (quad_control/sim/commands.py)."""
import math

import numpy as np
import pytest

from quad_control.sim.commands import CommandLimits, CommandPairing, Fault, Source, fault_text
from quad_control.sim.failsafe import MOTORS_OFF, FailsafeDescent
from quad_control.sim.simulator import QuadSimulator
from quad_control.vehicle import GRAVITY, load_vehicle


@pytest.fixture(scope='module')
def vehicle():
    return load_vehicle()


def fly_failsafe(vehicle, spawn, wind=(0.0, 0.0, 0.0), limit=30.0):
    """Hovering at ``spawn`` (ENU), then the failsafe until it lands; returns the samples and the simulator."""
    # Two sub-steps instead of ten: the integration's accuracy does not matter here, the test's time does.
    sim = QuadSimulator(vehicle, world='arena', spawn_enu=spawn, wind_enu=wind, spawn_yaw=1.2, substeps=2)
    hover = math.sqrt(vehicle.mass * GRAVITY / (4 * vehicle.motor_constant))
    sim.set_rotor_speeds([hover] * 4)
    law = FailsafeDescent(vehicle.mass, vehicle.inertia)
    samples = []  # (vertical speed down [m/s], tilt [rad], horizontal offset [m])
    start = sim.state().position
    while not law.landed and sim.time < limit:
        state = sim.state()
        sim.step(*law.command(state, bool(sim.contacts())))
        samples.append((state.velocity[2], math.acos(min(1.0, state.rotation[2, 2])),
                        float(np.hypot(*(state.position[:2] - start[:2])))))
    return np.array(samples), sim, law


def test_from_3_m_it_descends_level_and_slowly_and_the_motors_stop_at_touchdown(vehicle):
    samples, sim, law = fly_failsafe(vehicle, (0.0, -9.0, 3.0))
    try:
        assert law.landed
        # 3 m at 0.3 m/s after a 0.15 s spin-down: 10.5 s measured.
        assert 9.5 < sim.time < 12.0
        assert samples[:, 0].max() <= 0.5 and samples[-50:-1, 0].min() > 0.25  # it lands at 0.3 m/s
        assert samples[:, 1].max() < 1e-3 and samples[:, 2].max() < 1e-3  # level, in place
        assert law.command(sim.state(), True) == MOTORS_OFF
        for _ in range(300):
            sim.step(*MOTORS_OFF)
        assert max(sim.rotor_speeds) < 1.0 and sim.contacts() == ['ground_plane']
        assert sim.state().position[2] == pytest.approx(-0.0305, abs=2e-3)  # resting on its legs
    finally:
        sim.close()


def test_in_the_1_n_wind_it_tilts_at_most_0_2_rad_and_lands_near_where_it_began(vehicle):
    samples, sim, law = fly_failsafe(vehicle, (0.0, -9.0, 1.0), wind=(1.0, 0.0, 0.0))
    try:
        assert law.landed and samples[:, 0].max() <= 0.5
        assert samples[:, 1].max() < 0.21  # the cap, briefly, at the start
        assert samples[:, 2].max() < 0.6  # the wind over k_p, 0.35 m, after an overshoot
    finally:
        sim.close()


def test_resting_on_the_ground_gets_the_motors_off_at_once(vehicle):
    law = FailsafeDescent(vehicle.mass, vehicle.inertia)
    with QuadSimulator(vehicle, world='arena', spawn_enu=(0.0, -9.0, 0.0)) as sim:
        sim.settle(0.5)
        assert law.command(sim.state(), bool(sim.contacts())) == MOTORS_OFF and law.landed
    with pytest.raises(ValueError, match='descent speed'):
        FailsafeDescent(vehicle.mass, vehicle.inertia, descent_speed=0.0)


def test_commands_beyond_the_rotors_reach_or_not_finite_are_bad(vehicle):
    with QuadSimulator(vehicle) as sim:
        limits = CommandLimits.from_allocation(sim.allocation.matrix, sim.allocation.max_rotor_thrust)
    max_rotor = vehicle.motor_constant * vehicle.max_rotor_speed ** 2
    assert limits.max_thrust == pytest.approx(4 * max_rotor)
    # "+" layout: one rotor at the arm's end gives the largest roll and pitch torque, two the yaw torque.
    arm = float(np.max(np.abs(np.asarray(vehicle.rotor_positions)[:, 0])))
    assert limits.max_torque[0] == pytest.approx(arm * max_rotor)
    assert limits.max_torque[2] == pytest.approx(2 * vehicle.moment_constant * max_rotor)
    hover = vehicle.mass * GRAVITY
    assert limits.problem(hover, (0.0, 0.0, 0.0)) is None
    assert limits.problem(2.0 * limits.max_thrust, (0.5, -0.5, 0.1)) is None  # saturated, not bad
    assert 'non-finite' in limits.problem(float('nan'), (0.0, 0.0, 0.0))
    assert 'non-finite' in limits.problem(hover, (0.0, float('inf'), 0.0))
    assert 'thrust 1e+06 N' in limits.problem(1e6, (0.0, 0.0, 0.0))
    assert 'negative thrust' in limits.problem(-1.0, (0.0, 0.0, 0.0))
    assert 'torque z' in limits.problem(hover, (0.0, 0.0, 1e3))


def test_the_first_sender_that_reads_the_odometry_pairs_and_the_others_are_foreign():
    readers = {'/controller', '/mission_monitor'}
    pairing = CommandPairing(lambda: readers)
    assert pairing.classify('/intruder') == (Source.UNPAIRED, True)  # publishes but does not listen
    assert pairing.classify('/intruder') == (Source.UNPAIRED, False)
    assert pairing.classify('/controller') == (Source.PAIRED, True)
    assert pairing.classify('/controller') == (Source.PAIRED, False)
    # Once paired, even another odometry reader is foreign; each is reported once.
    assert pairing.classify('/mission_monitor') == (Source.FOREIGN, True)
    assert pairing.classify('/mission_monitor') == (Source.FOREIGN, False)
    assert pairing.classify('/intruder') == (Source.FOREIGN, False)
    assert pairing.paired == '/controller' and pairing.foreign == {'/intruder': 3, '/mission_monitor': 2}
    assert fault_text(Fault.FOREIGN_COMMAND, 'x') == 'foreign_command: x'
    assert [f.value for f in Fault] == ['controller_lost', 'foreign_command', 'bad_command', 'lidar_failed']
