"""What a campaign flight flies before it flies: its mission (with the sampled spawn and goal), its world files and
its planner, the same for the in-process flight and for the flight through main.launch.

The spawn and goal draws of a flight (:attr:`~quad_control.campaign.spec.FlightParams.poses`) are tried in
order: each moves the mission's take-off column (the first waypoint and those straight above it) to the spawn
(x, y) with the spawn's heading, and its landing column (the last waypoint and those straight above it) to
the goal (x, y); the world is drawn around them (a random layout keeps its obstacles ``keep_out`` from both);
the planner then checks the mission against the world's map (or octree) as the Manager does before sending
it. A refused draw is recorded with the planner's reason and the next one is tried; when every draw is
refused the flight raises :class:`PoseError`. The mission flown is written as a Manager parameter file
(``missions/flight-NNNNN.yaml``): main.launch's ``mission:=`` flies that file and its ``spawn:=mission``
takes the simulator's spawn from its first waypoint, exactly as the in-process flight does.
"""
from __future__ import annotations

import dataclasses
import hashlib
import math
import os
from typing import Any

import numpy as np
import yaml

from quad_control import PACKAGE_DIR
from quad_control.campaign.layouts import LayoutError, LayoutSpec, draw_layout, rasterise, write_sdf
from quad_control.campaign.spec import FlightParams, column_length
from quad_control.frames import wrap_angle
from quad_control.mapping.occupancy import OccupancyMap, load_map, save_map
from quad_control.planning.config import PlannerConfig
from quad_control.planning.mission import load_mission, read_mission_params, waypoints_from_params
from quad_control.planning.planner import APPlanner2D, BadRequest
from quad_control.sim.settings import SimulatorConfig
from quad_control.world import parse_sdf, resolve_world


class PoseError(ValueError):
    """Every spawn/goal draw of a flight was refused (the message lists the reasons)."""


def planner_config(path: str | None = None) -> PlannerConfig:
    with open(path or os.path.join(PACKAGE_DIR, 'config', 'planner.yaml')) as stream:
        return PlannerConfig.from_dict(yaml.safe_load(stream) or {})


def simulator_config(path: str | None = None) -> SimulatorConfig:
    return SimulatorConfig.load_yaml(path or os.path.join(PACKAGE_DIR, 'config', 'simulator.yaml'))


def make_planner(params: FlightParams, world: str) -> APPlanner2D:
    """The planner node main.launch starts for ``params.planner``: APPlanner2D with config/planner.yaml, or
    APPlanner3D with config/planner3d.yaml over worlds/octo/WORLD.bt (loaded here)."""
    if params.planner == 'APPlanner2D':
        return APPlanner2D(planner_config())
    from quad_control.planning3d.config import Planner3DConfig
    from quad_control.planning3d.planner import APPlanner3D
    with open(os.path.join(PACKAGE_DIR, 'config', 'planner3d.yaml')) as stream:
        values = yaml.safe_load(stream) or {}
    planner = APPlanner3D(Planner3DConfig.from_mapping({**values, 'world': world}))
    planner.load_octomap()
    return planner


def world_files(params: FlightParams, folder: str, start_goal_enu: np.ndarray,
                tag: str = '') -> tuple[str, str, OccupancyMap]:
    """(world SDF path or name, map YAML path, OccupancyMap) of the flight's world.

    A named world uses its shipped map (worlds/maps/NAME.yaml, what main.launch serves); a random layout and
    an SDF path are rasterised (:mod:`quad_control.campaign.layouts`) and written to ``folder`` (the layout's
    files are shared by the flights that use it: written once, atomically; ``tag`` tells apart the layouts
    drawn around different spawns and goals).
    """
    if params.layout is not None:
        spec = LayoutSpec(**{**params.layout, 'radius': tuple(params.layout['radius']),
                             'size': tuple(params.layout['size'])})
        base = os.path.join(folder, f'layout-{spec.seed}-{params.layout_index}{tag}')
        models = draw_layout(spec, params.layout_index, start_goal_enu)
        occupancy = rasterise(models)
        if not os.path.isfile(base + '.yaml'):
            os.makedirs(folder, exist_ok=True)
            write_sdf(models, base + '.world')
            save_map(occupancy, base)
        return base + '.world', base + '.yaml', occupancy
    shipped = os.path.join(PACKAGE_DIR, 'worlds', 'maps', f'{params.world}.yaml')
    if os.path.isfile(shipped):
        return params.world, shipped, load_map(shipped)
    path = resolve_world(params.world)
    base = os.path.join(folder, os.path.splitext(os.path.basename(path))[0])
    occupancy = rasterise(parse_sdf(path))
    if not os.path.isfile(base + '.yaml'):
        os.makedirs(folder, exist_ok=True)
        save_map(occupancy, base)
    return path, base + '.yaml', occupancy


def moved_mission(waypoints: np.ndarray, pose: tuple[float, ...]) -> np.ndarray:
    """``waypoints`` (N, 4) NED with the take-off column at the spawn and the landing column at the goal.

    ``pose`` is ``(spawn x, spawn y, spawn yaw [deg], goal x, goal y)`` world ENU, NaN for the mission's own
    value. ENU (x, y) is NED (y, x); the ENU heading a is the NED yaw pi/2 - a.
    """
    moved = np.array(waypoints, dtype=float)
    sx, sy, syaw, gx, gy = pose
    first, last = column_length(moved, 0), column_length(moved, -1)
    if not math.isnan(sy):
        moved[:first, 0] = sy
    if not math.isnan(sx):
        moved[:first, 1] = sx
    if not math.isnan(syaw):
        moved[0, 3] = wrap_angle(0.5 * math.pi - math.radians(syaw))
    tail = slice(len(moved) - last, None)
    if not math.isnan(gy):
        moved[tail, 0] = gy
    if not math.isnan(gx):
        moved[tail, 1] = gx
    return moved


def moved_params(template: dict[str, Any], waypoints: np.ndarray, pose: tuple[float, ...]) -> dict[str, Any]:
    """The Manager parameters of the mission ``template`` (its file's mapping; ``waypoints`` (N, 4) NED are
    its poses) moved by ``pose`` (:func:`moved_mission`): the moved x<i>, y<i> and yaw0 replaced, the rest
    kept, so that a waypoint whose yaw the file leaves out still takes the previous one (the new heading)."""
    moved = moved_mission(waypoints, pose)
    params = dict(template)
    for i in np.nonzero(np.any(moved[:, :2] != waypoints[:, :2], axis=1))[0].tolist():
        params[f'x{i}'], params[f'y{i}'] = float(moved[i, 0]), float(moved[i, 1])
    if moved[0, 3] != waypoints[0, 3]:
        params['yaw0'] = float(moved[0, 3])
    return params


def write_mission(params: dict[str, Any], path: str) -> str:
    """Write a mission's Manager parameters to ``path`` atomically (floats exactly: YAML writes their repr)."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = f'{path}.tmp{os.getpid()}'
    with open(tmp, 'w') as stream:
        yaml.safe_dump(params, stream, sort_keys=False)
    os.replace(tmp, path)
    return path


@dataclasses.dataclass
class Preflight:
    """The flight's mission (waypoints (N, 4) NED, steady times, the file main.launch flies), world, map,
    planner (its map set) and the refused draws' reasons."""

    waypoints: np.ndarray
    steady: np.ndarray
    mission: str
    world: str
    map_yaml: str
    occupancy: OccupancyMap
    planner: Any
    refusals: list[str]

    def columns(self) -> dict[str, Any]:
        """The row's columns of the spawn and goal flown: ENU x, y [m], the spawn's ENU heading [deg]."""
        first, last = self.waypoints[0], self.waypoints[-1]
        return {'spawn_x': float(first[1]), 'spawn_y': float(first[0]),
                'spawn_yaw_deg': math.degrees(wrap_angle(0.5 * math.pi - float(first[3]))),
                'goal_x': float(last[1]), 'goal_y': float(last[0]), 'pose_refusals': '; '.join(self.refusals),
                'flown_mission': self.mission}


def preflight(params: FlightParams, out: str) -> Preflight:
    """The flight's mission, world and planner (see the module docstring); ``out`` is the campaign's folder
    (worlds/ and missions/ are written in it). Raises :class:`PoseError` when every draw is refused."""
    template_waypoints, steady = load_mission(params.mission)
    worlds = os.path.join(out, 'worlds')
    planner = make_planner(params, params.world)  # APPlanner3D only on named worlds (the spec checks it)
    if not params.poses:
        world, map_yaml, occupancy = world_files(params, worlds, template_waypoints[[0, -1]][:, [1, 0]])
        return Preflight(template_waypoints, steady, params.mission, world, map_yaml, occupancy, planner, [])
    refusals: list[str] = []
    template = read_mission_params(params.mission)
    for k, pose in enumerate(params.poses):
        # The Manager's reading of the file flown (yaw<i> left out takes the previous one: the new heading).
        mission = moved_params(template, template_waypoints, pose)
        waypoints, steady = waypoints_from_params(mission)
        start_goal = waypoints[[0, -1]][:, [1, 0]]
        tag = '-' + hashlib.sha256(start_goal.tobytes()).hexdigest()[:8]
        try:
            world, map_yaml, occupancy = world_files(params, worlds, start_goal, tag)
            planner.check(waypoints, steady, occupancy)
        except (BadRequest, LayoutError) as err:
            refusals.append(f'draw {k} (spawn {_enu(waypoints[0])}, goal {_enu(waypoints[-1])}): {err}')
            continue
        path = write_mission(mission, os.path.join(out, 'missions', f'flight-{params.flight:05d}.yaml'))
        return Preflight(waypoints, steady, path, world, map_yaml, occupancy, planner, refusals)
    raise PoseError(f'spawn/goal: all {len(params.poses)} draws refused; ' + '; '.join(refusals[-3:]))


def _enu(waypoint: np.ndarray) -> str:
    return f'({waypoint[1]:.2f}, {waypoint[0]:.2f})'
