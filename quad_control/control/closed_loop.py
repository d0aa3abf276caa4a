"""In-process closed loop of a controller, the flight phases and a simulator (no ROS): tests and benchmarks.

The loop mirrors the nodes' lockstep: each simulator step's state is answered with one command computed at the
simulator's time, exactly as script/Controller answers each odometry message.
"""
from dataclasses import dataclass

import numpy as np

from quad_control.control.flight import FlightManager, Phase
from quad_control.frames import wrap_angle


@dataclass
class FlightLog:
    """Samples of a closed-loop run, one per step (N steps).

    Attributes
    ----------
    time : (N,) [s]. position, desired_position : (N, 3) world NED [m]. yaw, desired_yaw : (N,) [rad].
    thrust : (N,) [N]. torque : (N, 3) body FRD [N m]. phase : list of N Phase.
    compute_time : (N,) wall time of the controller's step [s] (0 when the motors were off).
    """

    time: np.ndarray
    position: np.ndarray
    desired_position: np.ndarray
    yaw: np.ndarray
    desired_yaw: np.ndarray
    thrust: np.ndarray
    torque: np.ndarray
    phase: list
    compute_time: np.ndarray

    @property
    def position_error(self):
        """(N,) Euclidean position error [m] (NaN while no reference was tracked)."""
        return np.linalg.norm(self.position - self.desired_position, axis=1)

    @property
    def yaw_error(self):
        """(N,) wrapped yaw error [rad]."""
        return np.abs(wrap_angle(self.yaw - self.desired_yaw))

    def mask(self, *phases):
        return np.array([p in phases for p in self.phase])


def fly(sim, controller, trajectory, config, duration, clock=None):
    """Fly ``trajectory`` for ``duration`` [s] of simulated time; returns a :class:`FlightLog`.

    ``sim`` is a QuadSimulator (or anything with ``state()``, ``step(thrust, torque)``, ``time``, ``dt``);
    ``clock`` (default time.perf_counter) times each controller step.
    """
    if clock is None:
        from time import perf_counter as clock
    flight = FlightManager(config)
    flight.set_trajectory(trajectory)
    n = int(round(duration / sim.dt))
    log = {k: [] for k in ('time', 'position', 'desired_position', 'yaw', 'desired_yaw', 'thrust', 'torque',
                           'phase', 'compute_time')}
    zero = np.zeros(3)
    nan3 = np.full(3, np.nan)
    for _ in range(n):
        state = sim.state()
        t = sim.time
        start = clock()
        ref = flight.step(state, t)
        if flight.restarted:
            controller.reset()
        if ref is None:
            thrust, torque = 0.0, zero
        else:
            thrust, torque = controller.compute(state, ref, sim.dt, grounded=flight.grounded(state))
        elapsed = clock() - start if ref is not None else 0.0
        sim.step(thrust, torque)
        log['time'].append(t)
        log['position'].append(state.position)
        log['desired_position'].append(ref.position.copy() if ref is not None else nan3)
        log['yaw'].append(state.euler[2])
        log['desired_yaw'].append(ref.yaw if ref is not None else np.nan)
        log['thrust'].append(thrust)
        log['torque'].append(np.array(torque))
        log['phase'].append(flight.phase)
        log['compute_time'].append(elapsed)
        if flight.phase is Phase.MOTORS_OFF and ref is None and _settled(log):
            break
    return FlightLog(**{k: (v if k == 'phase' else np.array(v)) for k, v in log.items()})


def _settled(log):
    """Stop a run 0.5 s after the motors went off (the vehicle lies on the ground by then)."""
    phases = log['phase']
    return len(phases) > 500 and phases[-500] is Phase.MOTORS_OFF
