"""One control tick: what the controller nodes do with each odometry message, and what the in-process closed
loop does with each simulator step (no ROS), so that the loop tests fly cannot drift from the node.

A :class:`ControlTick` owns the flight phases (:class:`~quad_control.control.flight.FlightManager`: the
trajectory sampler, waiting -> tracking -> hovering or landing -> motors off, the ground it started from), the
controller law (Controller (3.1)-(3.6) or PController (3.8)-(3.10)), the control period taken from the time
stamps, the grounded hold of the integrals and the estimator, and the failsafe of lost or refused odometry.
:meth:`ControlTick.step` maps (state, time) to a :class:`TickOutput`: the wrench command plus what the node
publishes (the phase and whether it changed, the desired point, the period). It is not thread-safe: the node
calls it under its lock.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from quad_control.control.config import ControllerConfig
from quad_control.control.flight import FLYING, FlightManager, Phase
from quad_control.control.hierarchical import TORQUE_SHARE
from quad_control.control.reference import Reference, elapsed
from quad_control.planning.trajectory import TrajectoryArrays
from quad_control.state import RigidBodyState
from quad_control.vehicle import VehicleModel

MAX_PERIOD = 0.1
"""Longest time step [s] between two ticks taken as a control period; a longer one (a pause, a clock reset), a
repeated or a backward stamp, and the first tick use the nominal period 1 / ``rate``."""

_ZERO_TORQUE = (0.0, 0.0, 0.0)


class ControlLaw(Protocol):
    """What a tick needs of a controller (quad_control.control.hierarchical.Controller, PController)."""

    def compute(self, state: RigidBodyState, ref: Reference, dt: float,
                grounded: bool = False) -> tuple[float, np.ndarray]: ...

    def reset(self) -> None: ...

    def hover_thrust(self) -> float: ...

    thrust: float
    level: bool
    on_feet: bool
    pivoting: bool
    torque_share: float


class Notice(enum.Enum):
    """An event of the odometry failsafe that the node logs."""

    NONE = 'none'
    FAILSAFE = 'failsafe'
    """No valid odometry for ``odom_timeout`` of wall time while flying: the failsafe command starts."""
    RESUMED = 'resumed'
    """Odometry is back after the failsafe: control resumed."""


@dataclass(slots=True)
class TickOutput:
    """The result of one tick.

    Attributes
    ----------
    thrust : u_T >= 0 [N] (0: motors off).
    torque : (3,) tau^b, body FRD [N m].
    phase : the flight phase after the tick; ``phase_changed`` when it differs from the previous output's.
    reference : the desired point tracked (world NED), None when the motors are off or for a failsafe
        command; it belongs to the tick and is overwritten by the next one (copy it to keep it).
    dt : the control period used [s] (0 for a failsafe command).
    notice : a failsafe event to report, :attr:`Notice.NONE` mostly.
    """

    thrust: float
    torque: tuple[float, ...] | np.ndarray
    phase: Phase
    reference: Reference | None
    dt: float
    phase_changed: bool = False
    notice: Notice = Notice.NONE


class ControlTick:
    """The control step shared by the controller nodes and :func:`quad_control.control.closed_loop.fly`.

    Parameters
    ----------
    controller : the control law (its ``compute``, ``reset``, ``hover_thrust``).
    config : ControllerConfig (rate, the flight phases' parameters, odom_timeout, failsafe_thrust_ratio).
    vehicle : the controller's vehicle model, for its landing feet (:class:`FlightManager`; default the
        package's vehicle).
    """

    def __init__(self, controller: ControlLaw, config: ControllerConfig, vehicle: VehicleModel | None = None):
        self.controller = controller
        self.config = config
        self.flight = FlightManager(config, vehicle)
        self.failsafe_active = False
        self._last_time: float | None = None
        self._reported_phase = self.flight.phase
        self._idle_from: tuple[float, float, float] | None = None

    @property
    def phase(self) -> Phase:
        return self.flight.phase

    def set_trajectory(self, trajectory: TrajectoryArrays) -> None:
        """Queue ``trajectory`` (world NED); it starts at the next :meth:`step`, from the point being tracked.

        Raises :class:`~quad_control.control.flight.TrajectoryError` (keeping the current one) when it cannot
        be flown.
        """
        self.flight.set_trajectory(trajectory)

    def step(self, state: RigidBodyState, t: float, wall: float | None = None) -> TickOutput:
        """The command answering ``state`` (world NED / body FRD) measured at time ``t`` [s].

        ``t`` is the odometry's stamp (the simulator's time); the control period is the difference of two
        consecutive stamps to the nanosecond (see :data:`MAX_PERIOD`). ``wall`` [s, monotonic] is the wall time
        of a valid measurement, for the failsafe watchdog (:meth:`watch`); None when there is no watchdog.
        """
        notice = Notice.NONE
        if wall is not None:
            self.flight.note_odometry(wall)
            if self.failsafe_active:
                self.failsafe_active = False
                notice = Notice.RESUMED
        dt = elapsed(t, self._last_time) if self._last_time is not None else 0.0
        if not 0.0 < dt <= MAX_PERIOD:
            dt = self.config.period
        self._last_time = t
        flight = self.flight
        controller = self.controller
        ref = flight.step(state, t)
        if flight.restarted:
            controller.reset()
            idle = self.config.takeoff_idle and flight.ground_z is not None
            self._idle_from = (float(state.position[0]), float(state.position[1]), float(state.position[2])) \
                if idle else None
        torque: tuple[float, ...] | np.ndarray
        phase = flight.phase
        if ref is None:
            thrust, torque = 0.0, _ZERO_TORQUE
        else:
            landed = phase is Phase.LANDED
            controller.level = landed
            # On its feet the thrust rises from idle to the weight while the wind's load passes from the feet's
            # friction to the tilted thrust: the tilt into the wind pivots the body about its upwind feet
            # against the weight the thrust does not carry yet. At the flight's share the roll torque
            # saturated for 1.1 s and the vehicle slid 7.6 cm on its upwind feet (PController, 2 N along an
            # arm); at the whole authority 2.2 cm. Landing, tilted into the wind on its upwind foot, the vehicle
            # must take the weight onto that foot while it levels, and the foot's reaction torques the body level
            # (landing_torque_share, per law: the Controller at the whole authority, which holds the tilt while the
            # foot takes the weight; PController at the flight's share, as its estimate takes the foot's reaction
            # torque for a disturbance and at the whole authority levered the body up on the foot, in and out of
            # contact). Level on all its feet the flight's share again: at the whole one the torques rocked the
            # body off them (up to 1.9 mm, 1 cm of slide).
            if not flight.lifted:
                controller.torque_share = self.config.takeoff_torque_share
            elif flight.landing_contact(state):
                controller.torque_share = self.config.landing_torque_share
            else:
                controller.torque_share = TORQUE_SHARE
            controller.on_feet = phase is Phase.TRACKING and flight.grounded(state)
            controller.pivoting = (phase is Phase.TRACKING and not controller.on_feet and not flight.lifted
                                   and flight.foot_down(state))
            # Held on the ground only when landing: at take-off the ground's reaction is what the estimate (or
            # the integral) follows, and at lift-off, when the thrust carries the vehicle, it is exactly the
            # weight the model misses; held, the position error must grow until K_P e supplies it.
            grounded = landed or (phase is Phase.LANDING and flight.grounded(state))
            if self._idle_from is not None and _left(ref, self._idle_from):
                self._idle_from = None
            idle = self._idle_from is not None
            # Idle, the ground carries the whole weight: held like landed, or the estimate would learn it.
            thrust, torque = controller.compute(state, ref, dt, grounded=grounded or idle)
            if idle:
                thrust, torque = 0.0, _ZERO_TORQUE
                controller.thrust = 0.0
            if phase is Phase.LANDED:
                thrust = min(thrust, flight.spin_down_thrust(t))
                controller.thrust = thrust  # what the estimator is told was applied
        flight.thrust = thrust
        flight.hover_thrust = controller.hover_thrust()
        return TickOutput(thrust, torque, phase, ref, dt, self._phase_changed(), notice)

    def safe_command(self) -> TickOutput:
        """The failsafe command, for an odometry that cannot be used: while flying, a level attitude demand
        without feedback (zero torque) and ``failsafe_thrust_ratio`` x the hover thrust (a slow descent);
        otherwise motors off, and so while the motors idle on the ground before the climb (``takeoff_idle``:
        thrust without feedback would only tip a vehicle standing on its feet)."""
        thrust = 0.0
        if self.flight.phase in FLYING and self._idle_from is None:
            thrust = self.config.failsafe_thrust_ratio * self.controller.hover_thrust()
        return TickOutput(thrust, _ZERO_TORQUE, self.flight.phase, None, 0.0)

    def watch(self, wall: float) -> TickOutput | None:
        """The failsafe command when no valid odometry came for ``odom_timeout`` of wall time ``wall`` [s,
        monotonic] while flying, else None. Its notice is :attr:`Notice.FAILSAFE` the first time."""
        if not self.flight.odometry_lost(wall):
            return None
        out = self.safe_command()
        if not self.failsafe_active:
            self.failsafe_active = True
            out.notice = Notice.FAILSAFE
        return out

    def _phase_changed(self) -> bool:
        changed = self.flight.phase is not self._reported_phase
        self._reported_phase = self.flight.phase
        return changed


def _left(ref: Reference, start: tuple[float, float, float], tolerance: float = 1e-4) -> bool:
    """The reference has left ``start`` (world NED [m]) by more than ``tolerance`` [m], or moves faster than
    ``tolerance`` [m/s]."""
    p, v = ref.position, ref.velocity
    return (abs(float(p[0]) - start[0]) > tolerance or abs(float(p[1]) - start[1]) > tolerance
            or abs(float(p[2]) - start[2]) > tolerance
            or abs(float(v[0])) > tolerance or abs(float(v[1])) > tolerance or abs(float(v[2])) > tolerance)
