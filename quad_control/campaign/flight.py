"""One campaign flight, in-process: the nodes' cores without the wire.

Plan (the mission, world and planner of :mod:`~quad_control.campaign.preflight`: ``APPlanner2D`` with
config/planner.yaml over the world's map, or APPlanner3D over its octree, as the planner node does for the
Manager's request), fly (:func:`quad_control.control.closed_loop.fly`: the control tick the controller node
runs for each odometry message, against the PyBullet core set up as the Simulator node does: spawn at the
mission's first waypoint as main.launch's spawn:=mission, settled on the ground, wind as a constant ENU force),
watch collisions as the simulator node does (:class:`~quad_control.sim.collisions.CollisionMonitor` on the contacts
after each step),
and evaluate as the mission monitor does (:func:`quad_control.evaluation.mission.evaluate` on a FlightLog
whose desired points are stamped with the state they answered, as /hummingbird/reference is).

A flight that raises or exceeds its wall-time limit is a failed row (``error`` says why), never an exception
out of :func:`run_flight`.
"""
from __future__ import annotations

import dataclasses
import json
import math
import os
import time
import traceback
from typing import Any

import numpy as np
import yaml

from quad_control import PACKAGE_DIR
from quad_control.campaign.preflight import (PoseError, Preflight, planner_config, preflight, simulator_config,
                                             world_files)
from quad_control.campaign.spec import FlightParams
from quad_control.control.closed_loop import ClosedLoopLog, fly
from quad_control.control.config import controller_model, mission_config
from quad_control.control.flight import Phase
from quad_control.control.hierarchical import Controller
from quad_control.control.passivity import PController
from quad_control.evaluation.mission import FlightLog, MissionCriteria, MissionEvaluation, evaluate, rest_time
from quad_control.planning.mission import spawn_of_mission
from quad_control.sim.collisions import CollisionMonitor
from quad_control.sim.simulator import QuadSimulator
from quad_control.state import state_from_pose_twist
from quad_control.vehicle import load_vehicle

LAWS = {'PController': (PController, 'passivity'), 'Controller': (Controller, 'hierarchical')}
PATH_PERIOD = 0.1
"""Period [s] of the flown path kept in a row (ENU x, y) for the figures."""


class FlightTimeout(RuntimeError):
    """The flight exceeded its wall-time limit."""


class _Watched:
    """The simulator as :func:`fly` sees it, plus what the simulator node does after each step: collision
    onsets, and a wall-time limit (checked every 1000 steps).

    Its ``time`` (updated after each step) is the controller node's: the odometry's stamp (an integer count of
    nanoseconds, steps x
    dt) read as ``secs + 1e-9 nsecs``. ``sim.time`` (steps x dt in floating point) differs from it in the
    last bits, and on the ground, at lift-off, the contact solver turns such differences into 1e-5 m.
    """

    def __init__(self, sim: QuadSimulator, monitor: CollisionMonitor, deadline: float) -> None:
        self.sim, self.monitor, self.deadline = sim, monitor, deadline
        self.dt = sim.dt
        self._step_ns = int(round(sim.dt * 1e9))
        self.collisions: list[tuple[float, str]] = []
        self.time = self._stamp()
        # The node's conversions (imported here: ros.odometry loads the ROS message classes).
        from quad_control.ros.odometry import _to_body, quaternion_enu_to_ned
        self._encoders = _to_body, quaternion_enu_to_ned

    def _stamp(self) -> float:
        secs, nsecs = divmod(self.sim.steps * self._step_ns, 1_000_000_000)
        return secs + 1e-9 * nsecs

    def state(self) -> Any:
        """The state as the controller node decodes it from /hummingbird/odometryNED: the simulator node's
        conversion of PyBullet's raw state (``ros.odometry.fill_odometry_ned``: world NED, twist body FRD),
        then :func:`quad_control.state.state_from_pose_twist` (what ``ros.wire.raw_odometry.odometry_state``
        returns). The doubles cross the wire unchanged, so this is the node's state to the bit;
        ``sim.state()`` differs in the last bits (its own rotation arithmetic)."""
        _to_body, quaternion_enu_to_ned = self._encoders
        position, quaternion, rotation, velocity, omega = self.sim.raw_enu()
        x, y, z = position
        bvx, bvy, bvz = _to_body(rotation, velocity)
        bwx, bwy, bwz = _to_body(rotation, omega)
        return state_from_pose_twist((y, x, -z, *quaternion_enu_to_ned(quaternion)),
                                     (bvx, -bvy, -bvz, bwx, -bwy, -bwz))

    def step(self, thrust: float, torque: Any) -> None:
        sim = self.sim
        sim.step(thrust, torque)
        self.time = now = self._stamp()
        onsets = self.monitor.update(now, sim.contacts(), sim.speed)
        if onsets:
            self.collisions.extend((now, name) for name in onsets)
        if sim.steps % 1000 == 0 and time.monotonic() > self.deadline:
            raise FlightTimeout(f'time_limit: wall-time limit exceeded at t = {sim.time:.1f} s simulated')


def controller_overrides(params: FlightParams) -> dict:
    """The controller node's parameter overrides of this flight (ControllerConfig names): the model scale and
    the gains; the hierarchical Controller reads its gains from its ``hierarchical`` section."""
    overrides: dict[str, Any] = {'model_scale': params.model_scale}
    if params.gains:
        if LAWS[params.controller][1] == 'hierarchical':
            overrides['hierarchical'] = dict(params.gains)
        else:
            overrides.update(params.gains)
    return overrides


def flight_log(log: ClosedLoopLog, waypoints: np.ndarray, collisions: list, wall: float) -> FlightLog:
    """The monitor's FlightLog of a closed-loop log: odometry = the states, desired = the references stamped
    with the state they answered; motors off at the last controlled step (as ros.bag_log reads a bag)."""
    tracked = ~np.isnan(log.desired_yaw)
    motors_off = _motors_off_time(log)
    return FlightLog(
        odom_t=log.time, odom_position=log.position, odom_yaw=log.yaw, desired_t=log.time[tracked],
        desired_position=log.desired_position[tracked], desired_yaw=log.desired_yaw[tracked],
        waypoints=waypoints, collision_t=np.array([t for t, _ in collisions], dtype=float),
        collision_bodies=tuple(name for _, name in collisions), wall_duration=wall, motors_off_t=motors_off)


def _motors_off_time(log: ClosedLoopLog) -> float:
    """The time of the last controlled step when the run ended with the motors off (NaN otherwise)."""
    tracked = np.flatnonzero(~np.isnan(log.desired_yaw))
    if log.phase and log.phase[-1] is Phase.MOTORS_OFF and tracked.size:
        return float(log.time[tracked[-1]])
    return float('nan')


def _rest_tail(sim: _Watched, log: ClosedLoopLog, criteria: MissionCriteria, chunk: float = 0.5) -> ClosedLoopLog:
    """``log`` extended with motors-off steps (zero command, as the controller sends) until the vehicle is at
    rest as the monitor judges it (:func:`~quad_control.evaluation.mission.rest_time`), or ``rest_timeout``
    after motors off: the simulator node runs on until the monitor has decided."""
    motors_off = _motors_off_time(log)
    if not np.isfinite(motors_off):
        return log
    rows: dict[str, list] = {'time': [], 'position': [], 'yaw': []}
    while True:
        t = np.concatenate([log.time, rows['time']])
        p = np.vstack([log.position] + ([np.array(rows['position'])] if rows['position'] else []))
        if (np.isfinite(rest_time(t, p, motors_off, criteria.rest_speed, criteria.rest_duration))
                or t[-1] > motors_off + criteria.rest_timeout):
            break
        for _ in range(int(round(chunk / sim.dt))):
            state = sim.state()
            rows['time'].append(sim.time)  # the wrapper: the stamps' time
            rows['position'].append(state.position)
            rows['yaw'].append(state.yaw)
            sim.step(0.0, (0.0, 0.0, 0.0))
    n = len(rows['time'])
    if n == 0:
        return log
    nan = np.full(n, np.nan)
    return ClosedLoopLog(
        time=np.concatenate([log.time, rows['time']]), position=np.vstack([log.position, rows['position']]),
        desired_position=np.vstack([log.desired_position, np.full((n, 3), np.nan)]),
        yaw=np.concatenate([log.yaw, rows['yaw']]), desired_yaw=np.concatenate([log.desired_yaw, nan]),
        thrust=np.concatenate([log.thrust, np.zeros(n)]), torque=np.vstack([log.torque, np.zeros((n, 3))]),
        phase=log.phase + [Phase.MOTORS_OFF] * n, compute_time=np.concatenate([log.compute_time, np.zeros(n)]))


@dataclasses.dataclass
class FlownMission:
    """What :func:`fly_mission` returns: the plan's status, the closed-loop log (None when the plan failed),
    the evaluation, the collisions ((t, body), ...), the world and map used, the waypoints flown and the
    preflight (mission file, refused spawn/goal draws)."""

    plan_status: str
    plan_reason: str
    log: ClosedLoopLog | None
    evaluation: MissionEvaluation | None
    collisions: list
    world: str
    map_yaml: str
    waypoints: np.ndarray
    preflight: Preflight


def fly_mission(params: FlightParams, out: str, deadline: float = math.inf) -> FlownMission:
    """Plan and fly one flight in-process (see the module docstring); raises on any fault. ``out`` is the
    campaign's folder: the flight's world files and mission file are written in it (:mod:`preflight`)."""
    pre = preflight(params, out)
    waypoints, steady, world = pre.waypoints, pre.steady, pre.world
    sim_cfg = simulator_config()
    # The spawn pose main.launch gives the simulator (spawn:=mission, script/mission_spawn): the mission's first
    # waypoint. config/simulator.yaml's spawn_yaw is pi/2 rounded to 1.5707963; flown from that heading, 2.7e-8
    # rad off the graph's, the flight ended 2.35 mm away from the graph's.
    spawn_list, spawn_yaw = spawn_of_mission(waypoints)
    spawn = np.asarray(spawn_list, dtype=float)
    result = pre.planner.plan(waypoints, steady, pre.occupancy)
    if not result.ok:
        return FlownMission(result.status.value, result.reason, None, None, [], world, pre.map_yaml, waypoints, pre)
    nominal = load_vehicle()
    truth = dataclasses.replace(nominal, time_constant_up=nominal.time_constant_up * params.motor_time_constant_scale,
                                time_constant_down=nominal.time_constant_down * params.motor_time_constant_scale)
    cls, kind = LAWS[params.controller]
    config = mission_config(kind, model_scale=params.model_scale, **params.gains)
    law = cls(config, controller_model(config, vehicle=nominal))
    sim = QuadSimulator(truth, world=world, spawn_enu=spawn, wind_enu=(params.wind_x, params.wind_y, params.wind_z),
                        dt=sim_cfg.dt, substeps=sim_cfg.substeps, spawn_yaw=spawn_yaw)
    try:
        if sim.body_below() is None:
            raise ValueError(f'world {world}: nothing under the spawn point {spawn.tolist()} (ENU)')
        if sim.ground_bodies and spawn[2] <= 1e-3 and sim_cfg.settle_time > 0:
            sim.settle(sim_cfg.settle_time)
        criteria = MissionCriteria()
        watched = _Watched(sim, CollisionMonitor(sim.ground_bodies, impact_speed=sim_cfg.impact_speed), deadline)
        start = time.monotonic()
        log = fly(watched, law, result.trajectory, config, result.trajectory.duration + params.sim_margin)
        log = _rest_tail(watched, log, criteria)
        wall = time.monotonic() - start
    finally:
        sim.close()
    evaluation = evaluate(flight_log(log, waypoints, watched.collisions, wall), criteria)
    return FlownMission(result.status.value, result.reason, log, evaluation, watched.collisions, world, pre.map_yaml,
                        waypoints, pre)


def launch_args(params: FlightParams, world: str, map_yaml: str, folder: str, mission: str | None = None) -> list[str]:
    """main.launch's args that fly this flight through the ROS graph: world, map, mission (``mission``: the
    file the preflight wrote, else the spec's), planner, controller, wind and model error (docs/ROS_API.md,
    main.launch), the gains in a YAML of controller parameters written to ``folder``. The motors' time
    constant has no launch arg (the simulator reads config/hummingbird.yaml)."""
    args = [f'world_name:={world}', f'controller:={params.controller}', f'mission:={mission or params.mission}',
            f'wind_x:={params.wind_x!r}', f'wind_y:={params.wind_y!r}', f'wind_z:={params.wind_z!r}',
            f'model_scale:={params.model_scale!r}']
    if params.planner != 'APPlanner2D':
        args.append(f'planner:={params.planner}')
    shipped = os.path.join(PACKAGE_DIR, 'worlds', 'maps', f'{world}.yaml')
    if os.path.abspath(map_yaml) != os.path.abspath(shipped):
        args.append(f'map:={map_yaml}')
    if params.gains:
        path = os.path.join(folder, f'controller-{params.flight:05d}.yaml')
        overrides = controller_overrides(params)
        overrides.pop('model_scale')
        if not os.path.isfile(path):
            os.makedirs(folder, exist_ok=True)
            with open(path, 'w') as stream:
                yaml.safe_dump(overrides, stream)
        args.append(f'controller_params:={path}')
    return args


def replay_command(params: FlightParams, world: str, map_yaml: str, folder: str, mission: str | None = None) -> str:
    """The one main.launch command line that replays this flight (see :func:`launch_args`)."""
    command = 'roslaunch quad_control main.launch ' + ' '.join(launch_args(params, world, map_yaml, folder, mission))
    if params.motor_time_constant_scale != 1.0:
        command += f'  # motors {params.motor_time_constant_scale:.3f}x slower: no launch arg, not replayed'
    return command


def _row_params(params: FlightParams) -> dict:
    return {'flight': params.flight, 'seed': params.seed, 'world': params.world, 'layout_index': params.layout_index,
            'layout': json.dumps(params.layout, sort_keys=True) if params.layout else '',
            'mission': params.mission, 'controller': params.controller, 'model_scale': params.model_scale,
            'wind_speed': params.wind_speed, 'wind_direction_deg': params.wind_direction_deg,
            'wind_x': params.wind_x, 'wind_y': params.wind_y, 'wind_z': params.wind_z,
            'motor_time_constant_scale': params.motor_time_constant_scale, 'gains': params.gains_json,
            'planner': params.planner}


RESULT_COLUMNS = {
    'plan_status': '', 'plan_reason': '', 'completed': False, 'reasons': '', 'error': '', 'collisions': -1,
    'collision_bodies': '', 'max_error': math.nan, 'rms_error': math.nan, 'max_error_after_takeoff': math.nan,
    'rms_error_after_takeoff': math.nan, 'max_yaw_error': math.nan, 'max_yaw_error_after_takeoff': math.nan,
    'landing_error': math.nan, 'landing_error_horizontal': math.nan, 'touchdown_speed': math.nan,
    'sim_duration': math.nan, 'wall_s': math.nan, 'real_time_factor': math.nan, 'world_file': '', 'map_file': '',
    'replay': '', 'spawn_x': math.nan, 'spawn_y': math.nan, 'spawn_yaw_deg': math.nan, 'goal_x': math.nan,
    'goal_y': math.nan, 'pose_refusals': '', 'flown_mission': '', 'path_enu': ''}
"""The result columns of a row and their values when a flight produced none (after the parameters')."""


def run_flight(params: FlightParams, folder: str) -> dict:
    """One row: the flight's parameters, then its results; any exception or a timeout gives a failed row
    whose ``error`` names it (the campaign goes on)."""
    row = {**_row_params(params), **RESULT_COLUMNS}
    start = time.monotonic()
    try:
        flown = fly_mission(params, folder, deadline=start + params.time_limit)
    except Exception as err:  # a failed flight is a row: the campaign goes on
        last = traceback.extract_tb(err.__traceback__)[-1]
        row.update(error=f'{type(err).__name__}: {err} ({os.path.basename(last.filename)}:{last.lineno})',
                   reasons=(str(err) if isinstance(err, (FlightTimeout, PoseError))
                            else f'exception: {type(err).__name__}: {err}'),
                   wall_s=time.monotonic() - start)
        return row
    row.update(plan_status=flown.plan_status, plan_reason=flown.plan_reason, world_file=flown.world,
               map_file=flown.map_yaml, replay=replay_command(params, flown.world, flown.map_yaml,
                                                              os.path.join(folder, 'replay'), flown.preflight.mission),
               **flown.preflight.columns())
    e = flown.evaluation
    if e is None:
        row.update(reasons=f'plan: {flown.plan_status}: {flown.plan_reason}', wall_s=time.monotonic() - start)
        return row
    log = flown.log
    assert log is not None
    fill_results(row, e.as_dict(), log.position[:, 1], log.position[:, 0])
    row['wall_s'] = time.monotonic() - start
    return row


def fill_results(row: dict, e: dict, x_enu: np.ndarray, y_enu: np.ndarray) -> None:
    """Put an evaluation (``MissionEvaluation.as_dict()``, or the monitor's evaluation.json) and the flown path
    (ENU x, y at 1 kHz, kept at 10 Hz) into ``row``."""
    every = max(1, int(round(PATH_PERIOD / 1e-3)))
    path = np.column_stack([np.asarray(x_enu)[::every], np.asarray(y_enu)[::every]])
    wall = float(e['wall_duration'])
    row.update(completed=bool(e['completed']), reasons='; '.join(e['reasons']), collisions=int(e['collisions']),
               collision_bodies=' '.join(e['collision_bodies']), max_error=e['max_position_error'],
               rms_error=e['rms_position_error'], max_error_after_takeoff=e['max_position_error_tracking'],
               rms_error_after_takeoff=e['rms_position_error_tracking'], max_yaw_error=e['max_yaw_error'],
               max_yaw_error_after_takeoff=e['max_yaw_error_tracking'], landing_error=e['landing_error'],
               landing_error_horizontal=e['landing_error_horizontal'], touchdown_speed=e['touchdown_speed'],
               sim_duration=e['sim_duration'],
               real_time_factor=e['sim_duration'] / wall if wall > 0 else math.nan,
               path_enu=json.dumps(np.round(path, 3).tolist()))


__all__ = ['FlightTimeout', 'FlownMission', 'PoseError', 'RESULT_COLUMNS', 'fly_mission', 'flight_log', 'launch_args',
           'planner_config', 'replay_command', 'run_flight', 'simulator_config', 'world_files', 'fill_results']
