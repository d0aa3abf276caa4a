"""Typed configuration of the Simulator node (its private parameters, SPEC section 6)."""
import math
from dataclasses import dataclass, field


@dataclass
class SimulatorConfig:
    """Private parameters of the Simulator node.

    Attributes
    ----------
    world : world name in ``worlds/`` or a path to an SDF world.
    spawn : [x, y, z] world ENU position of the bottom of the UAV [m] (on the ground at z = 0).
    spawn_yaw : heading of the UAV at spawn, world ENU [rad] (0: nose east, as Gazebo spawns it).
    settle_time : motors-off time [s] given to a UAV spawned on the ground to come to rest before t = 0.
    gui : open the PyBullet GUI (headless by default).
    rtf : real-time factor; 1 = paced to the wall clock, 0 = as fast as possible.
    lockstep : with a controller connected, each step waits for the command answering the last odometry.
    lockstep_timeout : longest wait for that command [s, wall].
    tf_rate : rate of the dynamic TF [Hz, simulated time].
    clock_rate : rate of /clock [Hz, simulated time]; at least 1 / dt publishes it at every step. Each
        /clock subscriber (rosout is one) costs every step a write and a wake-up, so a graph whose nodes take
        their per-step time from message stamps (main.launch) can run with a slower clock.
    substeps : PyBullet sub-steps per physics step.
    impact_speed : ground contacts faster than this [m/s] count as collisions.
    wait_for_controller : do not start stepping before a command publisher and an odometry subscriber are
        connected (a flight then starts at t = 0; deterministic tests).
    wait_for_nodes : names of nodes (observers: a mission monitor, a bag recorder) that must receive every topic
        they subscribe to, the NED odometry among them, before the first step (see quad_control.ros.graph).
    wait_for_nodes_timeout : longest wait for them [s, wall]; the simulation then starts without them.
    dt : physics step [s].
    controller_lost_time : simulated time [s] without a valid answer (missed deadlines or bad commands) after
        which the paired controller is declared lost and the failsafe descent flies (lockstep only).
    failsafe_descent_speed : vertical speed [m/s] of the failsafe descent, in (0, 2].
    ground : add a ground plane z = 0 (ENU) to the world; without one, a world with nothing under the spawn
        point is refused (the UAV would fall forever).
    """

    world: str = 'arena'
    spawn: list = field(default_factory=lambda: [0.0, -9.0, 0.0])
    spawn_yaw: float = 0.0
    settle_time: float = 0.5
    gui: bool = False
    rtf: float = 1.0
    lockstep: bool = True
    lockstep_timeout: float = 1.0
    tf_rate: float = 100.0
    clock_rate: float = 1000.0
    substeps: int = 10
    impact_speed: float = 1.0
    wait_for_controller: bool = False
    wait_for_nodes: list = field(default_factory=list)
    wait_for_nodes_timeout: float = 60.0
    dt: float = 0.001
    controller_lost_time: float = 0.25
    failsafe_descent_speed: float = 0.3
    ground: bool = False

    def validate(self):
        """Raise ValueError naming the first bad parameter."""
        spawn = self.spawn
        if not (isinstance(spawn, (list, tuple)) and len(spawn) == 3
                and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                        for v in spawn)):
            raise ValueError(f'parameter spawn must be [x, y, z] (world ENU, m), got {spawn!r}')
        nodes = self.wait_for_nodes
        if not (isinstance(nodes, (list, tuple)) and all(isinstance(n, str) and n.strip('/') for n in nodes)):
            raise ValueError(f'parameter wait_for_nodes must be a list of node names, got {nodes!r}')
        positive = {'lockstep_timeout': self.lockstep_timeout, 'wait_for_nodes_timeout': self.wait_for_nodes_timeout,
                    'tf_rate': self.tf_rate, 'clock_rate': self.clock_rate, 'dt': self.dt,
                    'controller_lost_time': self.controller_lost_time}
        for name, value in positive.items():
            if not value > 0:
                raise ValueError(f'parameter {name} must be > 0, got {value!r}')
        if not math.isfinite(self.spawn_yaw):
            raise ValueError(f'parameter spawn_yaw must be a finite angle [rad], got {self.spawn_yaw!r}')
        if not 0 <= self.settle_time <= 60:
            raise ValueError(f'parameter settle_time must be in [0, 60] s, got {self.settle_time!r}')
        if self.rtf < 0:
            raise ValueError(f'parameter rtf must be >= 0 (0 = as fast as possible), got {self.rtf!r}')
        if not (isinstance(self.substeps, int) and self.substeps >= 1):
            raise ValueError(f'parameter substeps must be an integer >= 1, got {self.substeps!r}')
        if not 0 < self.failsafe_descent_speed <= 2:
            raise ValueError(f'parameter failsafe_descent_speed must be in (0, 2] m/s, got '
                             f'{self.failsafe_descent_speed!r}')
        if self.impact_speed < 0:
            raise ValueError(f'parameter impact_speed must be >= 0, got {self.impact_speed!r}')
        return self
