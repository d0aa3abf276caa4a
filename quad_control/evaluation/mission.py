"""Evaluation of a flown mission, as RotorS' rotors_evaluation does for its bags: tracking errors, collisions,
landing accuracy at rest, faults, duration and real-time factor, and whether the mission was completed (report
section 3.5, figs. 3.3-3.5).

Inputs are plain arrays so the same code serves a recorded bag and a live run. All positions in world NED [m],
times in simulated seconds. The evaluation ends when the vehicle is at rest after its motors went off (speed
below ``rest_speed`` for ``rest_duration``), at most ``rest_timeout`` after motors off.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field
from enum import Enum

import numpy as np

from quad_control.config import Config, param
from quad_control.frames import wrap_angle


class Reason(Enum):
    """Why a mission is not completed (the code before the colon of each entry of ``reasons``)."""

    COLLISION = 'collision'
    WAYPOINT_MISSED = 'waypoint_missed'
    LANDING_OFF_TARGET = 'landing_off_target'
    NOT_LANDED = 'not_landed'
    NOT_AT_REST = 'not_at_rest'
    TIME_LIMIT = 'time_limit'
    EVALUATION_FAILED = 'evaluation_failed'
    # Faults reported by the simulator on /hummingbird/fault (their texts start with these codes).
    CONTROLLER_LOST = 'controller_lost'
    FOREIGN_COMMAND = 'foreign_command'
    BAD_COMMAND = 'bad_command'
    FAULT = 'fault'


FAULT_CODES = {r.value: r for r in (Reason.CONTROLLER_LOST, Reason.FOREIGN_COMMAND, Reason.BAD_COMMAND)}


def fault_reason(text: str) -> str:
    """The ``reasons`` entry of a fault text: the text itself when it starts with a known code, else 'fault: '
    before it."""
    code = text.split(':', 1)[0].strip()
    return text if code in FAULT_CODES else f'{Reason.FAULT.value}: {text}'


@dataclass
class MissionCriteria(Config):
    """What a completed mission must satisfy, and how the evaluation reads the flight.

    Attributes
    ----------
    arrival_tolerance : [m] the desired point has reached a waypoint (ends take-off, starts touchdown).
    waypoint_tolerance : [m] the flown position has reached a waypoint (each, in order).
    landing_tolerance : [m] the resting position's 3D distance to the last waypoint.
    rest_speed : [m/s] below this speed the vehicle is still.
    rest_duration : [s] still for this long after motors off: at rest.
    rest_timeout : [s] after motors off, the evaluation ends even if the vehicle still moves.
    contact_height : [m] height of the body origin above its resting height at t = 0 (the vehicle starts on
        the ground) above which it has taken off: the touchdown and the bounce are looked for after that.
    contact_window : [s] the touchdown speed is the mean vertical speed over this window before the touchdown.
    ground_height : [m] height above the resting height at t = 0 at or below which the vehicle is on the
        ground (its feet touch): the touchdown is the first such sample after the take-off, and the bounce is
        measured from it. Measured there, the touchdown speed is the body's as it meets the ground, including
        the drop of a vehicle that touched with one foot first and pivots down onto the others (above
        ``ground_height`` it may still hang on one foot, tilted).
    """

    arrival_tolerance: float = param(0.02, gt=0, unit='m')
    waypoint_tolerance: float = param(0.10, gt=0, unit='m')
    landing_tolerance: float = param(0.05, gt=0, unit='m')
    rest_speed: float = param(0.02, gt=0, unit='m/s')
    rest_duration: float = param(0.5, gt=0, unit='s')
    rest_timeout: float = param(15.0, gt=0, unit='s')
    contact_height: float = param(0.04, gt=0, unit='m')
    contact_window: float = param(0.01, gt=0, unit='s')
    ground_height: float = param(0.003, gt=0, unit='m')



@dataclass
class FlightLog:
    """Time series of one flight.

    Attributes
    ----------
    odom_t : (N,) odometry stamps [s, sim time]; odom_position (N, 3) [m]; odom_yaw (N,) [rad].
    desired_t : (M,) stamps of the desired point being tracked; desired_position (M, 3); desired_yaw (M,).
    waypoints : (K, 4) the mission's poses (x, y, z, yaw) in world NED.
    collision_t : (C,) stamps of collision reports (onsets); collision_bodies: the body of each, (C,) names.
    wall_duration : wall-clock duration of the flight [s] (NaN when unknown, e.g. a bag without it).
    motors_off_t : when the controller switched its motors off [s] (NaN: never).
    faults : ((t, text), ...) faults the simulator reported.
    time_limit : the observer gave up waiting for the landing (its time limit) [s] (NaN: it did not).
    """

    odom_t: np.ndarray
    odom_position: np.ndarray
    odom_yaw: np.ndarray
    desired_t: np.ndarray
    desired_position: np.ndarray
    desired_yaw: np.ndarray
    waypoints: np.ndarray
    collision_t: np.ndarray = None
    collision_bodies: tuple = ()
    wall_duration: float = float('nan')
    motors_off_t: float = float('nan')
    faults: tuple = ()
    time_limit: float = float('nan')


@dataclass
class MissionEvaluation:
    """Figures of a mission; errors [m] and [rad], times [s]. ``tracking`` excludes take-off and touchdown."""

    samples: int
    max_position_error: float
    rms_position_error: float
    max_yaw_error: float
    rms_yaw_error: float
    max_position_error_tracking: float
    rms_position_error_tracking: float
    max_yaw_error_tracking: float
    rms_yaw_error_tracking: float
    takeoff_end: float
    touchdown_start: float
    collisions: int
    collision_bodies: tuple
    landing_error: float
    landing_error_horizontal: float
    sim_duration: float
    wall_duration: float
    real_time_factor: float
    completed: bool = False
    reasons: tuple = ()
    waypoints_reached: int = 0
    final_position: tuple = (float('nan'),) * 3
    motors_off_time: float = float('nan')
    rest_time: float = float('nan')
    evaluation_end: float = float('nan')
    touchdown_time: float = float('nan')
    """[s] when the body came down to ``ground_height`` above its resting height, after the take-off."""
    touchdown_speed: float = float('nan')
    """[m/s] its mean vertical speed (down positive) over the ``contact_window`` before ``touchdown_time``."""
    bounce: float = float('nan')
    """[m] how far the vehicle rose again after its touchdown, above the lowest height reached since
    (0: it never left the ground again; NaN: it never came down)."""
    faults: tuple = field(default=())

    def as_dict(self):
        d = asdict(self)
        for key in ('collision_bodies', 'reasons', 'final_position', 'faults'):
            d[key] = list(d[key])
        return d

    def table(self):
        """A human-readable table of the figures."""
        d = self.as_dict()
        rows = [
            ('position error max / RMS, whole flight [m]', 'max_position_error', 'rms_position_error'),
            ('yaw error max / RMS, whole flight [rad]', 'max_yaw_error', 'rms_yaw_error'),
            ('position error max / RMS, excl. take-off [m]', 'max_position_error_tracking',
             'rms_position_error_tracking'),
            ('yaw error max / RMS, excl. take-off [rad]', 'max_yaw_error_tracking', 'rms_yaw_error_tracking'),
        ]
        lines = [f'{label:48s} {d[a]:.4f} / {d[b]:.4f}' for label, a, b in rows]
        lines += [
            f'{"landing error at rest 3D / horizontal [m]":48s} {self.landing_error:.4f} / '
            f'{self.landing_error_horizontal:.4f}',
            f'{"touchdown vertical speed [m/s] at t [s]":48s} {self.touchdown_speed:.3f} at '
            f'{self.touchdown_time:.2f}',
            f'{"bounce after the touchdown [m]":48s} {self.bounce:.4f}',
            f'{"motors off / at rest / evaluated until [s]":48s} {self.motors_off_time:.2f} / '
            f'{self.rest_time:.2f} / {self.evaluation_end:.2f}',
            f'{"waypoints reached":48s} {self.waypoints_reached}',
            f'{"collisions":48s} {self.collisions} {list(self.collision_bodies) or ""}',
            f'{"take-off ends / touchdown starts [s]":48s} {self.takeoff_end:.2f} / {self.touchdown_start:.2f}',
            f'{"simulated duration [s]":48s} {self.sim_duration:.2f}',
            f'{"wall duration [s] / real-time factor":48s} {self.wall_duration:.2f} / {self.real_time_factor:.2f}',
            f'{"completed":48s} {"yes" if self.completed else "NO"}',
        ]
        lines += [f'  {reason}' for reason in self.reasons]
        return '\n'.join(lines)


def _first_arrival(t, position, target, tolerance):
    """First time at which ``position`` (M, 3) comes within ``tolerance`` of ``target`` (3,); inf if never."""
    hits = np.flatnonzero(np.linalg.norm(position - target, axis=1) <= tolerance)
    return float(t[hits[0]]) if hits.size else float('inf')


def _stats(values, mask):
    v = values[mask]
    return (float(np.max(v)), float(np.sqrt(np.mean(v ** 2)))) if v.size else (float('nan'), float('nan'))


def _unique_by_stamp(t, *columns):
    """Samples sorted by stamp with repeated stamps dropped (the first kept): a simulator that republishes its
    t = 0 state while the controller connects must not weigh that state twice."""
    t = np.asarray(t, dtype=float)
    _, first = np.unique(t, return_index=True)
    return (t[first],) + tuple(np.asarray(c)[first] for c in columns)


def rest_time(t: np.ndarray, position: np.ndarray, since: float, speed: float, duration: float) -> float:
    """First time after ``since`` at which the vehicle has been still (speed below ``speed`` [m/s] between
    consecutive samples) for ``duration`` [s], counted from ``since`` at the earliest; NaN if never.

    ``t`` (N,) sorted [s], ``position`` (N, 3) [m].
    """
    t = np.asarray(t, dtype=float)
    after = np.flatnonzero(t >= since)
    if after.size == 0:
        return float('nan')
    first = max(int(after[0]) - 1, 0)
    t, p = t[first:], np.asarray(position, dtype=float)[first:]
    if t.size < 2:
        return float('nan')
    step = np.diff(t)
    moving = np.linalg.norm(np.diff(p, axis=0), axis=1) >= speed * np.where(step > 0, step, np.inf)
    # Time of the last movement up to each sample (the start of the stillness it is in), since at the earliest.
    last_move = np.maximum.accumulate(np.where(moving, t[1:], since))
    last_move = np.maximum(last_move, since)
    still = np.flatnonzero((t[1:] - last_move >= duration - 1e-9) & (t[1:] >= since))
    return float(t[1 + still[0]]) if still.size else float('nan')


def _interp_rows(t_query, t, values):
    return np.array([np.interp(t_query, t, values[:, i]) for i in range(values.shape[1])])


def touchdown_at(t: np.ndarray, position: np.ndarray, criteria: MissionCriteria) -> tuple[float, float]:
    """(time, vertical speed [m/s, down positive]) of the touchdown: the first sample whose height above the
    resting height at t = 0 is at most ``ground_height`` after one above ``contact_height`` (it took off); the
    speed is the mean over the ``contact_window`` before it. NaN, NaN if it never took off or never came down.

    ``t`` (N,) sorted [s]; ``position`` (N, 3) world NED [m], the first sample resting on the ground.
    """
    height = position[0, 2] - position[:, 2]  # NED: z down
    airborne = np.flatnonzero(height > criteria.contact_height)
    if airborne.size == 0:
        return float('nan'), float('nan')
    down = np.flatnonzero(height[airborne[0]:] <= criteria.ground_height)
    if down.size == 0:
        return float('nan'), float('nan')
    k = int(airborne[0] + down[0])
    before = max(int(np.searchsorted(t, t[k] - criteria.contact_window)), 0)
    if before >= k:
        before = k - 1
    speed = (position[k, 2] - position[before, 2]) / (t[k] - t[before])
    return float(t[k]), float(speed)


def bounce(position: np.ndarray, criteria: MissionCriteria, until: int | None = None) -> float:
    """[m] the largest rise after the touchdown (height at or below ``ground_height`` after one above
    ``contact_height``) above the lowest height reached since, over ``position[:until]`` (N, 3) NED;
    NaN if the vehicle never took off or never came down."""
    height = position[0, 2] - position[:until, 2]
    airborne = np.flatnonzero(height > criteria.contact_height)
    if airborne.size == 0:
        return float('nan')
    down = np.flatnonzero(height[airborne[0]:] <= criteria.ground_height)
    if down.size == 0:
        return float('nan')
    after = height[int(airborne[0] + down[0]):]
    return float(np.max(after - np.minimum.accumulate(after)))


def _waypoints_reached(t, position, waypoints, tolerance):
    """How many waypoints (K, 4) the flown ``position`` (N, 3) reached, in order, within ``tolerance``."""
    start = 0
    for k, wp in enumerate(waypoints):
        hits = np.flatnonzero(np.linalg.norm(position[start:] - wp[:3], axis=1) <= tolerance)
        if hits.size == 0:
            return k
        start += int(hits[0])
    return len(waypoints)


def evaluate(log: FlightLog, criteria: MissionCriteria | None = None) -> MissionEvaluation:
    """Evaluate a :class:`FlightLog` into a :class:`MissionEvaluation`.

    The actual pose is interpolated at each desired sample's stamp. Take-off is the first segment: it ends when
    the desired point first reaches the second waypoint. Touchdown starts when the desired point first reaches
    the last waypoint (its final height); neither counts as tracking. The flight lasts from the first to the
    last desired point. The landing error is the distance from the last waypoint to the position where the
    vehicle comes to rest after motors off (:func:`rest_time`), or where it is ``rest_timeout`` after motors
    off; collisions and faults count from the start to that end.

    The mission is completed when nothing collided, no fault was reported, every waypoint was reached in order
    (flown within ``waypoint_tolerance``), the motors went off, the vehicle came to rest, and its resting
    position is within ``landing_tolerance`` of the last waypoint; ``reasons`` says what failed otherwise.
    """
    criteria = criteria or MissionCriteria()
    if len(log.odom_t) < 2 or len(log.desired_t) < 1:
        raise ValueError('flight log too short: need odometry and at least one desired point')
    odom_t, odom_p, odom_yaw = _unique_by_stamp(log.odom_t, log.odom_position, log.odom_yaw)
    odom_yaw = np.unwrap(odom_yaw)
    des_t, des_p, des_yaw = _unique_by_stamp(log.desired_t, log.desired_position, log.desired_yaw)
    inside = (des_t >= odom_t[0]) & (des_t <= odom_t[-1])
    t = des_t[inside]
    if t.size == 0:
        raise ValueError('no desired point falls within the odometry time span')
    desired_p, desired_yaw = des_p[inside], des_yaw[inside]
    actual_p = np.stack([np.interp(t, odom_t, odom_p[:, i]) for i in range(3)], axis=1)
    actual_yaw = np.interp(t, odom_t, odom_yaw)
    pos_err = np.linalg.norm(actual_p - desired_p, axis=1)
    yaw_err = np.abs(wrap_angle(actual_yaw - desired_yaw))

    wps = np.asarray(log.waypoints, dtype=float).reshape(-1, 4)
    tol = criteria.arrival_tolerance
    takeoff_end = _first_arrival(t, desired_p, wps[1, :3], tol) if len(wps) > 1 else t[0]
    if not np.isfinite(takeoff_end):
        takeoff_end = float(t[-1])
    # Touchdown after take-off: a last waypoint above the first (a hop) is near the start too.
    late = t >= takeoff_end
    touchdown = _first_arrival(t[late], desired_p[late], wps[-1, :3], tol) if len(wps) else float('inf')
    tracking = (t >= takeoff_end) & (t < touchdown)
    every = np.ones_like(t, dtype=bool)

    reasons = []
    motors_off = float(log.motors_off_t)
    at_rest = float('nan')
    if np.isfinite(motors_off):
        at_rest = rest_time(odom_t, odom_p, motors_off, criteria.rest_speed, criteria.rest_duration)
        if np.isfinite(at_rest) and at_rest <= motors_off + criteria.rest_timeout:
            end = at_rest
        else:
            at_rest = float('nan')
            end = min(float(odom_t[-1]), motors_off + criteria.rest_timeout)
            reasons.append(f'{Reason.NOT_AT_REST.value}: still moving {end - motors_off:.1f} s after motors off')
    else:
        end = float(odom_t[-1])
        reasons.append(f'{Reason.NOT_LANDED.value}: the motors never went off')
    # Collisions and faults until the evaluation ends (a bag may go on a little longer than the live monitor).
    collision_t = np.zeros(0) if log.collision_t is None else np.asarray(log.collision_t, dtype=float)
    bodies = list(log.collision_bodies)
    names = bodies if len(bodies) == len(collision_t) else ['a body'] * len(collision_t)
    collisions = [(name, ct) for name, ct in zip(names, collision_t, strict=True) if ct <= end]
    faults = [text for ft, text in log.faults if ft <= end]
    reasons = [fault_reason(text) for text in faults] + [f'{Reason.COLLISION.value}: {name} at t = {ct:.2f} s'
                                                         for name, ct in collisions] + reasons
    if np.isfinite(log.time_limit):
        reasons.append(f'{Reason.TIME_LIMIT.value}: not landed after {log.time_limit:.0f} s of simulated time')
    final_p = _interp_rows(end, odom_t, odom_p)
    landing_error = float(np.linalg.norm(final_p - wps[-1, :3])) if len(wps) else float('nan')
    landing_h = float(np.linalg.norm(final_p[:2] - wps[-1, :2])) if len(wps) else float('nan')
    reached = _waypoints_reached(odom_t, odom_p, wps, criteria.waypoint_tolerance)
    if reached < len(wps):
        reasons.append(f'{Reason.WAYPOINT_MISSED.value}: waypoint {reached} {wps[reached, :3].tolist()} not '
                       f'reached within {criteria.waypoint_tolerance:.2f} m')
    if not landing_error <= criteria.landing_tolerance:
        reasons.append(f'{Reason.LANDING_OFF_TARGET.value}: final position {landing_error:.3f} m from the last '
                       f'waypoint (tolerance {criteria.landing_tolerance:.3f} m)')
    touch_t, touch_v = touchdown_at(odom_t, odom_p, criteria)
    rebound = bounce(odom_p, criteria, int(np.searchsorted(odom_t, end, side='right')))

    sim_duration = float(t[-1] - t[0])
    rtf = sim_duration / log.wall_duration if log.wall_duration and np.isfinite(log.wall_duration) else float('nan')
    max_p, rms_p = _stats(pos_err, every)
    max_y, rms_y = _stats(yaw_err, every)
    max_pt, rms_pt = _stats(pos_err, tracking)
    max_yt, rms_yt = _stats(yaw_err, tracking)
    return MissionEvaluation(
        samples=int(t.size), max_position_error=max_p, rms_position_error=rms_p, max_yaw_error=max_y,
        rms_yaw_error=rms_y, max_position_error_tracking=max_pt, rms_position_error_tracking=rms_pt,
        max_yaw_error_tracking=max_yt, rms_yaw_error_tracking=rms_yt, takeoff_end=float(takeoff_end),
        touchdown_start=float(touchdown), collisions=len(collisions),
        collision_bodies=tuple(sorted({name for name, _ in collisions})), landing_error=landing_error,
        landing_error_horizontal=landing_h,
        sim_duration=sim_duration, wall_duration=float(log.wall_duration), real_time_factor=float(rtf),
        completed=not reasons, reasons=tuple(reasons), waypoints_reached=int(reached),
        final_position=tuple(float(v) for v in final_p), motors_off_time=motors_off, rest_time=float(at_rest),
        evaluation_end=float(end), touchdown_time=touch_t, touchdown_speed=touch_v, bounce=rebound,
        faults=tuple(faults))


def failed_result(reason: Reason, detail: str) -> dict:
    """The result of a mission that could not be evaluated at all."""
    return {'completed': False, 'reasons': [f'{reason.value}: {detail}']}
