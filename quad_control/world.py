"""The SDF world loader shared by the simulator and the octomap builder.

An SDF world (``worlds/NAME.world``) is parsed into :class:`WorldModel` objects holding primitive collision
shapes (box, cylinder, sphere, plane) with their poses composed into the world ENU frame
(model pose * link pose * collision pose). The simulator spawns them in PyBullet; the map builders can also
reason on the exact geometry. Meshes are not supported: a clear :class:`WorldError` names the model.
"""
import os
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from quad_control import PACKAGE_DIR
from quad_control.frames import euler_to_rotation, rotation_to_quaternion
from quad_control.types import Matrix3, Vector3

WORLDS_DIR = os.path.join(PACKAGE_DIR, 'worlds')


class WorldError(ValueError):
    """The world cannot be found or its SDF is malformed/unsupported."""


@dataclass(frozen=True)
class Shape:
    """A primitive collision shape placed in world ENU.

    Attributes
    ----------
    kind : 'box' | 'cylinder' | 'sphere' | 'plane'.
    size : box (3,) full extents [m]; cylinder (radius, length); sphere (radius,); plane (nx, ny, nz) normal.
    position : (3,) world ENU centre [m].
    rotation : (3, 3) shape frame -> world ENU.
    """

    kind: str
    size: tuple[float, ...]
    position: Vector3
    rotation: Matrix3


@dataclass(frozen=True)
class WorldModel:
    """A model of the world: its name, whether it is static, and its collision shapes."""

    name: str
    static: bool
    shapes: tuple[Shape, ...]


def resolve_world(name_or_path: str) -> str:
    """Path of a world given by name (``arena`` -> ``worlds/arena.world``) or by a file path."""
    candidates = [name_or_path, os.path.join(WORLDS_DIR, name_or_path),
                  os.path.join(WORLDS_DIR, f'{name_or_path}.world')]
    for path in candidates:
        if os.path.isfile(path):
            return os.path.abspath(path)
    known = sorted(f[:-6] for f in os.listdir(WORLDS_DIR) if f.endswith('.world'))
    raise WorldError(f'unknown world {name_or_path!r}: not a file, nor one of {known} in {WORLDS_DIR}')


def _pose(element: ET.Element, what: str) -> tuple[Vector3, Matrix3]:
    """(position (3,), rotation (3, 3)) of an element's <pose> child (identity when absent)."""
    pose = element.find('pose')
    if pose is None or not (pose.text or '').strip():
        return np.zeros(3), np.eye(3)
    try:
        values = [float(v) for v in (pose.text or '').split()]
    except ValueError:
        values = []
    if len(values) != 6 or not np.all(np.isfinite(values)):
        raise WorldError(f'{what}: <pose> needs 6 finite numbers "x y z roll pitch yaw", got {pose.text!r}')
    return np.array(values[:3]), euler_to_rotation(*values[3:])


def _numbers(element: ET.Element, tag: str, count: int, what: str) -> tuple[float, ...]:
    child = element.find(tag)
    text = child.text if child is not None else None
    try:
        values = tuple(float(v) for v in (text or '').split())
    except ValueError:
        values = ()
    if len(values) != count or not np.all(np.isfinite(values)):
        raise WorldError(f'{what}: <{tag}> needs {count} finite number(s)')
    return values


def _geometry(geometry: ET.Element | None, what: str) -> tuple[str, tuple[float, ...]]:
    """(kind, size) of an SDF <geometry> element."""
    if geometry is None:
        raise WorldError(f'{what}: <collision> without <geometry>')
    if (box := geometry.find('box')) is not None:
        size = _numbers(box, 'size', 3, f'{what} box')
        if min(size) <= 0:
            raise WorldError(f'{what}: box sizes must be positive, got {size}')
        return 'box', size
    if (cyl := geometry.find('cylinder')) is not None:
        size = _numbers(cyl, 'radius', 1, f'{what} cylinder') + _numbers(cyl, 'length', 1, f'{what} cylinder')
        if min(size) <= 0:
            raise WorldError(f'{what}: cylinder radius and length must be positive, got {size}')
        return 'cylinder', size
    if (sphere := geometry.find('sphere')) is not None:
        size = _numbers(sphere, 'radius', 1, f'{what} sphere')
        if size[0] <= 0:
            raise WorldError(f'{what}: sphere radius must be positive')
        return 'sphere', size
    if (plane := geometry.find('plane')) is not None:
        normal = _numbers(plane, 'normal', 3, f'{what} plane') if plane.find('normal') is not None \
            else (0.0, 0.0, 1.0)
        if not any(normal):
            raise WorldError(f'{what}: plane normal must not be zero')
        return 'plane', normal
    kinds = [child.tag for child in geometry]
    raise WorldError(f'{what}: unsupported geometry {kinds} (box, cylinder, sphere and plane are)')


def parse_sdf(path: str) -> list[WorldModel]:
    """Parse an SDF world file into a list of :class:`WorldModel` (poses composed into world ENU)."""
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as err:
        raise WorldError(f'cannot read SDF world {path}: {err}') from None
    world = root.find('world')
    if root.tag != 'sdf' or world is None:
        raise WorldError(f'{path}: expected <sdf><world>...</world></sdf>')
    # A Gazebo <include> (model://ground_plane, ...) would silently leave its model out of the simulation.
    include = next(world.iter('include'), None)
    if include is not None:
        raise WorldError(f'{path}: <include> of {include.findtext("uri", "?").strip()!r} is not supported '
                         f'(write the model inline)')
    models: list[WorldModel] = []
    for model in world.findall('model'):
        name = model.get('name', f'model_{len(models)}')
        static = (model.findtext('static') or 'false').strip().lower() in ('1', 'true')
        p_model, r_model = _pose(model, f'{path}: model {name}')
        shapes = []
        for link in model.findall('link'):
            p_link, r_link = _pose(link, f'{path}: model {name} link {link.get("name")}')
            for collision in link.findall('collision'):
                what = f'{path}: model {name} collision {collision.get("name")}'
                p_col, r_col = _pose(collision, what)
                kind, size = _geometry(collision.find('geometry'), what)
                rotation = r_model @ r_link @ r_col
                position = p_model + r_model @ (p_link + r_link @ p_col)
                shapes.append(Shape(kind, size, position, rotation))
        models.append(WorldModel(name, static, tuple(shapes)))
    return models


def spawn_in_pybullet(models: Iterable[WorldModel], client: int) -> dict[int, str]:
    """Create the models' collision (and matching visual) bodies in a PyBullet client.

    Static models get mass 0 (fixed); a dynamic one gets 1 kg per shape. Planes become an infinite static
    plane. Returns ``{body_id: model_name}``.

    A static body is a plain static collision object (``useMaximalCoordinates``), not a fixed-base multibody:
    Bullet's multibody pipeline works on every multibody at every sub-step, about 0.2 us per body per sub-step,
    so that the arena's seven bodies cost 14 us of each 1 ms physics step (stepSimulation in the report's
    mission: 28 -> 14 us, bench/README.md, bench_campaign.py); the flights are the same to the bit.
    """
    import pybullet  # imported here so that parsing a world needs no PyBullet

    bodies: dict[int, str] = {}
    for model in models:
        for shape in model.shapes:
            kwargs: dict[str, Any]
            if shape.kind == 'plane':
                kwargs = {'shapeType': pybullet.GEOM_PLANE, 'planeNormal': list(shape.size)}
            elif shape.kind == 'box':
                kwargs = {'shapeType': pybullet.GEOM_BOX, 'halfExtents': [s / 2.0 for s in shape.size]}
            elif shape.kind == 'cylinder':
                kwargs = {'shapeType': pybullet.GEOM_CYLINDER, 'radius': shape.size[0], 'height': shape.size[1]}
            else:
                kwargs = {'shapeType': pybullet.GEOM_SPHERE, 'radius': shape.size[0]}
            collision = pybullet.createCollisionShape(physicsClientId=client, **kwargs)
            vis_kwargs = dict(kwargs)
            if 'height' in vis_kwargs:
                vis_kwargs['length'] = vis_kwargs.pop('height')
            visual = pybullet.createVisualShape(physicsClientId=client, rgbaColor=[0.75, 0.72, 0.65, 1.0],
                                                **vis_kwargs)
            body = pybullet.createMultiBody(
                baseMass=0.0 if model.static else 1.0, baseCollisionShapeIndex=collision,
                baseVisualShapeIndex=visual, basePosition=list(shape.position),
                baseOrientation=list(rotation_to_quaternion(shape.rotation)), useMaximalCoordinates=model.static,
                physicsClientId=client)
            bodies[body] = model.name
    return bodies
