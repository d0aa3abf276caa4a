"""The control laws: Eqs. (3.2)-(3.4) by hand, saturations, and the torque laws (3.6), (3.10)
checked against the rigid-body dynamics they are designed to impose."""
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from quad_control import frames
from quad_control.control.attitude import AttitudeKinematics, cross, euler_from_rotation, q_dot, q_matrix
from quad_control.control.config import ControllerConfig, controller_model
from quad_control.control.hierarchical import Controller
from quad_control.control.passivity import PController
from quad_control.control.reference import Reference
from quad_control.state import RigidBodyState
from quad_control.vehicle import GRAVITY, load_vehicle

G = GRAVITY


@pytest.fixture(scope='module')
def model():
    return controller_model(ControllerConfig(model_scale=0.9))


def make(cls, model, **kw):
    return cls(ControllerConfig(model_scale=0.9, **kw), model)


@given(st.floats(-3.0, 3.0), st.floats(-1.5, 1.5), st.floats(-3.1, 3.1))
def test_fast_euler_extraction_agrees_with_frames(roll, pitch, yaw):
    r = frames.euler_to_rotation(roll, pitch, yaw)
    np.testing.assert_allclose(euler_from_rotation(r), frames.rotation_to_euler(r), atol=1e-12)


def test_yaw_error_across_pi_is_the_short_way(model):
    ctrl = make(Controller, model, ko=20.0, kod=8.0)  # a moment within the yaw saturation (0.05 N m)
    state = RigidBodyState(position=np.zeros(3), rotation=frames.euler_to_rotation(0.0, 0.0, math.pi - 0.05))
    ref = Reference.hover(np.zeros(3), -math.pi + 0.05)  # 0.1 rad ahead, through +-pi
    _, torque = ctrl.compute(state, ref, 1e-3)
    # e_psi = -0.1 rad: a positive yaw moment about body z (FRD, down) of I_z * ko * 0.1.
    assert torque[2] == pytest.approx(model.inertia[2, 2] * 20.0 * 0.1, rel=1e-6)


# ---- Eqs. (3.2)-(3.4) ----------------------------------------------------------------------------------------

def test_hover_demand_gives_weight_and_level_attitude(model):
    ctrl = make(Controller, model)
    thrust, roll, pitch = ctrl.thrust_and_attitude(np.zeros(3), 0.3)
    assert thrust == pytest.approx(model.mass * G)
    assert (roll, pitch) == (0.0, pytest.approx(0.0))


def test_accelerating_north_pitches_the_nose_down(model):
    ctrl = make(Controller, model)
    thrust, roll, pitch = ctrl.thrust_and_attitude(np.array([1.0, 0.0, 0.0]), 0.0)
    assert thrust == pytest.approx(model.mass * math.sqrt(1.0 + G * G))
    assert roll == pytest.approx(0.0, abs=1e-15)
    assert pitch == pytest.approx(-math.atan(1.0 / G))  # -0.10158 rad


def test_accelerating_east_rolls_right(model):
    ctrl = make(Controller, model)
    _, roll, pitch = ctrl.thrust_and_attitude(np.array([0.0, 2.0, 0.0]), 0.0)
    assert roll == pytest.approx(math.asin(2.0 / math.sqrt(4.0 + G * G)))  # 0.2010 rad
    assert pitch == pytest.approx(0.0, abs=1e-15)


def test_heading_east_turns_a_north_demand_into_roll(model):
    ctrl = make(Controller, model)
    _, roll, pitch = ctrl.thrust_and_attitude(np.array([1.0, 0.0, 0.0]), math.pi / 2)
    assert roll == pytest.approx(-math.asin(1.0 / math.sqrt(1.0 + G * G)))
    assert pitch == pytest.approx(0.0, abs=1e-15)


@given(st.floats(-5, 5), st.floats(-5, 5), st.floats(-5, 5), st.floats(-math.pi, math.pi))
def test_thrust_along_the_demanded_attitude_realises_mu(mx, my, mz, yaw):
    """-u_T R e3 / m + g e3 = mu for R = R(phi_d, theta_d, psi_d): Eqs. (3.2)-(3.4) invert the thrust model."""
    ctrl = make(Controller, controller_model(ControllerConfig(model_scale=0.9)))
    mu = np.array([mx, my, mz])
    thrust, roll, pitch = ctrl.thrust_and_attitude(mu, yaw)
    r = frames.euler_to_rotation(roll, pitch, yaw)
    np.testing.assert_allclose(-thrust * r[:, 2] / ctrl.mass + np.array([0, 0, G]), mu, atol=1e-9)


@given(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3), st.floats(-1e3, 1e3), st.floats(-math.pi, math.pi))
def test_bounded_demand_keeps_asin_defined_and_tilt_limited(mx, my, mz, yaw):
    ctrl = make(Controller, controller_model(ControllerConfig(model_scale=0.9)), max_tilt=0.6)
    mu = ctrl.bound_acceleration(np.array([mx, my, mz]))
    thrust, roll, pitch = ctrl.thrust_and_attitude(mu, yaw)
    assert thrust >= ctrl.mass * ctrl.config.min_lift_acceleration - 1e-9
    tilt = math.acos(math.cos(roll) * math.cos(pitch))
    assert tilt <= 0.6 + 1e-9


def test_thrust_is_clipped_at_the_rotors_maximum(model):
    ctrl = make(Controller, model, kp=100.0)
    state = RigidBodyState(position=np.array([0.0, 0.0, 5.0]))  # 5 m below the reference: full climb
    thrust, _ = ctrl.compute(state, Reference.hover(np.zeros(3), 0.0), 1e-3)
    assert thrust == pytest.approx(4 * model.max_rotor_thrust)
    assert ctrl.saturated


def test_torque_is_bounded_by_the_rotor_arm(model):
    ctrl = make(Controller, model, ko=1e4)
    state = RigidBodyState(rotation=frames.euler_to_rotation(0.5, 0.0, 0.0))
    thrust, torque = ctrl.compute(state, Reference.hover(np.zeros(3), 0.0), 1e-3)
    assert abs(torque[0]) == pytest.approx(model.arm_length * thrust / 4.0)
    ctrl.torque_share = 1.0  # the take-off's share (set by the tick): one rotor of the pair stops
    thrust, torque = ctrl.compute(state, Reference.hover(np.zeros(3), 0.0), 1e-3)
    assert abs(torque[0]) == pytest.approx(model.arm_length * thrust / 2.0)


# ---- integral actions ----------------------------------------------------------------------------------------

def test_position_integral_is_anti_windup_bounded_and_held_on_the_ground(model):
    ctrl = make(Controller, model, kpi=1.0, integral_limit=0.2)
    state = RigidBodyState(position=np.array([0.05, 0.0, 0.0]))
    ref = Reference.hover(np.zeros(3), 0.0)
    for _ in range(100):
        ctrl.compute(state, ref, 1e-3, grounded=True)
    assert np.all(ctrl.position_integral == 0.0)
    for _ in range(5000):
        ctrl.compute(state, ref, 1e-3)
    assert ctrl.position_integral[0] == pytest.approx(0.2)  # 0.25 m s of error, clamped at 0.2 m s


def test_position_integral_stops_while_the_demand_is_beyond_the_tilt_bound(model):
    """Conditional integration: a 1 m error asks kp x 1 m = more horizontal acceleration than max_tilt allows,
    so the integral does not grow; at 5 cm it does."""
    ctrl = make(Controller, model, kpi=1.0, integral_limit=0.2)
    ref = Reference.hover(np.zeros(3), 0.0)
    far, near = (RigidBodyState(position=np.array([d, 0.0, 0.0])) for d in (1.0, 0.05))
    assert math.hypot(*ctrl.virtual_acceleration(far, ref, (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), None)[:2]) > \
        math.tan(ctrl.config.max_tilt) * GRAVITY
    for _ in range(100):
        ctrl.compute(far, ref, 1e-3)
    assert np.all(ctrl.position_integral == 0.0)
    for _ in range(100):
        ctrl.compute(near, ref, 1e-3)
    assert ctrl.position_integral[0] == pytest.approx(0.005)  # 0.1 s at 5 cm


def test_integral_action_enters_the_demand(model):
    ctrl = make(Controller, model, kpi=2.0)
    ctrl.position_integral[:] = (0.1, 0.0, 0.0)
    mu = ctrl.virtual_acceleration(None, Reference(), np.zeros(3), np.zeros(3), None)
    np.testing.assert_allclose(mu, [-0.2, 0.0, 0.0])


# ---- torque laws against the rigid-body dynamics -------------------------------------------------------------

def euler_acceleration(inertia, kin, torque):
    """eta_ddot of a rigid body: omega_dot = I^-1 (tau - omega x I omega), eta_ddot = Q^-1 (omega_dot - Q_dot
    eta_dot)."""
    omega = kin.omega
    omega_dot = np.linalg.solve(inertia, torque - cross(omega, inertia @ omega))
    return np.linalg.solve(kin.q, omega_dot - kin.q_dot @ kin.euler_rate)


STATES = [((0.1, -0.2, 0.3), (0.4, -0.3, 0.2)), ((-0.3, 0.25, -2.0), (-1.0, 0.5, 1.5)), ((0.0, 0.0, 0.0), (0, 0, 0))]


@pytest.mark.parametrize('euler, omega', STATES)
def test_hierarchical_torque_imposes_the_virtual_torque(euler, omega, model):
    """Eq. (3.6) linearises: with the model's own inertia, eta_ddot = tau_tilde of Eq. (3.5)."""
    ctrl = make(Controller, model, ko=50.0, kod=8.0)
    kin = AttitudeKinematics(np.array(euler), np.array(omega))
    e, ed = np.array([0.05, -0.02, 0.1]), np.array([0.3, 0.1, -0.2])
    eta_d_ddot = np.array([1.0, -2.0, 0.5])
    torque = ctrl.torque(None, kin, e, ed, np.zeros(3), eta_d_ddot)
    np.testing.assert_allclose(euler_acceleration(ctrl.inertia, kin, torque), eta_d_ddot - 50.0 * e - 8.0 * ed,
                               atol=1e-9)


@pytest.mark.parametrize('euler, omega', STATES)
def test_passivity_torque_gives_the_error_dynamics_of_eq_3_10(euler, omega, model):
    """With M = Q^T I Q and C = Q^T (I Q_dot - S(I omega) Q): M nu_dot + C nu + D_O nu + K_O e = 0 (no estimate),
    where nu = eta_dot - eta_r_dot is the report's nu_eta."""
    ko, kod, v = 2.0, 0.5, 10.0
    ctrl = make(PController, model, ko=ko, kod=kod, v=v, estimator=False)
    kin = AttitudeKinematics(np.array(euler), np.array(omega))
    eta_d_dot, eta_d_ddot = np.array([0.2, -0.1, 0.3]), np.array([1.0, 0.5, -0.4])
    e = np.array([0.05, -0.03, 0.08])
    ed = kin.euler_rate - eta_d_dot
    torque = ctrl.torque(None, kin, e, ed, eta_d_dot, eta_d_ddot)
    eta_ddot = euler_acceleration(ctrl.inertia, kin, torque)
    inertia, q = ctrl.inertia, kin.q
    m = q.T @ inertia @ q
    c = q.T @ (inertia @ kin.q_dot - skew(inertia @ kin.omega) @ q)
    nu = ed + v * e
    nu_dot = (eta_ddot - eta_d_ddot) + v * ed
    np.testing.assert_allclose(m @ nu_dot + c @ nu + kod * nu + ko * e, 0.0, atol=1e-9)


def skew(a):
    return np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])


def test_coriolis_factorisation_satisfies_m_dot_equals_c_plus_c_transpose():
    inertia = load_vehicle().inertia
    euler, omega = np.array([0.2, -0.4, 1.0]), np.array([0.5, -0.7, 0.3])
    kin = AttitudeKinematics(euler, omega)
    h = 1e-6
    m = [q_matrix(*(euler[:2] + s * h * kin.euler_rate[:2])).T @ inertia @ q_matrix(*(euler[:2] + s * h *
                                                                                     kin.euler_rate[:2]))
         for s in (-1, 1)]
    m_dot = (m[1] - m[0]) / (2 * h)
    c = kin.q.T @ (inertia @ kin.q_dot - skew(inertia @ omega) @ kin.q)
    np.testing.assert_allclose(m_dot, c + c.T, atol=1e-7)


def test_q_dot_is_the_time_derivative_of_q():
    roll, pitch, rr, pr, h = 0.3, -0.5, 0.7, -1.1, 1e-6
    numeric = (q_matrix(roll + h * rr, pitch + h * pr) - q_matrix(roll - h * rr, pitch - h * pr)) / (2 * h)
    np.testing.assert_allclose(q_dot(roll, pitch, rr, pr), numeric, atol=1e-8)


def test_q_matches_frames_euler_rate_matrix():
    np.testing.assert_allclose(q_matrix(0.3, -0.2), frames.euler_rate_matrix(0.3, -0.2), atol=1e-15)


@pytest.mark.parametrize('cls', [Controller, PController])
def test_landed_the_tilt_demand_goes_to_level_at_level_rate(model, cls):
    """Landed (``level``), the demand from a 0.14 rad roll into the wind falls by level_rate x dt per step
    to zero, not at once: the vehicle pivots down onto its other feet slowly."""
    ctrl = make(cls, model, level_rate=0.5, estimator=False)
    state = RigidBodyState(position=np.zeros(3))
    ref = Reference.hover(np.array([0.0, -0.014, 0.0]), 0.0)  # west of the vehicle: a roll demand
    ctrl.compute(state, ref, 1e-3)
    roll0 = ctrl.tilt_demand[0]
    assert -0.6 < roll0 < -0.1  # not at max_tilt
    ctrl.level = True
    rolls = []
    for _ in range(800):
        ctrl.compute(state, ref, 1e-3)
        rolls.append(ctrl.tilt_demand[0])
    rolls = np.array(rolls)
    np.testing.assert_allclose(np.diff(rolls[rolls < 0.0]), 0.5e-3, rtol=1e-9)
    assert rolls[0] == pytest.approx(roll0 + 0.5e-3) and rolls[-1] == 0.0
    assert np.flatnonzero(rolls == 0.0)[0] == int(math.ceil(-roll0 / 0.5e-3)) - 1


def test_on_its_feet_the_vertical_integral_learns_at_takeoff_kpi_and_the_horizontal_one_is_held(model):
    """Controller._learn_weight: standing at take-off, kpi x integral_z grows at takeoff_kpi x e_z; nothing is
    integrated horizontally (friction, not the wind, holds the vehicle there)."""
    ctrl = make(Controller, model, kpi=10.0, takeoff_kpi=1000.0, integral_limit=0.5)
    state = RigidBodyState(position=np.array([0.01, 0.0, 0.002]))  # 2 mm below its reference (NED), 1 cm aside
    ref = Reference.hover(np.zeros(3), 0.0)
    ctrl.on_feet = True
    for _ in range(100):
        ctrl.compute(state, ref, 1e-3)
    assert ctrl.position_integral[:2].tolist() == [0.0, 0.0]
    assert ctrl.config.kpi * ctrl.position_integral[2] == pytest.approx(1000.0 * 0.002 * 0.1)
    ctrl.on_feet = False
    for _ in range(100):
        ctrl.compute(state, ref, 1e-3)
    assert ctrl.position_integral[0] == pytest.approx(0.01 * 0.1)  # airborne: both at kpi


def test_on_its_feet_the_passivity_estimate_learns_the_weight_at_takeoff_kpi(model):
    """PController._learn_weight: standing at take-off below its reference, the estimate's vertical force
    grows by m takeoff_kpi e_z per second beyond what Eq. (3.8) learns alone (same states and commands); not
    without takeoff_kpi, and not while grounded."""
    state = RigidBodyState(position=np.array([0.0, 0.0, 0.002]))  # 2 mm below its reference (NED)
    ref = Reference.hover(np.zeros(3), 0.0)

    def estimate_z(on_feet, takeoff_kpi, grounded=False):
        ctrl = make(PController, model, takeoff_kpi=takeoff_kpi, c0=1e-6)  # Eq. (3.8) barely moves alone
        ctrl.on_feet = on_feet
        for _ in range(100):
            ctrl.compute(state, ref, 1e-3, grounded=grounded)
        return ctrl.raw_estimate[2]

    learnt = estimate_z(True, 1000.0) - estimate_z(False, 1000.0)
    assert learnt == pytest.approx(model.mass * 1000.0 * 0.002 * 0.1, rel=1e-3)
    assert estimate_z(True, 0.0) == estimate_z(False, 0.0)
    assert estimate_z(True, 1000.0, grounded=True) == 0.0


def test_pivoted_on_a_foot_before_lift_off_passivity_learns_the_weight_upwards_only(model):
    """LEARNS_ON_A_FOOT: PController's estimate goes on learning the weight while pivoted on a foot, from a height
    error below the reference only (the pivot lifts the centre, the thrust does not); the Controller's integral
    is untouched by the flag."""
    ref = Reference.hover(np.zeros(3), 0.0)
    below, above = (RigidBodyState(position=np.array([0.0, 0.0, dz])) for dz in (0.002, -0.002))  # NED

    def learnt(law, state, pivoting):
        ctrl = make(law, model, takeoff_kpi=1000.0, c0=1e-6, kpi=10.0 if law is Controller else 0.0)
        ctrl.pivoting = pivoting
        for _ in range(100):
            ctrl.compute(state, ref, 1e-3)
        return ctrl.raw_estimate[2] if law is PController else ctrl.position_integral.tolist()

    assert learnt(PController, below, True) - learnt(PController, below, False) == \
        pytest.approx(model.mass * 1000.0 * 0.002 * 0.1, rel=1e-3)
    assert learnt(PController, above, True) == learnt(PController, above, False)
    assert learnt(Controller, below, True) == learnt(Controller, below, False)


def test_the_speed_a_large_error_asks_is_bounded_by_max_approach_speed(model):
    """Eq. (3.1) read as kpd (e_v + (kp / kpd) e): with max_approach_speed the horizontal (kp / kpd) |e| is at
    most that speed; a small error is untouched."""
    kin = None
    ref = Reference.hover(np.zeros(3), 0.0)
    bounded = make(Controller, model, kp=40.0, kpd=10.0, max_approach_speed=0.5)
    free = make(Controller, model, kp=40.0, kpd=10.0)
    state = RigidBodyState()
    far = bounded.virtual_acceleration(state, ref, (1.0, 0.0, 0.1), (0.0, 0.0, 0.0), kin)
    assert far == pytest.approx((-10.0 * 0.5, 0.0, -40.0 * 0.1))  # 4 m/s asked, 0.5 m/s given; z untouched
    near = (0.01, -0.02, 0.0)
    assert bounded.virtual_acceleration(state, ref, near, (0.1, 0.0, 0.0), kin) == \
        free.virtual_acceleration(state, ref, near, (0.1, 0.0, 0.0), kin)
