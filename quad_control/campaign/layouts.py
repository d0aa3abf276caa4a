"""Random layouts: the arena's ground and walls with N pillars and M boxes placed at random, outside keep-out
zones around the mission's start and goal; written as an SDF world, and its occupancy map rasterised.

The map is rasterised straight from the primitive shapes rather than built through the world-building
pipeline (ray-cast voxels -> OctoMap -> projection, :mod:`quad_control.mapping`), which takes seconds per
world: a cell is occupied when the footprint of a vertical box or cylinder that reaches into the height band
overlaps it (by more than a millionth of a cell), which is the pipeline's rule for leaves of the map's
resolution (its cells cover any occupied leaf). test/unit/test_campaign_layouts.py checks the rasterised
arena against worlds/maps/arena.pgm, which the pipeline built. World frame ENU, metres.
"""
from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from quad_control.mapping.occupancy import FREE, OCCUPIED, OccupancyMap
from quad_control.world import Shape, WorldModel, parse_sdf, resolve_world

BASE_WORLD = 'arena'
"""The world whose ground and walls every random layout keeps (its pillars are replaced)."""
MAP_RESOLUTION = 0.1
MAP_ORIGIN = (-10.0, -10.0, 0.0)
MAP_CELLS = 201
"""The arena map's grid (worlds/maps/arena.yaml): 201 x 201 cells of 0.1 m from ENU (-10, -10)."""
BAND = (0.1, 4.9)
"""Height band [m] of the shapes that occupy the map (buildMap.launch's min_z, max_z)."""
INTERIOR = 6.8
"""Obstacles' centres lie in [-INTERIOR, INTERIOR]^2 (inside the arena's walls at +-7.35 m)."""
HEIGHT = 5.0
"""Height of the pillars and boxes [m] (the arena's pillars')."""
_OVERLAP = 1e-6


class LayoutError(ValueError):
    """A random layout cannot be made (the message says which setting)."""


@dataclass(frozen=True)
class LayoutSpec:
    """How a random layout is drawn.

    Attributes
    ----------
    pillars : number of cylinders; radius : (lo, hi) their radius [m].
    boxes : number of boxes; size : (lo, hi) each horizontal side [m].
    keep_out : least distance [m] from the start and goal (ENU xy) to any obstacle's surface.
    seed : the layout's seed (with the layout index, see :func:`draw_layout`).
    layouts : how many distinct layouts a campaign cycles through (flight % layouts), 0: one per flight.
    """

    pillars: int = 5
    radius: tuple[float, float] = (0.2, 0.4)
    boxes: int = 3
    size: tuple[float, float] = (0.4, 1.2)
    keep_out: float = 1.5
    seed: int = 0
    layouts: int = 0

    def validate(self) -> LayoutSpec:
        if self.pillars < 0 or self.boxes < 0 or self.layouts < 0:
            raise LayoutError('random world: pillars, boxes and layouts must be >= 0')
        for name in ('radius', 'size'):
            lo, hi = getattr(self, name)
            if not (0 < lo <= hi < 3.0):
                raise LayoutError(f'random world: {name} must be [lo, hi] with 0 < lo <= hi < 3 m, got {lo, hi}')
        if not (0 <= self.keep_out < 5.0):
            raise LayoutError(f'random world: keep_out must be in [0, 5) m, got {self.keep_out}')
        return self


def _obstacle(name: str, kind: str, size: tuple[float, ...], xy: np.ndarray) -> WorldModel:
    position = np.array([xy[0], xy[1], HEIGHT / 2.0])
    return WorldModel(name, True, (Shape(kind, size, position, np.eye(3)),))


def _clearance(kind: str, size: tuple[float, ...], xy: np.ndarray, points: np.ndarray) -> float:
    """Least horizontal distance [m] from ``points`` (P, 2) to the footprint of a shape centred at ``xy``."""
    d = points - xy
    if kind == 'cylinder':
        return float(np.min(np.linalg.norm(d, axis=1)) - size[0])
    outside = np.maximum(np.abs(d) - np.array(size[:2]) / 2.0, 0.0)
    return float(np.min(np.linalg.norm(outside, axis=1)))


def draw_layout(spec: LayoutSpec, index: int, keep_clear: np.ndarray, attempts: int = 200) -> list[WorldModel]:
    """The models of layout ``index``: the base world's ground and walls plus random obstacles.

    Parameters
    ----------
    spec : LayoutSpec; its seed and ``index`` seed the generator (numpy SeedSequence((seed, index))).
    keep_clear : (P, 2) ENU points (start, goal) no obstacle may come within ``spec.keep_out`` of.

    Raises LayoutError when an obstacle finds no place in ``attempts`` draws.
    """
    spec.validate()
    rng = np.random.default_rng(np.random.SeedSequence((int(spec.seed), int(index))))
    base = [m for m in parse_sdf(resolve_world(BASE_WORLD)) if not m.name.startswith('pillar')]
    points = np.asarray(keep_clear, dtype=float).reshape(-1, 2)
    models = list(base)
    kinds = ['cylinder'] * spec.pillars + ['box'] * spec.boxes
    for k, kind in enumerate(kinds):
        for _ in range(attempts):
            xy = rng.uniform(-INTERIOR, INTERIOR, size=2)
            if kind == 'cylinder':
                size: tuple[float, ...] = (float(rng.uniform(*spec.radius)), HEIGHT)
            else:
                size = (float(rng.uniform(*spec.size)), float(rng.uniform(*spec.size)), HEIGHT)
            if points.size == 0 or _clearance(kind, size, xy, points) >= spec.keep_out:
                models.append(_obstacle(f'{"pillar" if kind == "cylinder" else "box"}_{k}', kind, size, xy))
                break
        else:
            raise LayoutError(f'random world: no place for obstacle {k} ({kind}) outside the keep-out zone of '
                              f'{spec.keep_out} m after {attempts} draws')
    return models


def _geometry_xml(shape: Shape) -> str:
    if shape.kind == 'plane':
        n = ' '.join(f'{v:g}' for v in shape.size)
        return f'<plane><normal>{n}</normal><size>40 40</size></plane>'
    if shape.kind == 'box':
        return f'<box><size>{" ".join(repr(float(v)) for v in shape.size)}</size></box>'
    if shape.kind == 'cylinder':
        return f'<cylinder><radius>{shape.size[0]!r}</radius><length>{shape.size[1]!r}</length></cylinder>'
    return f'<sphere><radius>{shape.size[0]!r}</radius></sphere>'


def write_sdf(models: list[WorldModel], path: str, name: str = 'campaign_layout') -> str:
    """Write ``models`` (static, one shape each, unrotated) as an SDF world; returns ``path``. Written to a
    temporary file then renamed, so that a concurrent reader never sees half a world."""
    lines = ['<?xml version="1.0"?>', '<sdf version="1.6">', f'  <world name="{name}">']
    for model in models:
        for k, shape in enumerate(model.shapes):
            if np.max(np.abs(shape.rotation - np.eye(3))) > 1e-12:
                raise LayoutError(f'model {model.name}: only unrotated shapes are written')
            pose = ' '.join(repr(float(v)) for v in shape.position)
            geometry = _geometry_xml(shape)
            suffix = f'_{k}' if len(model.shapes) > 1 else ''
            lines += [f'    <model name="{model.name}{suffix}">', '      <static>true</static>',
                      f'      <pose>{pose} 0 0 0</pose>', '      <link name="link">',
                      f'        <collision name="collision"><geometry>{geometry}</geometry></collision>',
                      f'        <visual name="visual"><geometry>{geometry}</geometry></visual>',
                      '      </link>', '    </model>']
    lines += ['  </world>', '</sdf>', '']
    tmp = f'{path}.tmp{os.getpid()}'
    with open(tmp, 'w') as stream:
        stream.write('\n'.join(lines))
    os.replace(tmp, path)
    return path


def rasterise(models: list[WorldModel], resolution: float = MAP_RESOLUTION, origin: tuple = MAP_ORIGIN,
              cells: int = MAP_CELLS, band: tuple[float, float] = BAND) -> OccupancyMap:
    """The occupancy map (cells x cells, free or occupied) of the vertical boxes and cylinders of ``models``
    that reach into the height ``band``; planes are ground and occupy nothing. Only unrotated shapes are
    accepted (the layouts' and the arena's), a rotated one raises LayoutError."""
    data = np.full((cells, cells), FREE, dtype=np.int8)
    edges = origin[0] + resolution * np.arange(cells + 1), origin[1] + resolution * np.arange(cells + 1)
    lo_x, hi_x = edges[0][:-1][None, :], edges[0][1:][None, :]
    lo_y, hi_y = edges[1][:-1][:, None], edges[1][1:][:, None]
    eps = _OVERLAP * resolution
    for model in models:
        for shape in model.shapes:
            if shape.kind == 'plane':
                continue
            if np.max(np.abs(shape.rotation - np.eye(3))) > 1e-9:
                raise LayoutError(f'model {model.name}: rasterising supports unrotated shapes only')
            cx, cy, cz = shape.position
            if shape.kind == 'box':
                hx, hy, hz = (s / 2.0 for s in shape.size)
            elif shape.kind == 'cylinder':
                hx = hy = shape.size[0]
                hz = shape.size[1] / 2.0
            else:
                hx = hy = hz = shape.size[0]
            if cz + hz <= band[0] or cz - hz >= band[1]:
                continue
            if shape.kind == 'box':
                mask = ((np.minimum(hi_x, cx + hx) - np.maximum(lo_x, cx - hx) > eps)
                        & (np.minimum(hi_y, cy + hy) - np.maximum(lo_y, cy - hy) > eps))
            else:
                # Circle against cell: distance from the centre to the nearest point of the cell.
                radius = hx if shape.kind == 'cylinder' else shape.size[0]
                dx = np.maximum(np.maximum(lo_x - cx, cx - hi_x), 0.0)
                dy = np.maximum(np.maximum(lo_y - cy, cy - hi_y), 0.0)
                mask = dx ** 2 + dy ** 2 < (radius - eps) ** 2
            data[mask] = OCCUPIED
    return OccupancyMap(data=data, resolution=resolution, origin=tuple(origin))
