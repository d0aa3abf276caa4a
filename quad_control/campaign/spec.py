"""Campaign specification (YAML) and the sampling of each flight's parameters.

Each parameter is a value, a ``[low, high]`` uniform range, ``{normal: [mean, std]}`` or ``{choice: [...]}``::

    flights: 200
    seed: 1
    world: {choice: [arena, {random: {pillars: 6, radius: [0.2, 0.4], boxes: 3, size: [0.4, 1.2], seed: 5}}]}
    mission: config/mission.yaml          # relative to the spec's folder, else to the package
    controller: {choice: [PController, Controller]}
    model_scale: [0.7, 1.3]               # controller's model mass and inertia / the truth's
    wind: {speed: [0, 3], direction_deg: [0, 360], z: 0}   # force [N], world ENU, direction from +x
    motor_time_constant_scale: 1.0        # the simulated motors' lag / config/hummingbird.yaml's
    gains: {PController: {kp: [8, 12]}, Controller: {}}    # ControllerConfig fields per controller
    time_limit: 600                       # wall seconds per flight before it is a failed row
    sim_margin: 30                        # simulated seconds flown beyond the plan's duration
    spawn: {x: [-1, 1], y: -9, yaw_deg: {choice: [0, 90]}}   # world ENU [m], heading [deg]; default: the mission's
    goal: {x: [-2, 2], y: [4, 6]}         # world ENU [m] of the landing point; default: the mission's
    planner: APPlanner2D                  # or APPlanner3D (named worlds with worlds/octo/NAME.bt), or a choice

``spawn`` moves the mission's first waypoint (and the waypoints straight above it: the take-off climb) to the
sampled (x, y) and gives it the sampled heading; ``goal`` moves its last waypoint (and the waypoints straight
above it: the approach and the descent) to the sampled (x, y). An axis left out keeps the mission's value. A
flight's spawn and goal are drawn from a generator of their own (``SeedSequence((seed, k, 1))``), up to
:data:`POSE_ATTEMPTS` times: a draw whose mission the planner refuses (a pose off the map, inside an obstacle or
nearer to one than the planner's clearance bound) or around which no random layout fits is refused with its
reason and drawn again (:mod:`quad_control.campaign.flight`).

Flight k draws its values from ``numpy.random.default_rng(SeedSequence((seed, k)))`` in a fixed order, so a
flight's parameters depend only on the spec, the seed and k (not on the number of flights or on which worker
runs it). Unknown keys, malformed distributions and unknown controllers or gains are refused with a
:class:`SpecError` naming the key.
"""
from __future__ import annotations

import dataclasses
import json
import math
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import yaml

from quad_control import PACKAGE_DIR
from quad_control.campaign.layouts import LayoutSpec
from quad_control.control.config import ControllerConfig

CONTROLLERS = ('PController', 'Controller')
"""Controller node types (main.launch's ``controller`` arg)."""
PLANNERS = ('APPlanner2D', 'APPlanner3D')
"""Planner node types (main.launch's ``planner`` arg)."""
KEYS = ('flights', 'seed', 'world', 'mission', 'controller', 'model_scale', 'wind', 'motor_time_constant_scale',
        'gains', 'time_limit', 'sim_margin', 'spawn', 'goal', 'planner')
SPAWN_AXES = ('x', 'y', 'yaw_deg')
"""The spawn's sampled axes: world ENU x, y [m] and the ENU heading [deg] (from +x, counter-clockwise)."""
GOAL_AXES = ('x', 'y')
"""The goal's sampled axes: world ENU x, y [m]."""
POSE_ATTEMPTS = 20
"""Spawn/goal draws a flight tries before it is a failed row (each refusal is recorded with its reason)."""


class SpecError(ValueError):
    """The campaign spec is malformed (the message names the key)."""


@dataclass(frozen=True)
class Distribution:
    """One parameter's distribution: kind 'fixed' (value), 'uniform' (low, high), 'normal' (mean, std) or
    'choice' (options, uniformly)."""

    kind: str
    args: tuple

    def draw(self, rng: np.random.Generator) -> Any:
        if self.kind == 'fixed':
            return self.args[0]
        if self.kind == 'uniform':
            return float(rng.uniform(*self.args))
        if self.kind == 'normal':
            return float(rng.normal(*self.args))
        return self.args[int(rng.integers(len(self.args)))]


def _finite(value: Any, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SpecError(f'{key}: expected a finite number, got {value!r}')
    return float(value)


def distribution(value: Any, key: str, numeric: bool = True) -> Distribution:
    """Parse ``value`` (a value, [low, high], {normal: [mean, std]} or {choice: [...]}) for ``key``."""
    if isinstance(value, dict):
        if set(value) == {'choice'}:
            options = value['choice']
            if not isinstance(options, list) or not options:
                raise SpecError(f'{key}: choice must be a non-empty list, got {options!r}')
            return Distribution('choice', tuple(_finite(v, key) if numeric else v for v in options))
        if set(value) == {'normal'} and numeric:
            args = value['normal']
            if not isinstance(args, list) or len(args) != 2 or _finite(args[1], key) < 0:
                raise SpecError(f'{key}: normal must be [mean, std] with std >= 0, got {args!r}')
            return Distribution('normal', (_finite(args[0], key), float(args[1])))
        if numeric:
            raise SpecError(f'{key}: expected a value, [low, high], {{normal: [mean, std]}} or {{choice: [...]}}, '
                            f'got {value!r}')
        return Distribution('fixed', (value,))
    if isinstance(value, list):
        if not numeric or len(value) != 2:
            raise SpecError(f'{key}: a list must be a [low, high] range of numbers, got {value!r}')
        low, high = _finite(value[0], key), _finite(value[1], key)
        if low > high:
            raise SpecError(f'{key}: range [low, high] with low > high: {value!r}')
        return Distribution('uniform', (low, high))
    return Distribution('fixed', (_finite(value, key) if numeric else value,))


@dataclass(frozen=True)
class CampaignSpec:
    """A parsed campaign spec (see the module docstring); ``folder`` resolves its relative paths."""

    flights: int
    seed: int
    world: Distribution
    mission: Distribution
    controller: Distribution
    model_scale: Distribution
    wind_speed: Distribution
    wind_direction_deg: Distribution
    wind_z: Distribution
    motor_time_constant_scale: Distribution
    gains: dict[str, dict[str, Distribution]]
    time_limit: float = 600.0
    sim_margin: float = 30.0
    folder: str = '.'
    source: str = ''
    spawn: dict[str, Distribution] = field(default_factory=dict)
    goal: dict[str, Distribution] = field(default_factory=dict)
    planner: Distribution = Distribution('fixed', ('APPlanner2D',))


def _resolve(path: str, folder: str, key: str) -> str:
    for candidate in (path, os.path.join(folder, path), os.path.join(PACKAGE_DIR, path)):
        if os.path.isfile(candidate):
            return os.path.abspath(candidate)
    raise SpecError(f'{key}: no file {path!r} (looked beside the spec and in the package)')


def _world_option(value: Any, key: str) -> Any:
    if isinstance(value, dict):
        if set(value) != {'random'} or not isinstance(value['random'], dict):
            raise SpecError(f'{key}: a world is a name, a path or {{random: {{...}}}}, got {value!r}')
        names = {f.name for f in dataclasses.fields(LayoutSpec)}
        unknown = sorted(set(value['random']) - names)
        if unknown:
            raise SpecError(f'{key}.random: unknown keys {unknown} (known: {sorted(names)})')
        fields = dict(value['random'])
        for name in ('radius', 'size'):
            if name in fields:
                if not isinstance(fields[name], list) or len(fields[name]) != 2:
                    raise SpecError(f'{key}.random.{name}: expected [lo, hi]')
                fields[name] = tuple(_finite(v, f'{key}.random.{name}') for v in fields[name])
        try:
            return {'random': dataclasses.asdict(LayoutSpec(**fields).validate())}
        except (TypeError, ValueError) as err:
            raise SpecError(f'{key}.random: {err}') from None
    if not isinstance(value, str) or not value:
        raise SpecError(f'{key}: a world is a name, a path or {{random: {{...}}}}, got {value!r}')
    from quad_control.world import WorldError, resolve_world
    try:
        resolve_world(value)
    except WorldError as err:
        raise SpecError(f'{key}: {err}') from None
    return value


def _gains(value: Any) -> dict[str, dict[str, Distribution]]:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise SpecError(f'gains: expected {{controller: {{name: value}}}}, got {value!r}')
    names = {f.name for f in dataclasses.fields(ControllerConfig)}
    out = {}
    for ctrl, gains in value.items():
        if ctrl not in CONTROLLERS:
            raise SpecError(f'gains: unknown controller {ctrl!r} (one of {", ".join(CONTROLLERS)})')
        if not isinstance(gains, dict):
            raise SpecError(f'gains.{ctrl}: expected a mapping of ControllerConfig names')
        unknown = sorted(set(gains) - names)
        if unknown:
            raise SpecError(f'gains.{ctrl}: unknown parameters {unknown}')
        out[ctrl] = {name: distribution(v, f'gains.{ctrl}.{name}') for name, v in sorted(gains.items())}
    return out


def _pose(value: Any, key: str, axes: tuple[str, ...]) -> dict[str, Distribution]:
    """The distributions of a ``spawn`` or ``goal`` mapping (axes left out keep the mission's value)."""
    if value is None:
        return {}
    if not isinstance(value, dict) or not value:
        raise SpecError(f'{key}: expected {{{", ".join(f"{a}: .." for a in axes)}}}, got {value!r}')
    unknown = sorted(set(value) - set(axes))
    if unknown:
        raise SpecError(f'{key}: unknown axes {unknown} (known: {", ".join(axes)})')
    return {axis: distribution(value[axis], f'{key}.{axis}') for axis in axes if axis in value}


def _check_planners(planner: Distribution, world: Distribution) -> None:
    """APPlanner3D plans over the world's octree (worlds/octo/NAME.bt, what main.launch gives it): refused for
    worlds that have none."""
    for name in planner.args:
        if name not in PLANNERS:
            raise SpecError(f'planner: unknown {name!r} (one of {", ".join(PLANNERS)})')
    if 'APPlanner3D' not in planner.args:
        return
    from quad_control.mapping.octomap_builder import default_octomap_path
    for option in world.args:
        if isinstance(option, dict):
            raise SpecError('planner: APPlanner3D needs an octree of the world, and a random layout has none: '
                            'its map is rasterised from the shapes, while an octree takes the world-building '
                            "pipeline's ray casts (seconds per layout) and main.launch reads only "
                            'worlds/octo/WORLD.bt; use APPlanner2D with random layouts')
        if not os.path.isfile(default_octomap_path(option)):
            raise SpecError(f'planner: APPlanner3D needs the octree {default_octomap_path(option)} of world '
                            f'{option!r} (build it with buildOcto.launch)')


def _check_goal_missions(mission: Distribution) -> None:
    """A goal moves the mission's landing column: refused for a mission that lands where it takes off."""
    from quad_control.planning.mission import MissionError, load_mission
    for path in mission.args:
        try:
            waypoints, _ = load_mission(path)
        except MissionError as err:
            raise SpecError(f'mission: {err}') from None
        if column_length(waypoints, 0) + column_length(waypoints, -1) > len(waypoints):
            raise SpecError(f'goal: mission {path} lands where it takes off (one column of waypoints): there is '
                            'no landing point apart from the spawn to move')


def column_length(waypoints: np.ndarray, end: int) -> int:
    """How many waypoints from the first (``end`` 0) or from the last (``end`` -1) share its (x, y)."""
    order = waypoints if end == 0 else waypoints[::-1]
    same = np.all(np.abs(order[:, :2] - order[0, :2]) <= 1e-9, axis=1)
    return int(np.argmin(same)) if not same.all() else len(order)


def parse_spec(data: dict, folder: str = '.', source: str = '') -> CampaignSpec:
    """A :class:`CampaignSpec` from the YAML mapping ``data``; relative paths resolve against ``folder``."""
    if not isinstance(data, dict):
        raise SpecError('a campaign spec is a mapping of keys')
    unknown = sorted(set(data) - set(KEYS))
    if unknown:
        raise SpecError(f'unknown keys {unknown} (known: {", ".join(KEYS)})')
    flights = data.get('flights', 1)
    seed = data.get('seed', 0)
    if isinstance(flights, bool) or not isinstance(flights, int) or flights < 1:
        raise SpecError(f'flights: expected an integer >= 1, got {flights!r}')
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SpecError(f'seed: expected an integer >= 0, got {seed!r}')
    world = distribution(data.get('world', 'arena'), 'world', numeric=False)
    world = Distribution(world.kind, tuple(_world_option(v, 'world') for v in world.args))
    mission = distribution(data.get('mission', 'config/mission.yaml'), 'mission', numeric=False)
    mission = Distribution(mission.kind, tuple(_resolve(str(v), folder, 'mission') for v in mission.args))
    controller = distribution(data.get('controller', 'PController'), 'controller', numeric=False)
    for name in controller.args:
        if name not in CONTROLLERS:
            raise SpecError(f'controller: unknown {name!r} (one of {", ".join(CONTROLLERS)})')
    wind = data.get('wind', {'speed': 0.0})
    if not isinstance(wind, dict) or set(wind) - {'speed', 'direction_deg', 'z'}:
        raise SpecError(f'wind: expected {{speed: .., direction_deg: .., z: ..}}, got {wind!r}')
    limits = {}
    for key, default in (('time_limit', 600.0), ('sim_margin', 30.0)):
        limits[key] = _finite(data.get(key, default), key)
        if limits[key] <= 0:
            raise SpecError(f'{key}: must be positive, got {limits[key]}')
    spec = CampaignSpec(
        flights=flights, seed=seed, world=world, mission=mission, controller=controller,
        model_scale=distribution(data.get('model_scale', 0.9), 'model_scale'),
        wind_speed=distribution(wind.get('speed', 0.0), 'wind.speed'),
        wind_direction_deg=distribution(wind.get('direction_deg', 0.0), 'wind.direction_deg'),
        wind_z=distribution(wind.get('z', 0.0), 'wind.z'),
        motor_time_constant_scale=distribution(data.get('motor_time_constant_scale', 1.0),
                                               'motor_time_constant_scale'),
        gains=_gains(data.get('gains')), folder=os.path.abspath(folder), source=source,
        spawn=_pose(data.get('spawn'), 'spawn', SPAWN_AXES), goal=_pose(data.get('goal'), 'goal', GOAL_AXES),
        planner=distribution(data.get('planner', 'APPlanner2D'), 'planner', numeric=False), **limits)
    _check_spec(spec)
    return spec


def _check_spec(spec: CampaignSpec) -> None:
    """What ties the keys together: the scales stay positive, the planner has its map, a goal can be moved."""
    for name in ('model_scale', 'motor_time_constant_scale'):
        dist = getattr(spec, name)
        low = dist.args[0] - 4 * dist.args[1] if dist.kind == 'normal' else min(dist.args)
        if low <= 0:
            raise SpecError(f'{name}: must stay positive, got {dist.kind} {dist.args}')
    _check_planners(spec.planner, spec.world)
    if spec.goal:
        _check_goal_missions(spec.mission)


def load_spec(path: str) -> CampaignSpec:
    """Parse the campaign YAML at ``path`` (SpecError naming the file and the key)."""
    try:
        with open(path) as stream:
            data = yaml.safe_load(stream)
    except (OSError, yaml.YAMLError) as err:
        raise SpecError(f'{path}: cannot read the campaign spec: {err}') from None
    try:
        return parse_spec(data, folder=os.path.dirname(os.path.abspath(path)), source=os.path.abspath(path))
    except SpecError as err:
        raise SpecError(f'{path}: {err}') from None


@dataclass(frozen=True)
class FlightParams:
    """The parameters of one flight (what a row records and what flies).

    wind_x, wind_y, wind_z: force [N] world ENU; world: a name, a path, or 'random' with ``layout``.
    """

    flight: int
    seed: int
    world: str
    layout: dict | None
    layout_index: int
    mission: str
    controller: str
    model_scale: float
    wind_speed: float
    wind_direction_deg: float
    wind_x: float
    wind_y: float
    wind_z: float
    motor_time_constant_scale: float
    gains: dict = field(default_factory=dict)
    time_limit: float = 600.0
    sim_margin: float = 30.0
    planner: str = 'APPlanner2D'
    poses: tuple[tuple[float, ...], ...] = ()
    """The spawn/goal draws to try in order, each ``(spawn x, spawn y, spawn yaw [deg], goal x, goal y)``
    world ENU [m] (NaN: the mission's own value); empty when the spec samples neither."""

    @property
    def gains_json(self) -> str:
        return json.dumps(self.gains, sort_keys=True)


def flight_seed(seed: int, flight: int) -> int:
    """The flight's own seed (an int63 drawn from SeedSequence((seed, flight))): it identifies the draw."""
    return int(np.random.SeedSequence((int(seed), int(flight))).generate_state(1, dtype=np.uint64)[0]) >> 1


def sample(spec: CampaignSpec, flight: int) -> FlightParams:
    """The parameters of flight ``flight`` (0-based), drawn in a fixed order from its own generator."""
    rng = np.random.default_rng(np.random.SeedSequence((int(spec.seed), int(flight))))
    world = spec.world.draw(rng)
    mission = spec.mission.draw(rng)
    controller = spec.controller.draw(rng)
    model_scale = float(spec.model_scale.draw(rng))
    speed = float(spec.wind_speed.draw(rng))
    direction = float(spec.wind_direction_deg.draw(rng))
    wind_z = float(spec.wind_z.draw(rng))
    tau_scale = float(spec.motor_time_constant_scale.draw(rng))
    # Every controller's gains are drawn (in name order), so that a flight's draw does not depend on which
    # controller it got.
    drawn = {ctrl: {name: float(d.draw(rng)) for name, d in gains.items()} for ctrl, gains in
             sorted(spec.gains.items())}
    layout, index = None, -1
    if isinstance(world, dict):
        layout = dict(world['random'])
        index = flight % layout['layouts'] if layout['layouts'] else flight
        world = 'random'
    planner = str(spec.planner.draw(rng))  # drawn last: a spec without it draws what it drew before
    poses: tuple[tuple[float, ...], ...] = ()
    if spec.spawn or spec.goal:
        pose_rng = np.random.default_rng(np.random.SeedSequence((int(spec.seed), int(flight), 1)))
        axes = [spec.spawn.get(a) for a in SPAWN_AXES] + [spec.goal.get(a) for a in GOAL_AXES]
        poses = tuple(tuple(math.nan if d is None else float(d.draw(pose_rng)) for d in axes)
                      for _ in range(POSE_ATTEMPTS))
    angle = math.radians(direction)
    return FlightParams(
        flight=int(flight), seed=flight_seed(spec.seed, flight), world=str(world), layout=layout,
        layout_index=index, mission=str(mission), controller=str(controller), model_scale=model_scale,
        wind_speed=speed, wind_direction_deg=direction, wind_x=speed * math.cos(angle),
        wind_y=speed * math.sin(angle), wind_z=wind_z, motor_time_constant_scale=tau_scale,
        gains=drawn.get(str(controller), {}), time_limit=spec.time_limit, sim_margin=spec.sim_margin,
        planner=planner, poses=poses)
