"""Typed configuration of the Simulator node: its private parameters (docs/ROS_API.md, Simulator)."""
from __future__ import annotations

from dataclasses import dataclass

from quad_control.config import Config, param


@dataclass
class SimulatorConfig(Config):
    """Private parameters of the Simulator node (world ENU; wall and simulated times as stated)."""

    world: str = param('arena', doc='World name in worlds/ or a path to an SDF world.')
    spawn: list[float] = param([0.0, -9.0, 0.0], length=3, unit='m', doc='[x, y, z] world ENU position of the '
                                                                          'bottom of the UAV (on the ground at '
                                                                          'z = 0).')
    spawn_yaw: float = param(0.0, unit='rad', doc='Heading of the UAV at spawn, world ENU (0: nose east, as '
                                                  'Gazebo spawns it).')
    settle_time: float = param(0.5, ge=0, le=60, unit='s', doc='Motors-off time given to a UAV spawned on the '
                                                               'ground to come to rest before t = 0.')
    gui: bool = param(False, doc='Open the PyBullet GUI (headless by default): a window in a process of its own '
                                 'that mirrors the pose; the physics is the same either way.')
    gui_rate: float = param(30.0, gt=0, le=240, unit='Hz, wall', doc='Frames the GUI draws per second, each '
                                                                      'showing the newest pose.')
    gui_follow: bool = param(True, doc='The GUI camera follows the UAV at gui_camera (false: set once at the '
                                       'spawn, then the mouse moves it).')
    gui_camera: list[float] = param([3.0, 0.0, -25.0], length=3, doc='Initial GUI camera around the UAV: '
                                                                     '[distance m, yaw deg (0 looks north, +y '
                                                                     'ENU), pitch deg (< 0 looks down)].')
    rtf: float = param(1.0, ge=0, doc='Real-time factor; 1 = paced to the wall clock, 0 = as fast as possible.')
    lockstep: bool = param(True, doc='With a controller connected, each step waits for the command answering '
                                     'the last odometry.')
    lockstep_timeout: float = param(1.0, gt=0, unit='s, wall', doc='Longest wait for that command.')
    tf_rate: float = param(100.0, gt=0, unit='Hz, simulated time', doc='Rate of the dynamic TF.')
    clock_rate: float = param(1000.0, gt=0, unit='Hz, simulated time',
                              doc='Rate of /clock; at least 1 / dt publishes it at every step. Each /clock '
                                  'subscriber (rosout is one) costs every step a write and a wake-up, so a graph '
                                  'whose nodes take their per-step time from message stamps (main.launch) can '
                                  'run with a slower clock.')
    substeps: int = param(10, ge=1, doc='PyBullet sub-steps per physics step.')
    impact_speed: float = param(1.0, ge=0, unit='m/s', doc='Ground contacts faster than this count as '
                                                           'collisions.')
    wait_for_controller: bool = param(False, doc='Do not start stepping before a command publisher and an '
                                                 'odometry subscriber are connected (a flight then starts at '
                                                 't = 0; deterministic tests).')
    wait_for_nodes: list[str] = param([], doc='Names of nodes (observers: a mission monitor, a bag recorder) '
                                              'that must receive every topic they subscribe to, the NED odometry '
                                              'among them, before the first step (see quad_control.ros.graph).')
    wait_for_nodes_timeout: float = param(60.0, gt=0, unit='s, wall', doc='Longest wait for them; the '
                                                                          'simulation then starts without them.')
    dt: float = param(0.001, gt=0, unit='s', doc='Physics step.')
    controller_lost_time: float = param(0.25, gt=0, unit='s, simulated time',
                                        doc='Time without a valid answer (missed deadlines or bad commands) '
                                            'after which the paired controller is declared lost and the '
                                            'failsafe descent flies (lockstep only).')
    failsafe_descent_speed: float = param(0.3, gt=0, le=2, unit='m/s', doc='Vertical speed of the failsafe '
                                                                         'descent.')
    lidar: bool = param(False, doc='Cast the spinning LIDAR (quad_control.sim.lidar) and publish '
                                   '/hummingbird/lidar with the static TF hummingbird/base_link -> '
                                   'hummingbird/lidar (off in the report\'s mission, on in explore.launch).')
    lidar_beams: int = param(16, ge=1, doc='LIDAR elevations (beams).')
    lidar_min_elevation: float = param(-15.0, ge=-90, le=90, unit='deg', doc='Lowest LIDAR beam (sensor frame, '
                                                                             'up positive).')
    lidar_max_elevation: float = param(15.0, ge=-90, le=90, unit='deg', doc='Highest LIDAR beam.')
    lidar_horizontal_step: float = param(0.4, gt=0, le=360, unit='deg', doc='LIDAR azimuth step.')
    lidar_rate: float = param(10.0, gt=0, unit='Hz, simulated time', doc='LIDAR revolutions per second; each '
                                                                         'sector is cast from the pose of its '
                                                                         'physics step.')
    lidar_min_range: float = param(0.1, ge=0, unit='m', doc='LIDAR minimum range (rays start there).')
    lidar_max_range: float = param(30.0, gt=0, unit='m', doc='LIDAR maximum range; farther returns are '
                                                             'dropped.')
    lidar_noise: float = param(0.01, ge=0, unit='m', doc='Standard deviation of the Gaussian range noise.')
    lidar_seed: int = param(0, ge=0, doc='Seed of the range noise (a run is repeatable).')
    lidar_offset: list[float] = param([0.0, 0.0, 0.05], length=3, unit='m', doc='LIDAR origin in body FLU.')
    ground: bool = param(False, doc='Add a ground plane z = 0 (ENU) to the world; without one, a world with '
                                    'nothing under the spawn point is refused (the UAV would fall forever).')

    def check(self) -> None:
        distance, _, pitch = self.gui_camera
        if not (distance > 0 and -90 < pitch < 90):
            self.fail('gui_camera', f'must be [distance > 0, yaw, pitch within (-90, 90)], got {self.gui_camera}')
        if self.lidar_min_elevation > self.lidar_max_elevation:
            self.fail('lidar_min_elevation', f'({self.lidar_min_elevation} deg) exceeds lidar_max_elevation '
                                             f'({self.lidar_max_elevation} deg)')
        if self.lidar_min_range >= self.lidar_max_range:
            self.fail('lidar_min_range', f'({self.lidar_min_range} m) must be below lidar_max_range '
                                         f'({self.lidar_max_range} m)')
        for index, name in enumerate(self.wait_for_nodes):
            if not name.strip('/'):
                self.fail('wait_for_nodes', f'must hold node names, got {name!r} at position {index}')
