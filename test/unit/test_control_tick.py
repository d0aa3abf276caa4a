"""The control tick shared by the controller nodes and the in-process loop: period from the stamps, phases,
controller reset at a take-off, grounded hold, failsafe of lost odometry."""
import numpy as np
import pytest

from quad_control.control.config import ControllerConfig
from quad_control.control.flight import Phase, TrajectoryError
from quad_control.control.hierarchical import TORQUE_SHARE
from quad_control.control.tick import MAX_PERIOD, ControlTick, Notice
from quad_control.frames import euler_to_rotation
from quad_control.planning.trajectory import TrajectoryArrays
from quad_control.state import RigidBodyState

HOVER_THRUST = 6.3


class RecordingLaw:
    """A control law that returns a known command and records what it was given."""

    def __init__(self):
        self.calls, self.resets = [], 0
        self.shares, self.torque_share = [], None

    def compute(self, state, ref, dt, grounded=False):
        self.calls.append((dt, grounded, ref.position.copy()))
        self.shares.append(self.torque_share)
        return HOVER_THRUST, np.array([0.1, -0.2, 0.3])

    def reset(self):
        self.resets += 1

    def hover_thrust(self):
        return HOVER_THRUST


def climb(n=11, dt=0.1, top=-1.0):
    """From the ground (z = 0) straight up to -top [m] over (n - 1) dt seconds, yaw 0 (world NED)."""
    times = np.full(n, dt)
    times[0] = 0.0
    z = np.linspace(0.0, top, n)
    return TrajectoryArrays(dt=times, position=np.column_stack([np.zeros(n), np.zeros(n), z]), yaw=np.zeros(n),
                            velocity=np.zeros((n, 3)), yaw_rate=np.zeros(n), acceleration=np.zeros((n, 3)),
                            yaw_acceleration=np.zeros(n))


def at(z, vz=0.0):
    return RigidBodyState(position=np.array([0.0, 0.0, z]), velocity=np.array([0.0, 0.0, vz]),
                          rotation=euler_to_rotation(0.0, 0.0, 0.0))


def test_waiting_without_a_trajectory_is_motors_off_without_calling_the_law():
    law = RecordingLaw()
    tick = ControlTick(law, ControllerConfig())
    out = tick.step(at(0.0), 0.0)
    assert (out.thrust, tuple(out.torque), out.reference, out.phase) == (0.0, (0.0, 0.0, 0.0), None,
                                                                            Phase.WAITING)
    assert not out.phase_changed and law.calls == []


def test_period_is_the_stamp_difference_to_the_nanosecond_else_the_nominal_one():
    law = RecordingLaw()
    tick = ControlTick(law, ControllerConfig(rate=500.0))
    tick.set_trajectory(climb())
    times = [3.0, 3.001, 3.003, 3.003, 2.5, 2.5 + MAX_PERIOD, 2.5 + MAX_PERIOD + 0.2]
    outs = [tick.step(at(0.0), t) for t in times]
    # first tick, 1 ms, 2 ms, a repeated stamp, a backward one, 0.1 s (the longest taken), 0.2 s
    assert [o.dt for o in outs] == [0.002, 0.001, 0.002, 0.002, 0.002, 0.1, 0.002]
    assert [c[0] for c in law.calls] == [o.dt for o in outs]
    assert 3.001 - 3.0 != 1e-3  # as float seconds the difference is not 1 ms; rounded to the nanosecond it is


def test_take_off_resets_the_law_once_and_the_phase_change_is_reported_once():
    law = RecordingLaw()
    tick = ControlTick(law, ControllerConfig(ground_clearance=0.01))
    tick.set_trajectory(climb())
    first = tick.step(at(0.0), 0.0)
    second = tick.step(at(0.0), 0.001)
    assert law.resets == 1
    assert (first.phase, first.phase_changed, second.phase_changed) == (Phase.TRACKING, True, False)
    # Taking off, the law's integrals and estimate run on the ground too (the ground's reaction they follow
    # is, at lift-off, the weight the model misses): not grounded, on the ground or 5 cm up.
    tick.step(at(-0.05), 0.002)
    assert [c[1] for c in law.calls] == [False, False, False]
    assert first.thrust == HOVER_THRUST and first.reference is not None


def test_the_tick_ends_hovering_at_the_last_point_without_landing():
    law = RecordingLaw()
    tick = ControlTick(law, ControllerConfig(landing=False, blend_time=0.1))
    tick.set_trajectory(climb())
    phases = [tick.step(at(-0.5), 1e-3 * k) for k in range(4000)]  # 1.0 s plus the 3.1 s blend of 0.5 m
    changes = [o.phase for o in phases if o.phase_changed]
    assert changes == [Phase.TRACKING, Phase.HOVERING]
    np.testing.assert_allclose(phases[-1].reference.position, [0.0, 0.0, -1.0])


def test_a_bad_trajectory_is_refused_and_the_tick_keeps_waiting():
    tick = ControlTick(RecordingLaw(), ControllerConfig())
    bad = climb()
    bad.position[3, 0] = np.nan
    with pytest.raises(TrajectoryError, match='NaN'):
        tick.set_trajectory(bad)
    assert tick.step(at(0.0), 0.0).phase is Phase.WAITING


def test_failsafe_after_the_odometry_timeout_in_flight_then_resumed():
    cfg = ControllerConfig(odom_timeout=0.5, failsafe_thrust_ratio=0.9)
    tick = ControlTick(RecordingLaw(), cfg)
    assert tick.watch(1000.0) is None  # waiting: no odometry yet, motors off anyway
    assert tick.safe_command().thrust == 0.0  # not flying: the safe command is motors off
    tick.set_trajectory(climb())
    tick.step(at(-0.5), 0.0, wall=100.0)
    assert tick.watch(100.4) is None
    first, again = tick.watch(100.6), tick.watch(100.65)
    assert (first.notice, again.notice) == (Notice.FAILSAFE, Notice.NONE)
    for out in (first, again):
        assert out.thrust == pytest.approx(0.9 * HOVER_THRUST) and tuple(out.torque) == (0.0, 0.0, 0.0)
        assert out.reference is None
    back = tick.step(at(-0.5), 0.001, wall=100.7)
    assert back.notice is Notice.RESUMED and back.thrust == HOVER_THRUST
    assert tick.watch(100.8) is None
    # Without a wall time (the in-process loop) the watchdog is never fed and never fires.
    quiet = ControlTick(RecordingLaw(), cfg)
    quiet.set_trajectory(climb())
    quiet.step(at(-0.5), 0.0)
    assert quiet.watch(1e6) is None


def hold_then_climb(hold=0.3, dt=0.1):
    """At the ground point (z = 0) for ``hold`` [s], then up 1 m (world NED)."""
    n = 11
    times = np.full(n + 1, dt)
    times[0], times[1] = 0.0, hold
    z = np.concatenate([[0.0], np.linspace(0.0, -1.0, n)])
    return TrajectoryArrays(dt=times, position=np.column_stack([np.zeros(n + 1), np.zeros(n + 1), z]),
                            yaw=np.zeros(n + 1), velocity=np.zeros((n + 1, 3)), yaw_rate=np.zeros(n + 1),
                            acceleration=np.zeros((n + 1, 3)), yaw_acceleration=np.zeros(n + 1))


@pytest.mark.parametrize('idle', [True, False])
def test_take_off_idle_holds_the_motors_at_zero_until_the_reference_leaves_the_start(idle):
    """takeoff_idle: on the ground from rest, no thrust (and no torque) while the plan holds the start point;
    the law's command once the climb begins. Without it the law commands from the first tick."""
    law = RecordingLaw()
    tick = ControlTick(law, ControllerConfig(takeoff_idle=idle))
    tick.set_trajectory(hold_then_climb())
    thrusts = [tick.step(at(0.0), k * 1e-3).thrust for k in range(400)]
    begins = next(k for k, th in enumerate(thrusts) if th > 0.0)
    assert begins == (301 if idle else 0)  # the first step after the 0.3 s held at the start
    assert all(th == HOVER_THRUST for th in thrusts[begins:])
    assert len(law.calls) == 400  # the law runs all along (its filters follow the state)
    # Idle, the ground carries the whole weight: the law holds its integrals and estimate, as when landed.
    assert [grounded for _, grounded, _ in law.calls[:begins]] == [True] * begins
    assert not any(grounded for _, grounded, _ in law.calls[begins:])


def test_the_failsafe_keeps_the_motors_off_while_they_idle_before_the_climb():
    """Odometry lost (or unusable) while the motors idle on the ground: motors off, not the slow descent's
    thrust; once the climb has begun, the failsafe's fraction of the hover thrust."""
    law = RecordingLaw()
    config = ControllerConfig(takeoff_idle=True, odom_timeout=0.5)
    tick = ControlTick(law, config)
    tick.set_trajectory(hold_then_climb())
    for k in range(100):
        tick.step(at(0.0), k * 1e-3, wall=k * 1e-3)
    assert tick.phase is Phase.TRACKING
    assert tick.safe_command().thrust == 0.0
    assert tick.watch(10.0).thrust == 0.0
    for k in range(100, 400):
        tick.step(at(0.0), k * 1e-3, wall=10.0 + k * 1e-3)
    assert tick.safe_command().thrust == pytest.approx(config.failsafe_thrust_ratio * HOVER_THRUST)


def test_the_take_off_bounds_the_torque_by_its_share_until_the_lowest_foot_is_2_cm_up():
    """takeoff_torque_share from the first tick of a flight from rest until the lowest foot first rises 2 cm
    above the take-off ground (level: the centre's height); then the flight's share, also near the ground, until
    a foot is down on it again (a landing's contact, within FOOT_CLEARANCE) while the vehicle is tilted beyond
    level_tolerance: landing_torque_share; level on its feet the flight's share again. A flight that does not
    start at rest has the flight's share from its first tick."""
    law = RecordingLaw()
    tick = ControlTick(law, ControllerConfig(takeoff_torque_share=1.0, landing_torque_share=0.75))
    tick.set_trajectory(climb())
    heights = [0.0, 0.01, 0.0199, 0.0201, 0.01, 0.0021, 0.0]
    for k, h in enumerate(heights):
        tick.step(at(-h), k * 1e-3)
    # Rolled 0.1 rad, the lowest foot is 0.12 sin(0.1) - 0.03 (1 - cos(0.1)) = 11.8 mm below the centre's level.
    rolled = euler_to_rotation(0.1, 0.0, 0.0)
    for k, h in enumerate([0.0150, 0.0125], start=len(heights)):
        tick.step(RigidBodyState(position=np.array([0.0, 0.0, -h]), velocity=np.zeros(3), rotation=rolled),
                  k * 1e-3)
    assert law.shares == [1.0, 1.0, 1.0] + [TORQUE_SHARE] * 4 + [TORQUE_SHARE, 0.75]
    moving = RecordingLaw()
    tick = ControlTick(moving, ControllerConfig(takeoff_torque_share=1.0))
    tick.set_trajectory(climb())
    tick.step(at(0.0, vz=-1.0), 0.0)
    assert moving.shares == [TORQUE_SHARE]


def test_before_lift_off_the_tick_says_whether_the_law_stands_or_pivots_on_its_feet():
    """on_feet while the centre is within ground_clearance of the take-off ground; pivoting while it has risen
    but a foot is still down (within FOOT_CLEARANCE) and the lowest foot has not yet been 2 cm up; neither once
    lifted off."""
    law = RecordingLaw()
    tick = ControlTick(law, ControllerConfig(takeoff_idle=False, ground_clearance=0.0005))
    tick.set_trajectory(climb())
    seen = []
    rolled = euler_to_rotation(0.1, 0.0, 0.0)  # the lowest foot 11.8 mm below the centre's level
    for k, (h, rotation) in enumerate([(0.0, np.eye(3)), (0.005, rolled), (0.0115, rolled), (0.005, np.eye(3)),
                                       (0.025, np.eye(3)), (0.011, rolled)]):
        tick.step(RigidBodyState(position=np.array([0.0, 0.0, -h]), velocity=np.zeros(3), rotation=rotation),
                  k * 1e-3)
        seen.append((law.on_feet, law.pivoting))
    assert seen == [(True, False), (False, True), (False, True), (False, False), (False, False), (False, False)]
