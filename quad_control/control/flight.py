"""Flight phases of the controller nodes (report section 3.3; topics in docs/ROS_API.md), with injected clocks.

waiting -> tracking (a trajectory and odometry are there) -> hovering at the last point, or, with
``landing``, landing -> landed (touchdown: the motors spin down) -> motors off. A trajectory received in any
phase replaces
the current one from the point being tracked (or from the vehicle's state when it was not flying) without a
jump (:class:`~quad_control.control.reference.TrajectorySampler`). The failsafe watchdog compares the wall time
of the last odometry with the caller's wall clock. Heights are measured upward from the ground the vehicle
rested on when it started (world NED: height = z_ground - z).

Landing: the descent ends at touchdown, detected from the state, not a timer, at vertical speed below
``touchdown_speed`` and with the ground carrying the vehicle: a landing foot on the take-off ground (the feet's
geometry, :attr:`FlightManager.feet`) while it slides or once level on its feet; or in contact (within
``ground_clearance`` of the take-off ground, or lagging the descending reference by
:attr:`FlightManager.LANDING_LEAD`: something carries it) with the thrust's vertical share below what holds the
vehicle in the air. Then ``landed``: the reference holds, the law levels the vehicle at ``level_rate`` (one
that touched with a foot first, tilted in the wind, pivots down onto the others) at the touchdown's thrust,
lowered while it slides to the thrust at which the feet's friction holds it against the wind it touched down
in (:meth:`FlightManager.held_thrust`); once
level within ``level_tolerance`` (or after ``max_tilt / level_rate``, the longest levelling) the thrust is
ramped to zero over ``touchdown_time``, and ``motors_off``. Under a lowered bound the reference carries the
downward acceleration that brings the law's own thrust to it, so that its torques are bounded by it too.
"""
from __future__ import annotations

import enum
import functools
import math
from typing import TYPE_CHECKING

from quad_control.control.reference import Reference, TrajectorySampler, elapsed
from quad_control.planning.trajectory import TrajectoryArrays
from quad_control.vehicle import GRAVITY, VehicleModel, load_vehicle

if TYPE_CHECKING:
    from quad_control.control.config import ControllerConfig
    from quad_control.state import RigidBodyState


class Phase(enum.Enum):
    """Flight phase; the value is the name published on /hummingbird/controller_state."""

    WAITING = 'waiting'
    TRACKING = 'tracking'
    HOVERING = 'hovering'
    LANDING = 'landing'
    LANDED = 'landed'
    """Touchdown detected: on the ground, the motors spinning down over ``touchdown_time``."""
    MOTORS_OFF = 'motors_off'


FLYING = (Phase.TRACKING, Phase.HOVERING, Phase.LANDING)


class TrajectoryError(ValueError):
    """A trajectory that cannot be flown (empty, NaN, negative sample time); the message says why."""


class FlightManager:
    """Chooses the reference of each control step.

    Parameters
    ----------
    config : ControllerConfig (landing, landing_speed, landing_acceleration, ground_clearance,
        touchdown_speed, touchdown_time, blend_time, odom_timeout).
    vehicle : the model whose landing feet (:attr:`VehicleModel.feet`) the ground phases watch (default:
        :func:`~quad_control.vehicle.load_vehicle`'s).
    """

    LANDING_LEAD = 0.02
    """Most the landing reference runs below the vehicle [m]. A vehicle that lags its descending reference by
    this much has met the ground (in flight it lags by well under a millimetre): it then presses down with
    K_P x this distance instead of winding the error up, and the touchdown is confirmed within
    ``touchdown_time``. Cutting the motors early matters in wind: a vehicle tilted against it touches with a
    rotor tip first and slides downwind while its thrust still carries it."""

    FOOT_CLEARANCE = 0.002
    """Height [m] of the lowest foot above the take-off ground below which a landing vehicle is in contact."""

    LIFT_OFF_HEIGHT = 0.02
    """Height [m] of the lowest landing foot above the take-off ground at which a take-off has left the
    ground (the tick then bounds the torque by the flight's share, not ``takeoff_torque_share``). Pivoted onto its
    upwind feet against a wind, the vehicle keeps its lowest foot on the floor while its centre rises 2-3 cm."""

    GROUND_FRICTION = 0.5
    """Friction coefficient [-] the landed phase counts on between the feet and the ground (the URDF gives 0.8
    on the worlds' floors: worlds/hummingbird/hummingbird.urdf), for the thrust bound while levelling."""

    def __init__(self, config: ControllerConfig, vehicle: VehicleModel | None = None) -> None:
        self.config = config
        self.feet = _foot_bottoms(vehicle) if vehicle is not None else _default_feet()
        """The points the landing feet rest on [m]: each foot sphere's lowest point when level, body FRD about the
        centre of mass, as rows of floats."""
        self._rest_depth = max(foot[2] for foot in self.feet)
        self.phase = Phase.WAITING
        self.sampler: TrajectorySampler | None = None
        self.ground_z: float | None = None
        self.reference = Reference()
        self._pending: TrajectoryArrays | None = None
        # The point held at the end of the trajectory (hovering), from which the landing descends; both are set
        # when the trajectory ends.
        self._hold: Reference | None = None
        self._landing_start = 0.0
        self._at_rest_since: float | None = None
        self._last_odometry_wall: float | None = None
        self.restarted = False
        self.lifted = True
        """The flight has left the ground it started from (its lowest foot rose :attr:`LIFT_OFF_HEIGHT`), or it
        did not start at rest on it."""
        self._touchdown_t = 0.0
        self._spin_down_start: float | None = None
        """When the spin-down began (None while landed and levelling)."""
        self._touchdown_thrust = 0.0
        """The thrust [N] when the touchdown was confirmed."""
        self._spin_down_thrust = 0.0
        """The thrust [N] the spin-down ramps down from."""
        self._level_thrust = 0.0
        """The thrust bound while levelling [N] (:meth:`held_thrust`, never raised again once lowered)."""
        self._weight = 0.0
        """The weight [N] the landed thrust bound counts on (:meth:`held_thrust`)."""
        self._wind = 0.0
        self.thrust = 0.0
        """The last thrust command [N] (set by the caller after each step: touchdown detection)."""
        self.hover_thrust = math.inf
        """The thrust [N] the controller believes holds the vehicle (set by the caller after each step)."""

    # ---- inputs ------------------------------------------------------------------------------------------

    def set_trajectory(self, trajectory: TrajectoryArrays) -> None:
        """Queue a trajectory (TrajectoryArrays, world NED); it starts at the next :meth:`step`.

        Raises :class:`TrajectoryError` (and keeps the current trajectory) when it cannot be flown.
        """
        if len(trajectory) == 0:
            raise TrajectoryError('trajectory refused: it has no points')
        if not trajectory.is_finite():
            raise TrajectoryError('trajectory refused: it holds NaN or infinite values')
        if (trajectory.dt < 0.0).any():
            raise TrajectoryError('trajectory refused: a sample time t is negative')
        self._pending = trajectory

    def note_odometry(self, wall_time: float) -> None:
        """Record the wall time [s] of a valid odometry message (feeds the failsafe watchdog)."""
        self._last_odometry_wall = wall_time

    def odometry_lost(self, wall_time: float) -> bool:
        """True when flying and no valid odometry came for more than ``odom_timeout`` of wall time [s]."""
        last = self._last_odometry_wall
        return self.phase in FLYING and last is not None and wall_time - last > self.config.odom_timeout

    # ---- one step ----------------------------------------------------------------------------------------

    def grounded(self, state: RigidBodyState) -> bool:
        """True when the vehicle is within ``ground_clearance`` of the ground it started from.

        The centre's height, not the lowest foot's (:meth:`foot_height`): the tick holds the estimator and the
        integrals while grounded in the landing, and held from the first foot's touch (the estimate of the
        hover before the contact) a 1 N landing from 45 deg at scale 0.7 touched at 0.30 m/s instead of 0.16.
        """
        return self.ground_z is not None and self.ground_z - state.position[2] < self.config.ground_clearance

    def foot_down(self, state: RigidBodyState) -> bool:
        """True when the lowest landing foot is within :attr:`FOOT_CLEARANCE` of the take-off ground."""
        return self.foot_height(state) < self.FOOT_CLEARANCE

    def landing_contact(self, state: RigidBodyState) -> bool:
        """True when, after lift-off (:attr:`lifted`), a foot is down on the take-off ground again while the
        vehicle is tilted beyond ``level_tolerance`` (:meth:`foot_down`: a landing's contact, before it is level
        on all its feet). The tick then lets the law use ``landing_torque_share``; before lift-off,
        ``takeoff_torque_share``."""
        return self.lifted and self.foot_down(state) and _tilt(state) > self.config.level_tolerance

    def foot_height(self, state: RigidBodyState) -> float:
        """Height [m] of the lowest landing foot above the take-off ground (inf before it is known).

        With the feet resting on the points p (:attr:`feet`, body FRD about the centre; the deepest at depth D
        when level) and the vehicle level on them at ``ground_z``, the lowest foot of a vehicle at height
        h = ground_z - z is ``h + D - max_p (R p)_z`` above the ground (R body FRD -> world NED). The points turn
        with the body: a sphere's true lowest point lies r (1 - cos(tilt)) lower, under 0.5 mm for the
        Hummingbird's 1 cm feet up to 0.3 rad.
        """
        if self.ground_z is None:
            return math.inf
        r = state.rotation
        r20, r21, r22 = float(r[2, 0]), float(r[2, 1]), float(r[2, 2])
        lowest = max(r20 * x + r21 * y + r22 * z for x, y, z in self.feet)
        return self.ground_z - state.position[2] + self._rest_depth - lowest

    def step(self, state: RigidBodyState, t: float) -> Reference | None:
        """The Reference for ``state`` (RigidBodyState) at time ``t`` [s], or None: motors off.

        ``restarted`` is set when this step starts a flight from rest (the controller should be reset).
        """
        self.restarted = False
        if self._pending is not None:
            self._start(self._pending, state, t)
            self._pending = None
        if not self.lifted and self.foot_height(state) > self.LIFT_OFF_HEIGHT:
            self.lifted = True
        if self.phase is Phase.TRACKING:
            sampler = self._sampler()
            sampler.sample(t, out=self.reference)
            if sampler.finished(t):
                self._hold = self.reference.copy()
                self._hold.velocity[:] = 0.0
                self._hold.acceleration[:] = 0.0
                self._hold.yaw_rate = self._hold.yaw_acceleration = 0.0
                self._landing_start = t
                self.phase = Phase.LANDING if self.config.landing else Phase.HOVERING
        if self.phase is Phase.HOVERING:
            return self._held()
        if self.phase is Phase.LANDING:
            return self._landing_reference(state, t)
        if self.phase is Phase.LANDED:
            return self._spinning_down(state, t)
        if self.phase is Phase.TRACKING:
            return self.reference
        return None

    def _start(self, trajectory: TrajectoryArrays, state: RigidBodyState, t: float) -> None:
        from_rest = self.phase not in FLYING
        if not from_rest:
            previous = self.reference.copy() if self.phase is Phase.TRACKING else self._current_reference()
        else:
            previous = Reference.hover(state.position, state.euler[2])
            self.lifted = not self._at_rest(state)
            if not self.lifted:
                self.ground_z = float(state.position[2])
            self.restarted = True
        self.sampler = TrajectorySampler(trajectory, t, previous=previous, blend_time=self.config.blend_time,
                                         from_rest=from_rest)
        self.phase = Phase.TRACKING
        self._at_rest_since = None

    def _current_reference(self) -> Reference:
        return self.reference.copy() if self.phase is Phase.LANDING else self._held().copy()

    def _sampler(self) -> TrajectorySampler:
        """The trajectory being tracked (set by :meth:`_start`, which every tracking phase begins with)."""
        if self.sampler is None:
            raise RuntimeError(f'flight phase {self.phase.value} without a trajectory sampler')
        return self.sampler

    def _held(self) -> Reference:
        """The point held since the trajectory ended (set when tracking ends, before hovering or landing)."""
        if self._hold is None:
            raise RuntimeError(f'flight phase {self.phase.value} without a held point')
        return self._hold

    def _at_rest(self, state: RigidBodyState) -> bool:
        """Speed below ``touchdown_speed``."""
        v = state.velocity
        return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) < self.config.touchdown_speed

    def _landing_reference(self, state: RigidBodyState, t: float) -> Reference | None:
        """Descend from the held point at ``landing_speed`` (reached at ``landing_acceleration``)."""
        c = self.config
        ref = self.reference
        tau = elapsed(t, self._landing_start)
        ramp = c.landing_speed / c.landing_acceleration
        if tau < ramp:
            depth, speed, accel = 0.5 * c.landing_acceleration * tau * tau, c.landing_acceleration * tau, \
                c.landing_acceleration
        else:
            depth, speed, accel = c.landing_speed * (tau - 0.5 * ramp), c.landing_speed, 0.0
        hold = self._held()
        ref.position[:] = hold.position
        ref.velocity[:] = 0.0
        ref.acceleration[:] = 0.0
        ref.yaw, ref.yaw_rate, ref.yaw_acceleration = hold.yaw, 0.0, 0.0
        z = hold.position[2] + depth
        floor = state.position[2] + self.LANDING_LEAD
        if self.ground_z is not None:
            floor = min(floor, self.ground_z + self.LANDING_LEAD)
        pressing = z >= floor
        if pressing:
            z = floor
        else:
            ref.velocity[2], ref.acceleration[2] = speed, accel
        ref.position[2] = z
        # Vertical rest only: on the ground, the wind may still push the vehicle sideways, and waiting for it
        # to stop would let a lightly loaded vehicle slide and tip; spinning down ends that.
        # Touchdown, at vertical rest, when the ground carries the vehicle:
        # - a foot on the take-off ground (by the feet's geometry) while the vehicle slides: in a wind the
        #   upwind foot touches while the centre is still 2 cm up, the ground then drags the vehicle (scale 0.8,
        #   2 N from 225 deg: the roll torque saturated against the foot's reaction, the heading turned 0.4 rad
        #   and the vehicle slid 14 cm before it was level), and only cutting the thrust puts the weight on the
        #   feet;
        # - level on its feet (whatever the thrust: the thrust demanded against a slide, tilted, exceeds the
        #   hover thrust while the ground holds the body level);
        # - grounded or lagging its reference (pressing: any ground) while the thrust's vertical share is below
        #   the weight (its magnitude exceeds the hover thrust by the wind's share even when the ground carries a
        #   part of the weight: the touchdown at 2 N from 225 deg was never confirmed).
        # Otherwise a foot that touches in a wind (carrying nothing yet) waits until the descent presses the
        # vehicle down: cut at once, the vehicle in the air levels and drops 2 cm (0.22-0.26 m/s at 2 N).
        vertical = self.thrust * state.rotation[2, 2]
        foot = self.foot_down(state)
        v = state.velocity
        dragged = foot and math.hypot(v[0], v[1]) > c.touchdown_speed
        on_feet = foot and _tilt(state) <= c.level_tolerance
        in_contact = dragged or on_feet or (self.grounded(state) or pressing) and vertical < self.hover_thrust
        if in_contact and abs(state.velocity[2]) < c.touchdown_speed:
            self.phase = Phase.LANDED
            # The reference holds where the vehicle touched (the descent's speed and acceleration dropped).
            ref.velocity[:] = 0.0
            ref.acceleration[:] = 0.0
            self._touchdown_t = t
            self._touchdown_thrust = self._spin_down_thrust = self._level_thrust = self.thrust
            self._weight = self.hover_thrust
            self._wind = self.thrust * math.sqrt(max(0.0, 1.0 - state.rotation[2, 2] ** 2))
            self._spin_down_start = None
            self._levelled(state, t)
            return self._bounded_reference(t)
        return ref

    def spin_down_thrust(self, t: float) -> float:
        """Most thrust [N] allowed at time ``t`` [s] while landed: while levelling, the touchdown's, lowered to
        what the feet's friction holds at the tilt (:meth:`held_thrust`) whenever the vehicle slides; then down
        to 0 linearly over ``touchdown_time``."""
        if self._spin_down_start is None:
            return self._level_thrust
        share = 1.0 - elapsed(t, self._spin_down_start) / self.config.touchdown_time
        return max(share, 0.0) * self._spin_down_thrust

    def held_thrust(self, tilt: float) -> float:
        """The most thrust [N] at which friction still holds the landed vehicle at ``tilt`` [rad] in the wind it
        touched down in (at most the touchdown's thrust).

        At touchdown the thrust's horizontal share H = u_T sin(tilt) balanced the wind, and the controller's
        hover thrust W is the weight. Tilted by theta, the thrust u leaves the wind H - u sin(theta) to
        friction, which the feet give up to mu (W - u cos(theta)) (mu = :attr:`GROUND_FRICTION`):
        ``u <= (mu W - H) / (mu cos(theta) - sin(theta))``. Levelled at the touchdown's thrust, the vehicle
        would lose the thrust that balanced the wind while the ground still carried almost nothing of its
        weight, and slide; levelled under this bound, the weight goes onto the feet as fast as the wind's
        balance goes. A wind friction cannot hold (mu W <= H) gets no thrust at all.
        """
        mu = self.GROUND_FRICTION
        denominator = mu * math.cos(tilt) - math.sin(tilt)
        numerator = mu * self._weight - self._wind
        if numerator <= 0.0 or denominator <= 0.0:
            return 0.0
        return min(self._touchdown_thrust, numerator / denominator)

    def _levelled(self, state: RigidBodyState, t: float) -> None:
        """While the vehicle slides, bound the thrust to what friction holds at its tilt (:meth:`held_thrust`;
        the bound is never raised again); start the spin-down at ``t`` from the bound once the vehicle is level
        (or has had the longest levelling's time)."""
        c = self.config
        tilt = _tilt(state)
        v = state.velocity
        # Only while it slides: a vehicle that the feet hold levels best at the touchdown's thrust, which keeps
        # the law its torque to pivot slowly onto the other feet (bounded from the start, the 1 N mission's
        # hop touched at 0.13 m/s instead of 0.09).
        if math.hypot(v[0], v[1]) > c.touchdown_speed:
            self._level_thrust = min(self._level_thrust, self.held_thrust(tilt))
        if tilt <= c.level_tolerance or elapsed(t, self._touchdown_t) >= c.max_tilt / c.level_rate:
            self._spin_down_start = t
            self._spin_down_thrust = self._level_thrust

    def _spinning_down(self, state: RigidBodyState, t: float) -> Reference | None:
        """Landed: hold the touchdown's reference while the vehicle levels and the thrust ramps to zero, then
        motors off."""
        if self._spin_down_start is None:
            self._levelled(state, t)
        elif elapsed(t, self._spin_down_start) >= self.config.touchdown_time:
            self.phase = Phase.MOTORS_OFF
            return None
        return self._bounded_reference(t)

    def _bounded_reference(self, t: float) -> Reference:
        """The touchdown's reference, with, once the bound of :meth:`spin_down_thrust` is below the touchdown's
        thrust (friction-bound or spinning down), the downward acceleration that brings the law's own thrust to
        it: ``g (1 - bound / W)`` (W the hover thrust at touchdown).

        The law bounds its torque by the thrust it computes; only capped afterwards, a thrust near the hover
        thrust kept roll and pitch torques of 0.2 N m, which the rotors then realised with about the hover
        thrust whatever the cap (a held estimate of the foot's reaction torque: the motors never spun down and
        the vehicle slid on the floor). The ground stops the demanded descent.
        """
        ref = self.reference
        bound = self.spin_down_thrust(t)
        if self._weight > 0.0 and (self._spin_down_start is not None or bound < self._touchdown_thrust):
            share = min(1.0, bound / self._weight)
            ref.acceleration[2] = GRAVITY * (1.0 - share)
        return ref


def _foot_bottoms(vehicle: VehicleModel) -> tuple[tuple[float, float, float], ...]:
    """Each foot's lowest point when level (its sphere's centre plus its radius downwards), body FRD [m]."""
    if len(vehicle.feet) == 0:
        raise ValueError(f'{vehicle.urdf_path}: no landing feet (<sphere> collision shapes of the base link): the '
                         f'ground phases need them')
    return tuple((float(x), float(y), float(z) + radius)
                 for (x, y, z), radius in zip(vehicle.feet, vehicle.foot_radii, strict=True))


@functools.lru_cache(maxsize=1)
def _default_feet() -> tuple[tuple[float, float, float], ...]:
    return _foot_bottoms(load_vehicle())


def _tilt(state: RigidBodyState) -> float:
    """Tilt [rad] of body z from the vertical (NED and FRD: both z down, cos(tilt) = R[2, 2])."""
    return math.acos(min(1.0, max(-1.0, float(state.rotation[2, 2]))))
