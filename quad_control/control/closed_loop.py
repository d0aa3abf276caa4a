"""In-process closed loop of a controller, the flight phases and a simulator (no ROS): tests and benchmarks.

The loop is the nodes' lockstep without the wire: each simulator step's state is answered by one
:meth:`~quad_control.control.tick.ControlTick.step` at the simulator's time, the tick the controller node runs
for each odometry message (test/unit/test_control_closed_loop.py checks that both give the same commands).
"""
from dataclasses import dataclass

import numpy as np

from quad_control.control.flight import Phase
from quad_control.control.tick import ControlTick
from quad_control.control.waypoints import waypoint_trajectory
from quad_control.frames import wrap_angle


SETTLED_STEPS = 500
"""Steps with the motors off after which :func:`fly` ends a run (0.5 s at 1 kHz)."""


@dataclass
class ClosedLoopLog:
    """Samples of a closed-loop run, one per step (N steps).

    Attributes
    ----------
    time : (N,) [s]. position, desired_position : (N, 3) world NED [m]. yaw, desired_yaw : (N,) [rad].
    thrust : (N,) [N]. torque : (N, 3) body FRD [N m]. phase : list of N Phase.
    compute_time : (N,) wall time of the tick [s] (0 when the motors were off).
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
    """Fly ``trajectory`` for ``duration`` [s] of simulated time; returns a :class:`ClosedLoopLog`.

    ``sim`` is a QuadSimulator (or anything with ``state()``, ``step(thrust, torque)``, ``time``, ``dt``);
    ``controller`` a control law (Controller, PController) and ``config`` its ControllerConfig, from which a
    :class:`~quad_control.control.tick.ControlTick` is built; ``clock`` (default time.perf_counter) times each
    tick. The run ends early 0.5 s after the motors went off.
    """
    if clock is None:
        from time import perf_counter as clock
    # The law's own model (a stand-in law without one gets the package's vehicle's feet).
    tick = ControlTick(controller, config, getattr(controller, 'model', None))
    tick.set_trajectory(trajectory)
    n = int(round(duration / sim.dt))
    # Preallocated columns, one row written per step: a step's log is then a few stores instead of appends of
    # small arrays converted again at the end (the loop runs at 1 kHz of simulated time; quad_control/vec3.py).
    times, yaw, thrust = np.empty(n), np.empty(n), np.empty(n)
    position, torque = np.empty((n, 3)), np.empty((n, 3))
    desired_position, desired_yaw = np.full((n, 3), np.nan), np.full(n, np.nan)
    compute_time = np.zeros(n)
    phases: list[Phase] = []
    motors_off = Phase.MOTORS_OFF
    k = -1
    for k in range(n):
        state = sim.state()
        t = sim.time
        start = clock()
        out = tick.step(state, t)
        elapsed = clock() - start
        ref = out.reference
        sim.step(out.thrust, out.torque)
        times[k] = t
        position[k] = state.position
        yaw[k] = state.yaw
        if ref is not None:
            desired_position[k] = ref.position
            desired_yaw[k] = ref.yaw
            compute_time[k] = elapsed
        thrust[k] = out.thrust
        torque[k] = out.torque
        phase = out.phase
        phases.append(phase)
        # Stop 0.5 s after the motors went off (the vehicle lies on the ground by then).
        if phase is motors_off and ref is None and k >= SETTLED_STEPS and phases[k + 1 - SETTLED_STEPS] is motors_off:
            break
    m = k + 1
    return ClosedLoopLog(time=times[:m], position=position[:m], desired_position=desired_position[:m], yaw=yaw[:m],
                         desired_yaw=desired_yaw[:m], thrust=thrust[:m], torque=torque[:m], phase=phases,
                         compute_time=compute_time[:m])


def hold(sim, controller, ref, seconds):
    """Answer every step of ``sim`` for ``seconds`` [s] with ``controller`` towards the constant ``ref``
    (no flight phases: the law alone, e.g. a hover under wind); returns the positions (N, 3) world NED [m]."""
    positions = []
    for _ in range(int(round(seconds / sim.dt))):
        state = sim.state()
        positions.append(state.position)
        sim.step(*controller.compute(state, ref, sim.dt))
    return np.array(positions)


def fly_hop(sim, controller, config, settle=0.5, margin=8.0):
    """The ground phases' test flight (test_control_ground, bench/bench_ground_sweep.py): ``sim`` settled on
    the ground for ``settle`` [s], then take off 1 m up, 1 m north, down to 5 cm above the floor and land,
    hovering 0.5, 1, 1 and 0.5 s after the segments, flown by ``controller`` for the trajectory's duration plus
    ``margin`` [s]. Returns ``(ClosedLoopLog, the four waypoints (x, y, z, yaw) NED, the start state)``."""
    sim.settle(settle)
    start = sim.state()
    x, y, z, yaw = (*start.position, start.euler[2])
    poses = [(x, y, z, yaw), (x, y, -1.0, yaw), (x + 1.0, y, -1.0, yaw), (x + 1.0, y, -0.05, yaw)]
    trajectory = waypoint_trajectory(poses, steady_times=[0.5, 1.0, 1.0, 0.5])
    return fly(sim, controller, trajectory, config, trajectory.duration + margin), poses, start
