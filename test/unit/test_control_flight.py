"""Flight phases, trajectory sampling by cumulative sample times, jump-free replacement, failsafe watchdog."""
import math

import numpy as np
import pytest

from quad_control.control.config import ControllerConfig
from quad_control.control.flight import FlightManager, Phase, TrajectoryError
from quad_control.control.reference import BLEND_SPEED, Reference, TrajectorySampler
from quad_control.control.waypoints import PEAK_ACCELERATION, PEAK_SPEED, waypoint_trajectory
from quad_control.planning.trajectory import TrajectoryArrays
from quad_control.state import RigidBodyState


def line(n=5, dt=0.1, z=-1.0, start=0.0, yaw=None):
    """n points 1 m apart along x (world NED) at height -z, sample time dt (derivatives left zero)."""
    x = start + np.arange(n, dtype=float)
    times = np.full(n, dt)
    times[0] = 0.0
    return TrajectoryArrays(dt=times, position=np.column_stack([x, np.zeros(n), np.full(n, z)]),
                            yaw=np.zeros(n) if yaw is None else np.asarray(yaw, dtype=float),
                            velocity=np.zeros((n, 3)), yaw_rate=np.zeros(n),
                            acceleration=np.zeros((n, 3)), yaw_acceleration=np.zeros(n))


def rest(position=(0.0, 0.0, -1.0), yaw=0.0, velocity=(0.0, 0.0, 0.0)):
    from quad_control.frames import euler_to_rotation
    return RigidBodyState(position=np.array(position, dtype=float), velocity=np.array(velocity, dtype=float),
                          rotation=euler_to_rotation(0.0, 0.0, yaw))


# ---- sampling --------------------------------------------------------------------------------------------

def test_points_are_due_at_the_cumulative_sample_times():
    traj = line()
    traj.dt[:] = (0.0, 0.1, 0.2, 0.05, 0.3)  # variable sample times (the planner's)
    sampler = TrajectorySampler(traj, start_time=10.0)
    for k, due in enumerate(np.cumsum(traj.dt)):
        assert sampler.sample(10.0 + due).position[0] == pytest.approx(k)
    # Half-way between points 2 (due 0.3 s) and 3 (due 0.35 s): linear interpolation.
    assert sampler.sample(10.325).position[0] == pytest.approx(2.5)


def test_before_the_start_and_after_the_end_the_end_points_hold():
    sampler = TrajectorySampler(line(), start_time=1.0)
    assert sampler.sample(0.0).position[0] == 0.0
    assert sampler.sample(100.0).position[0] == 4.0
    assert not sampler.finished(1.39) and sampler.finished(1.4)


def test_sampling_backwards_and_with_jumps_finds_the_right_point():
    sampler = TrajectorySampler(line(n=200, dt=0.01), start_time=0.0)
    for t in (0.5, 1.2, 0.3, 1.99, 0.0):
        assert sampler.sample(t).position[0] == pytest.approx(t * 100.0)


def test_yaw_is_interpolated_the_short_way_through_pi():
    traj = line(n=2, yaw=[math.pi - 0.1, -math.pi + 0.1])
    ref = TrajectorySampler(traj, 0.0).sample(0.05)
    assert abs(ref.yaw) == pytest.approx(math.pi, abs=1e-9)


def test_replacement_starts_at_the_tracked_point_without_a_jump():
    previous = Reference(position=np.array([0.5, 0.2, -1.1]), velocity=np.array([0.1, -0.1, 0.0]),
                         acceleration=np.array([0.2, 0.0, 0.1]), yaw=3.0, yaw_rate=0.1)
    new = line(n=300, dt=0.01, z=-1.0)
    new.position[:, 0] = 0.0  # a hover point: any motion of the reference is the blend's
    new.yaw[:] = -3.0  # 0.283 rad away through +-pi
    sampler = TrajectorySampler(new, start_time=5.0, previous=previous, blend_time=2.0)
    ref = sampler.sample(5.0)
    np.testing.assert_allclose(ref.position, previous.position, atol=1e-12)
    np.testing.assert_allclose(ref.velocity, previous.velocity, atol=1e-12)
    np.testing.assert_allclose(ref.acceleration, previous.acceleration, atol=1e-12)
    assert ref.yaw == pytest.approx(3.0) and ref.yaw_rate == pytest.approx(0.1)
    # Continuous as time goes on: no step larger than the blend's speed allows in 1 ms.
    # 0.54 m offset: the blend lasts 1.875 * 0.54 / 0.3 = 3.4 s (more than blend_time).
    assert sampler.end_time - 5.0 == pytest.approx(PEAK_SPEED * np.linalg.norm([0.5, 0.2, 0.1]) / BLEND_SPEED)
    positions = np.array([sampler.sample(5.0 + k * 1e-3).position.copy() for k in range(3500)])
    assert np.max(np.linalg.norm(np.diff(positions, axis=0), axis=1)) < 0.4e-3  # < 0.4 m/s, no jump
    # After the blend the new trajectory itself.
    late = sampler.sample(sampler.end_time)
    np.testing.assert_allclose(late.position, new.position[-1], atol=1e-12)
    assert late.yaw == pytest.approx(-3.0)


def test_a_large_offset_is_blended_no_faster_than_the_planner_speed():
    previous = Reference.hover([5.0, 0.0, -1.0], 0.0)
    sampler = TrajectorySampler(line(n=1), 0.0, previous=previous, blend_time=2.0)
    speeds = [np.linalg.norm(sampler.sample(t).velocity) for t in np.linspace(0, sampler.end_time, 500)]
    assert max(speeds) == pytest.approx(BLEND_SPEED, rel=0.01)


@pytest.mark.parametrize('bad', ['empty', 'nan', 'negative'])
def test_bad_trajectories_are_refused_and_the_current_one_kept(bad):
    flight = FlightManager(ControllerConfig())
    flight.set_trajectory(line())
    flight.step(rest(), 0.0)
    traj = TrajectoryArrays.empty() if bad == 'empty' else line()
    if bad == 'nan':
        traj.position[2, 1] = np.nan
    if bad == 'negative':
        traj.dt[2] = -0.1
    with pytest.raises(TrajectoryError, match='refused'):
        flight.set_trajectory(traj)
    assert flight.step(rest(), 0.2).position[0] == pytest.approx(2.0)


# ---- phases ----------------------------------------------------------------------------------------------

def ground_state(z=-0.03, vz=0.0):
    return rest(position=(0.0, 0.0, z), velocity=(0.0, 0.0, vz))


def test_waits_with_motors_off_until_a_trajectory_arrives():
    flight = FlightManager(ControllerConfig())
    assert flight.step(ground_state(), 0.0) is None and flight.phase is Phase.WAITING
    flight.set_trajectory(line(z=-0.03))
    assert flight.step(ground_state(), 0.1) is not None
    assert flight.phase is Phase.TRACKING and flight.restarted
    assert flight.ground_z == pytest.approx(-0.03)


def test_hovers_at_the_last_point_without_landing():
    flight = FlightManager(ControllerConfig(landing=False))
    flight.set_trajectory(line())
    flight.step(rest(), 0.0)
    ref = flight.step(rest(), 10.0)
    assert flight.phase is Phase.HOVERING
    np.testing.assert_allclose(ref.position, [4.0, 0.0, -1.0])
    assert np.all(ref.velocity == 0.0)


def test_lands_and_switches_the_motors_off_on_the_ground():
    cfg = ControllerConfig(landing=True, landing_speed=0.2, landing_acceleration=0.5, touchdown_time=0.05)
    flight = FlightManager(cfg)
    flight.set_trajectory(line(n=1, z=-1.0))
    flight.step(ground_state(), 0.0)  # take-off from the ground at z = -0.03
    # The 0.97 m offset from the ground pose is blended out at 0.3 m/s peak: 1.875 * 0.97 / 0.3 = 6.06 s.
    flight.step(rest(position=(0.0, 0.0, -1.0)), 6.0)
    assert flight.phase is Phase.TRACKING
    flight.step(rest(position=(0.0, 0.0, -1.0)), 7.0)
    assert flight.phase is Phase.LANDING
    # Descent: 0.2 m/s reached after 0.4 s, so 1.6 s later 0.04 + 0.32 m below the held point.
    ref = flight.step(rest(position=(0.0, 0.0, -0.64), velocity=(0, 0, 0.2)), 9.0)
    assert ref.position[2] == pytest.approx(-1.0 + 0.04 + 0.2 * 1.6)
    assert ref.velocity[2] == pytest.approx(0.2)
    # On the ground, vertically at rest, the thrust below what holds it: touchdown. The reference presses at
    # most LANDING_LEAD below the vehicle ...
    flight.thrust, flight.hover_thrust = 6.0, 7.0
    ref = flight.step(ground_state(), 14.0)
    assert ref.position[2] == pytest.approx(-0.03 + FlightManager.LANDING_LEAD)
    assert flight.phase is Phase.LANDED
    # ... the motors spin down from the touchdown's thrust over touchdown_time ...
    assert flight.spin_down_thrust(14.025) == pytest.approx(3.0)
    assert flight.step(ground_state(), 14.04) is not None and flight.phase is Phase.LANDED
    # ... and are off after it.
    assert flight.step(ground_state(), 14.06) is None
    assert flight.phase is Phase.MOTORS_OFF


def test_landed_tilted_on_one_foot_the_motors_spin_down_only_once_level():
    """A vehicle that touched with one foot, tilted 0.14 rad: the touchdown's thrust is held while it levels,
    then ramped over touchdown_time; one that never levels spins down after max_tilt / level_rate."""
    from quad_control.frames import euler_to_rotation
    cfg = ControllerConfig(landing=True, touchdown_time=0.1, level_rate=0.5, level_tolerance=0.02)
    for levels in (True, False):
        flight = FlightManager(cfg)
        flight.set_trajectory(line(n=1, z=-1.0))
        flight.step(ground_state(), 0.0)
        flight.step(rest(position=(0.0, 0.0, -1.0)), 7.0)
        tilted = ground_state(z=-0.05)
        tilted.rotation = euler_to_rotation(-0.14, 0.0, 0.0)
        flight.thrust, flight.hover_thrust = 5.0, 7.0
        flight.step(tilted, 14.0)
        assert flight.phase is Phase.LANDED
        flight.step(tilted, 14.2)
        assert flight.spin_down_thrust(14.25) == 5.0  # held while tilted
        if levels:
            flight.step(ground_state(), 14.3)
            assert flight.spin_down_thrust(14.35) == pytest.approx(2.5)
            assert flight.step(ground_state(), 14.41) is None
        else:
            flight.step(tilted, 14.0 + 0.6 / 0.5 - 0.01)
            assert flight.spin_down_thrust(15.2) == 5.0
            flight.step(tilted, 14.0 + 0.6 / 0.5)
            assert flight.spin_down_thrust(15.25) == pytest.approx(2.5)
            assert flight.step(tilted, 15.31) is None
        assert flight.phase is Phase.MOTORS_OFF


def test_no_touchdown_while_the_thrust_still_carries_the_vehicle():
    """A foot on the ground, tilted 0.14 rad (centre 2 cm up), vertically still and not sliding, but
    commanding the hover thrust or more (the thrust still holds the vehicle up): not landed."""
    from quad_control.frames import euler_to_rotation
    flight = FlightManager(ControllerConfig(landing=True))
    flight.set_trajectory(line(n=1, z=-0.5))
    flight.step(ground_state(), 0.0)
    flight.step(rest(position=(0, 0, -0.5)), 8.0)
    flight.thrust, flight.hover_thrust = 7.2, 7.0
    edge = ground_state(z=-0.03 - 0.0165)
    edge.rotation = euler_to_rotation(0.14, 0.0, 0.0)
    assert flight.foot_down(edge)
    for k in range(100):
        flight.step(edge, 20.0 + 0.01 * k)
        assert flight.phase is Phase.LANDING
    flight.thrust = 6.9
    flight.step(ground_state(), 21.0)
    assert flight.phase is Phase.LANDED


def test_a_moving_vehicle_near_the_ground_is_not_landed():
    flight = FlightManager(ControllerConfig(landing=True))
    flight.set_trajectory(line(n=1, z=-0.5))
    flight.step(ground_state(), 0.0)
    flight.step(rest(position=(0, 0, -0.5)), 8.0)
    for k in range(100):
        flight.step(ground_state(z=-0.035, vz=0.2), 20.0 + 0.01 * k)  # still descending fast
    assert flight.phase is Phase.LANDING


def test_grounded_only_near_the_take_off_ground():
    flight = FlightManager(ControllerConfig(ground_clearance=0.01))
    flight.set_trajectory(line(z=-0.03))
    flight.step(ground_state(), 0.0)
    assert flight.grounded(ground_state(-0.035)) and not flight.grounded(ground_state(-0.05))


def test_replacing_in_flight_continues_from_the_tracked_point():
    flight = FlightManager(ControllerConfig(landing=False))
    flight.set_trajectory(line(n=50, dt=0.1))
    flight.step(rest(), 0.0)
    before = flight.step(rest(), 2.0).copy()
    flight.set_trajectory(line(n=50, dt=0.1, start=10.0, z=-2.0))
    after = flight.step(rest(), 2.0)
    assert not flight.restarted
    np.testing.assert_allclose(after.position, before.position, atol=1e-12)


def test_waypoint_trajectory_respects_its_limits():
    poses = [(0, 0, 0, 0), (0, 0, -1, 0), (3, 1, -1, 1.5), (3, 1, -0.05, 1.5)]
    traj = waypoint_trajectory(poses, dt=0.01, max_speed=0.3, max_acceleration=2.0, max_yaw_rate=0.5,
                               steady_times=[1, 1, 1, 1])
    assert np.max(np.linalg.norm(traj.velocity, axis=1)) <= 0.3 + 1e-9
    assert np.max(np.linalg.norm(traj.acceleration, axis=1)) <= 2.0 + 1e-9
    assert np.max(np.abs(traj.yaw_rate)) <= 0.5 + 1e-9
    np.testing.assert_allclose(traj.position[-1], poses[-1][:3])
    # The 3.16 m leg is speed-limited: 1.875 d / 0.3 m/s.
    assert PEAK_SPEED * math.hypot(3, 1) / 0.3 > math.sqrt(PEAK_ACCELERATION * math.hypot(3, 1) / 2.0)


# ---- failsafe watchdog -----------------------------------------------------------------------------------

def test_odometry_timeout_triggers_only_in_flight_and_clears_on_return():
    flight = FlightManager(ControllerConfig(odom_timeout=0.5))
    flight.note_odometry(100.0)
    assert not flight.odometry_lost(101.0)  # waiting: motors are off anyway
    flight.set_trajectory(line())
    flight.step(rest(), 0.0)
    assert not flight.odometry_lost(100.4)
    assert flight.odometry_lost(100.6)
    flight.note_odometry(100.7)
    assert not flight.odometry_lost(100.8)


def test_a_flight_started_later_samples_the_same_references_bit_for_bit():
    """Times are stamps in float seconds: a trajectory arriving 1.046 s into the simulation must be flown exactly
    as one arriving at t = 0 (the mission's determinism does not depend on when the planner answers)."""
    traj = waypoint_trajectory([(0.0, 0.0, 0.0, 0.0), (0.0, 0.0, -1.0, 1.0), (2.0, 0.5, -1.0, 0.0)],
                               steady_times=[0.5, 0.5, 0.5])
    runs = []
    for start_ns in (0, 1_046_000_000):
        flight = FlightManager(ControllerConfig())
        flight.set_trajectory(traj)
        refs = []
        for k in range(6000):
            ref = flight.step(rest(position=(0.0, 0.0, -0.5)), (start_ns + 1_000_000 * k) / 1e9)
            refs.append(None if ref is None else (*ref.position, *ref.velocity, *ref.acceleration, ref.yaw))
        runs.append(refs)
    assert runs[0] == runs[1]


def _landing(config=None):
    flight = FlightManager(config or ControllerConfig(landing=True))
    flight.set_trajectory(line(n=1, z=-0.5))
    flight.step(ground_state(), 0.0)
    flight.step(rest(position=(0, 0, -0.5)), 8.0)
    assert flight.phase is Phase.LANDING
    return flight


def test_the_lowest_foot_follows_the_tilt():
    """Feet at (+-0.12, +-0.12), 3 cm below the centre: rolled 0.14 rad, the lowest is 0.12 sin(0.14) -
    0.03 (1 - cos(0.14)) = 16.5 mm below where it rests, so a centre 16 mm up has it 0.5 mm above the ground
    (within FOOT_CLEARANCE), and 19 mm up 3 mm above (not)."""
    from quad_control.frames import euler_to_rotation
    flight = _landing()
    state = ground_state(z=-0.03 - 0.016)
    state.rotation = euler_to_rotation(0.14, 0.0, 0.0)
    assert flight.foot_down(state)
    state.position[2] = -0.03 - 0.019
    assert not flight.foot_down(state)
    assert flight.foot_down(ground_state()) and not flight.foot_down(ground_state(z=-0.033))


def test_touchdown_tilted_into_the_wind_compares_the_thrust_s_vertical_share():
    """Pressing (the reference runs LANDING_LEAD ahead) with 7.3 N tilted 0.28 rad into a 2 N wind: the
    magnitude exceeds the 7.0 N hover thrust, its vertical share 7.3 cos(0.28) = 7.02 N does not ... when the
    ground carries a part of the weight (7.2 N: 6.92 N)."""
    from quad_control.frames import euler_to_rotation
    for thrust, landed in ((7.3, False), (7.2, True)):
        flight = _landing()
        state = rest(position=(0.0, 0.0, -0.3))
        state.rotation = euler_to_rotation(0.28, 0.0, 0.0)
        flight.thrust, flight.hover_thrust = thrust, 7.0
        for k in range(300):  # the reference overtakes the still vehicle: pressing
            flight.step(state, 8.01 + 0.01 * k)
        assert (flight.phase is not Phase.LANDING) is landed


def test_touchdown_when_a_foot_down_is_dragged_or_the_vehicle_is_level_on_its_feet():
    """A foot on the ground sliding at 0.1 m/s (> touchdown_speed), or level on the feet: landed at once,
    even at more than the hover thrust (the thrust demanded against the slide)."""
    from quad_control.frames import euler_to_rotation
    dragged = rest(position=(0.0, 0.0, -0.03 - 0.016), velocity=(0.1, 0.0, 0.0))
    dragged.rotation = euler_to_rotation(0.14, 0.0, 0.0)
    for state in (dragged, ground_state()):
        flight = _landing()
        flight.thrust, flight.hover_thrust = 7.5, 7.0
        flight.step(state, 8.01)
        assert flight.phase is Phase.LANDED


def test_landed_the_thrust_is_bounded_by_what_friction_holds_in_the_wind():
    """Touchdown at 7.28 N tilted 0.28 rad (2.0 N against the wind), hover thrust 7 N, friction counted 0.5:
    level, friction holds 0.5 (7 - u) >= 2.0, i.e. u <= 3.0 N; at the touchdown's tilt, the touchdown's
    thrust. Sliding, the vehicle gets the bound, and the reference's downward acceleration brings the law's
    thrust to it: g (1 - 3/7); held by its feet, it levels at the touchdown's thrust, acceleration 0."""
    from quad_control.frames import euler_to_rotation
    from quad_control.vehicle import GRAVITY
    flight = _landing(ControllerConfig(landing=True, level_tolerance=0.02, touchdown_time=0.1))
    tilt = 0.28
    state = rest(position=(0.0, 0.0, -0.03 - 0.12 * math.sin(tilt)), velocity=(0.1, 0.0, 0.0))
    state.rotation = euler_to_rotation(tilt, 0.0, 0.0)
    flight.thrust, flight.hover_thrust = 2.0 / math.sin(tilt), 7.0
    flight.step(state, 8.01)
    assert flight.phase is Phase.LANDED
    assert flight.held_thrust(tilt) == pytest.approx(2.0 / math.sin(tilt))
    assert flight.held_thrust(0.0) == pytest.approx(3.0)
    assert flight.held_thrust(0.1) == pytest.approx(1.5 / (0.5 * math.cos(0.1) - math.sin(0.1)))
    sliding_level = rest(position=(0.0, 0.0, -0.03), velocity=(0.1, 0.0, 0.0))
    ref = flight.step(sliding_level, 8.02)  # level, still sliding: the spin-down starts from the bound
    assert flight.spin_down_thrust(8.02) == pytest.approx(3.0)
    assert flight.spin_down_thrust(8.07) == pytest.approx(1.5)
    assert ref.acceleration[2] == pytest.approx(GRAVITY * (1.0 - 3.0 / 7.0))
    flight = _landing(ControllerConfig(landing=True, level_tolerance=0.02, touchdown_time=0.1))
    flight.thrust, flight.hover_thrust = 2.0 / math.sin(tilt), 7.0
    flight.step(state, 8.01)
    held = rest(position=state.position, velocity=(0.0, 0.0, 0.0))
    held.rotation = state.rotation
    ref = flight.step(held, 8.02)
    assert flight.phase is Phase.LANDED and flight.spin_down_thrust(8.02) == pytest.approx(2.0 / math.sin(tilt))
    assert ref.acceleration[2] == 0.0
    # A wind friction cannot hold (0.5 x 7 N <= 4 N): no thrust.
    flight = _landing()
    flight.thrust, flight.hover_thrust = 4.0 / math.sin(tilt), 7.0
    flight.step(state, 8.01)
    assert flight.held_thrust(0.0) == 0.0
