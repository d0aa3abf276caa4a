"""Mission waypoints from the Manager's parameters (x<i>, y<i>, z<i>, yaw<i>, steadyTime<i>, world NED) or from a
mission file holding them, and the spawn pose that goes with a mission (its first waypoint, in world ENU)."""
from __future__ import annotations

import math
import re
from typing import Any

import numpy as np
import yaml

from quad_control.frames import wrap_angle
from quad_control.planning.arrays import FloatArray


class MissionError(ValueError):
    """The waypoint parameters are incomplete or invalid (the message names the parameter)."""


def _number(params: dict[str, Any], name: str) -> float:
    value = params[name]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise MissionError(f'parameter {name} must be a finite number, got {value!r}')
    return float(value)


def waypoints_from_params(params: dict[str, Any]) -> tuple[FloatArray, FloatArray]:
    """Waypoints and steady times from a mapping of parameter names to values.

    Poses i = 0, 1, ... are read while ``x<i>`` exists; ``y<i>`` and ``z<i>`` are required, ``yaw<i>`` defaults
    to the previous yaw (0 for the first, as the report says), ``steadyTime<i>`` (hover after segment i) to 0.

    Returns
    -------
    waypoints : (N, 4) float
        (x, y, z, yaw) world NED [m, rad].
    steady : (N - 1,) float
        Hover time after each segment [s].
    """
    poses: list[tuple[float, float, float, float]] = []
    yaw = 0.0
    while f'x{len(poses)}' in params:
        i = len(poses)
        for axis in 'yz':
            if f'{axis}{i}' not in params:
                raise MissionError(f'waypoint {i}: parameter x{i} is set but {axis}{i} is missing')
        if f'yaw{i}' in params:
            yaw = _number(params, f'yaw{i}')
        poses.append((_number(params, f'x{i}'), _number(params, f'y{i}'), _number(params, f'z{i}'), yaw))
    if len(poses) < 2:
        raise MissionError(f'need at least 2 waypoints (parameters x0.. x1..), found {len(poses)}')
    stray = sorted(k for k in params if re.fullmatch(r'(x|y|z|yaw)\d+', k) and int(re.sub(r'\D', '', k)) >= len(poses))
    if stray:
        raise MissionError(f'parameters {", ".join(stray)} follow a missing x{len(poses)}')
    steady = np.zeros(len(poses) - 1)
    for key in params:
        match = re.fullmatch(r'steadyTime(\d+)', key)
        if not match:
            continue
        i = int(match.group(1))
        if i >= len(steady):
            raise MissionError(f'parameter {key}: there are only {len(steady)} segments (0..{len(steady) - 1})')
        steady[i] = _number(params, key)
        if steady[i] < 0:
            raise MissionError(f'parameter {key} must be >= 0, got {steady[i]}')
    return np.array(poses), steady


WAYPOINT_KEY = re.compile(r'(x|y|z|yaw|steadyTime)\d+')
"""The names of the waypoint parameters: the ones a mission file replaces as a whole."""


def waypoint_keys(params: dict[str, Any]) -> list[str]:
    """The waypoint parameters among ``params`` (x<i>, y<i>, z<i>, yaw<i>, steadyTime<i>), sorted."""
    return sorted(k for k in params if WAYPOINT_KEY.fullmatch(k))


def read_mission_params(path: str) -> dict[str, Any]:
    """The mapping of Manager parameters in the YAML file ``path`` (:class:`MissionError` naming the file)."""
    try:
        with open(path) as stream:
            params = yaml.safe_load(stream) or {}
    except (OSError, yaml.YAMLError) as err:
        raise MissionError(f'{path}: cannot read mission: {err}') from None
    if not isinstance(params, dict):
        raise MissionError(f'{path}: expected a mapping of Manager parameters')
    return params


def load_mission(path: str) -> tuple[FloatArray, FloatArray]:
    """Waypoints and steady times from a YAML file of Manager parameters (e.g. config/mission.yaml).

    Only the file counts: a 3-waypoint file gives 3 waypoints whatever another file or the parameter server
    holds (the Manager's ``~mission_file``). Names other than the waypoint parameters are refused, so that a
    misspelt key (``steadytime0``) is not silently ignored.
    """
    params = read_mission_params(path)
    unknown = sorted(str(k) for k in params if not WAYPOINT_KEY.fullmatch(str(k)))
    if unknown:
        raise MissionError(f'{path}: unknown parameter(s) {", ".join(unknown)} (a mission file holds x<i>, y<i>, '
                           f'z<i>, yaw<i>, steadyTime<i>)')
    try:
        return waypoints_from_params(params)
    except MissionError as err:
        raise MissionError(f'{path}: {err}') from None


def spawn_of_mission(waypoints: FloatArray) -> tuple[list[float], float]:
    """The spawn pose of a mission: its first waypoint, as the simulator's ``~spawn`` and ``~spawn_yaw``.

    Parameters
    ----------
    waypoints : (N, 4) float
        (x, y, z, yaw) world NED [m, rad].

    Returns
    -------
    spawn : [x, y, z] world ENU [m] (the bottom of the UAV; z = height above the ground = -z_NED).
    spawn_yaw : world ENU heading [rad] (pi/2 - yaw_NED, wrapped to (-pi, pi]).
    """
    x, y, z, yaw = (float(v) for v in waypoints[0])
    return [y, x, -z + 0.0], wrap_angle(0.5 * math.pi - yaw)


def parse_spawn(text: str) -> tuple[list[float], float | None]:
    """A spawn pose written ``"x y z"`` or ``"x y z yaw"`` (world ENU [m, rad]; commas allowed).

    Returns ``([x, y, z], yaw or None)``; :class:`MissionError` when it is not 3 or 4 finite numbers.
    """
    words = text.replace(',', ' ').replace('[', ' ').replace(']', ' ').split()
    try:
        values = [float(w) for w in words]
    except ValueError:
        values = []
    if len(values) not in (3, 4) or not all(math.isfinite(v) for v in values):
        raise MissionError(f'spawn {text!r}: expected "x y z" or "x y z yaw" (world ENU, m and rad), 3 or 4 '
                           'finite numbers')
    return values[:3], (values[3] if len(values) == 4 else None)
