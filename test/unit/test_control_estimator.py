"""The momentum-based estimator of Eq. (3.8) fed with the exact motion of a rigid body under a known wrench."""
import math

import numpy as np
import pytest

from quad_control import frames
from quad_control.control.attitude import AttitudeKinematics, cross, q_inverse
from quad_control.control.estimator import MomentumObserver
from quad_control.state import RigidBodyState
from quad_control.vehicle import GRAVITY, load_vehicle

DT = 1e-3
SUBSTEPS = 2


def command(t, mass):
    """A time-varying wrench: thrust around the weight, torques that rock the body (FRD)."""
    thrust = mass * GRAVITY * (1.0 + 0.1 * math.sin(3.0 * t))
    torque = np.array([0.004 * math.sin(5.0 * t), -0.003 * math.cos(4.0 * t), 0.002 * math.sin(2.0 * t)])
    return thrust, torque


def derivative(x, thrust, torque, mass, inertia, force_ext, torque_ext):
    """(p, v, eta, omega) rates of a rigid body in world NED / body FRD under gravity and the wrenches."""
    eta, omega = x[6:9], x[9:12]
    r = frames.euler_to_rotation(*eta)
    acc = np.array([0.0, 0.0, GRAVITY]) + (-thrust * r[:, 2] + force_ext) / mass
    omega_dot = np.linalg.solve(inertia, torque + torque_ext - cross(omega, inertia @ omega))
    return np.concatenate([x[3:6], acc, q_inverse(eta[0], eta[1]) @ omega, omega_dot])


def simulate(duration, mass, inertia, force_ext, torque_ext, command=command):
    """States (RigidBodyState) every DT and the command held over each step (RK4 with SUBSTEPS per step)."""
    x = np.zeros(12)
    x[6:9] = (0.05, -0.04, 0.3)
    states, commands = [], []
    h = DT / SUBSTEPS
    for k in range(int(round(duration / DT))):
        states.append(x.copy())
        thrust, torque = command(k * DT, mass)
        commands.append((thrust, torque))
        for _ in range(SUBSTEPS):
            args = (thrust, torque, mass, inertia, force_ext, torque_ext)
            k1 = derivative(x, *args)
            k2 = derivative(x + 0.5 * h * k1, *args)
            k3 = derivative(x + 0.5 * h * k2, *args)
            k4 = derivative(x + h * k3, *args)
            x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    states.append(x.copy())
    return states, commands


def to_state(x):
    return RigidBodyState(position=x[:3], velocity=x[3:6], rotation=frames.euler_to_rotation(*x[6:9]),
                          angular_velocity=x[9:12])


@pytest.fixture(scope='module')
def flight():
    vehicle = load_vehicle()
    force_ext = np.array([0.3, 1.0, 0.7])        # world NED [N]: wind and an unmodelled weight
    torque_ext = np.array([0.002, -0.001, 0.0015])  # body FRD [N m]
    c0 = 10.0
    states, commands = simulate(5.0 / c0 + 0.05, vehicle.mass, vehicle.inertia, force_ext, torque_ext)
    return vehicle, force_ext, torque_ext, c0, states, commands


def run_observer(observer, states, commands):
    history = []
    observer.update(to_state(states[0]), AttitudeKinematics(states[0][6:9], states[0][9:12]), 0.0, np.zeros(3), DT)
    for x, (thrust, torque) in zip(states[1:], commands, strict=True):
        kin = AttitudeKinematics(x[6:9], x[9:12])
        history.append(observer.update(to_state(x), kin, thrust, torque, DT).copy())
    return np.array(history)


def test_estimate_converges_to_the_external_wrench_within_five_time_constants(flight):
    vehicle, force_ext, torque_ext, c0, states, commands = flight
    observer = MomentumObserver(vehicle.mass, vehicle.inertia, c0)
    estimate = run_observer(observer, states, commands)[-1]
    x = states[-1]
    kin = AttitudeKinematics(x[6:9], x[9:12])
    torque_eta = kin.body_to_generalised(torque_ext)  # the generalised torque on the Euler angles
    # A first-order lag leaves e^-5 = 0.7% after 5 time constants; the bound is the 2%.
    np.testing.assert_allclose(estimate[:3], force_ext, rtol=0.02, atol=0.02 * np.linalg.norm(force_ext))
    np.testing.assert_allclose(estimate[3:], torque_eta, atol=0.02 * np.linalg.norm(torque_ext))


def test_estimate_follows_a_first_order_lag_of_time_constant_one_over_c0(flight):
    vehicle, force_ext, _, c0, states, commands = flight
    history = run_observer(MomentumObserver(vehicle.mass, vehicle.inertia, c0), states, commands)
    k = int(round(1.0 / c0 / DT)) - 1  # one time constant after the start
    assert history[k, :3] == pytest.approx(force_ext * (1.0 - math.exp(-1.0)), rel=0.03)


def test_no_external_wrench_gives_a_zero_estimate():
    vehicle = load_vehicle()
    states, commands = simulate(0.3, vehicle.mass, vehicle.inertia, np.zeros(3), np.zeros(3))
    history = run_observer(MomentumObserver(vehicle.mass, vehicle.inertia, 10.0), states, commands)
    # The rocking motion is fully explained by the model: what remains is the integration error.
    assert np.max(np.abs(history[:, :3])) < 2e-3
    assert np.max(np.abs(history[:, 3:])) < 2e-5


def test_under_modelled_mass_appears_as_its_weight(flight):
    vehicle, *_ = flight
    model_mass = 0.9 * vehicle.mass

    def climb(t, mass):  # a constant thrust: the body accelerates steadily along its tilted axis
        return 1.2 * mass * GRAVITY, np.zeros(3)

    states, commands = simulate(1.0, vehicle.mass, vehicle.inertia, np.zeros(3), np.zeros(3), climb)
    estimate = run_observer(MomentumObserver(model_mass, vehicle.inertia, 10.0), states, commands)[-1]
    # The model explains u_T / m_model of acceleration where the body gets u_T / m: the estimate is the
    # missing force f_e = (m - m_model)(g e3 - p_ddot) with p_ddot the constant true acceleration.
    acc = (states[-1][3:6] - states[-2][3:6]) / DT
    expected = (vehicle.mass - model_mass) * (np.array([0.0, 0.0, GRAVITY]) - acc)
    np.testing.assert_allclose(estimate[:3], expected, atol=0.02 * np.linalg.norm(expected))


def test_hold_freezes_the_estimate_and_resumes_from_it(flight):
    vehicle, force_ext, _, c0, states, commands = flight
    observer = MomentumObserver(vehicle.mass, vehicle.inertia, c0)
    run_observer(observer, states[:200], commands[:199])
    frozen = observer.estimate.copy()
    x = states[-1]
    kin = AttitudeKinematics(x[6:9], x[9:12])
    observer.hold(to_state(x), kin)
    assert np.array_equal(observer.estimate, frozen)
    # Resuming: the next update continues from the frozen value, not from zero.
    thrust, torque = commands[-1]
    nxt = observer.update(to_state(x), kin, thrust, torque, DT)
    assert np.linalg.norm(nxt[:3] - frozen[:3]) < 0.05 * np.linalg.norm(force_ext)


def test_bad_gain_is_refused():
    with pytest.raises(ValueError, match='c0'):
        MomentumObserver(1.0, np.eye(3), 0.0)


def test_a_shift_moves_the_estimate_and_eq_3_8_goes_on_from_it(flight):
    """shift(2, d): the estimate moves by d at once, and the next updates start from the moved value (the
    integral took it), converging to the true wrench as before."""
    vehicle, force_ext, _, c0, states, commands = flight
    observer = MomentumObserver(vehicle.mass, vehicle.inertia, c0)
    shifted = MomentumObserver(vehicle.mass, vehicle.inertia, c0)
    run_observer(observer, states[:200], commands[:199])
    run_observer(shifted, states[:200], commands[:199])
    before = shifted.estimate.copy()
    shifted.shift(2, 1.5)
    assert shifted.estimate[2] == pytest.approx(before[2] + 1.5) and np.array_equal(shifted.estimate[:2], before[:2])
    x = states[200]
    kin = AttitudeKinematics(x[6:9], x[9:12])
    thrust, torque = commands[199]
    a = observer.update(to_state(x), kin, thrust, torque, DT)
    b = shifted.update(to_state(x), kin, thrust, torque, DT)
    # One step later the shift has decayed by c0 dt only (the first-order lag of Eq. (3.8)).
    assert b[2] - a[2] == pytest.approx(1.5 * (1.0 - c0 * DT), rel=1e-9)
    np.testing.assert_allclose(b[:2], a[:2], rtol=0, atol=1e-12)
