"""Shared pieces of the world-building tests (no tests here): an SDF writer and the exact 2D footprints.

The footprint distances are the oracle the maps are checked against: computed from the shapes' SDF geometry
(world ENU), independently of PyBullet and OctoMap.
"""
import numpy as np

from quad_control.world import parse_sdf

GROUND = ('<model name="ground_plane"><static>true</static><link name="link"><collision name="c"><geometry>'
          '<plane><normal>0 0 1</normal></plane></geometry></collision></link></model>')


def box(name, pose, size):
    """SDF of a static box model: pose (x, y, z, roll, pitch, yaw) [m, rad], size (3,) [m]."""
    return _model(name, pose, f'<box><size>{" ".join(map(str, size))}</size></box>')


def cylinder(name, pose, radius, length):
    """SDF of a static upright (before ``pose``'s rotation) cylinder model [m]."""
    return _model(name, pose, f'<cylinder><radius>{radius}</radius><length>{length}</length></cylinder>')


def sphere(name, pose, radius):
    """SDF of a static sphere model [m]."""
    return _model(name, pose, f'<sphere><radius>{radius}</radius></sphere>')


def _model(name, pose, geometry):
    return (f'<model name="{name}"><static>true</static><pose>{" ".join(map(str, pose))}</pose>'
            f'<link name="link"><collision name="c"><geometry>{geometry}</geometry></collision></link></model>')


def write_world(path, models, ground=True):
    """Write an SDF world holding the model snippets ``models`` (and a ground plane); returns ``path``."""
    body = (GROUND if ground else '') + ''.join(models)
    with open(path, 'w') as stream:
        stream.write(f'<?xml version="1.0"?><sdf version="1.6"><world name="test">{body}</world></sdf>')
    return str(path)


def arena_like(pillars, extra=()):
    """The arena's three walls (docs/ROS_API.md, Arena) with pillars of radius 0.25 m, 5 m high, at ``pillars``."""
    walls = [box('wall_north', (0, 7.425, 2.5, 0, 0, 0), (15, 0.15, 5)),
             box('wall_west', (-7.425, 0, 2.5, 0, 0, 0), (0.15, 15, 5)),
             box('wall_east', (7.425, 0, 2.5, 0, 0, 0), (0.15, 15, 5))]
    posts = [cylinder(f'pillar_{i}', (x, y, 2.5, 0, 0, 0), 0.25, 5) for i, (x, y) in enumerate(pillars)]
    return walls + posts + list(extra)


def upright_shapes(world_path, min_z=0.1, max_z=4.9):
    """The boxes and cylinders of a world standing upright (rotated about z only) that reach into the
    height band: the obstacles a 2D map of that band must show."""
    shapes = []
    for model in parse_sdf(world_path):
        for shape in model.shapes:
            if shape.kind not in ('box', 'cylinder'):
                continue
            if not np.allclose(shape.rotation[2], [0, 0, 1]):
                raise ValueError('the footprint oracle handles upright shapes only')
            half_height = (shape.size[2] if shape.kind == 'box' else shape.size[1]) / 2
            if shape.position[2] - half_height < max_z and shape.position[2] + half_height > min_z:
                shapes.append(shape)
    return shapes


def footprint_distance(points, shapes):
    """Distance (N,) [m] from ENU points (N, 2) to the union of the shapes' footprints (0 inside)."""
    points = np.asarray(points, dtype=float)
    best = np.full(len(points), np.inf)
    for shape in shapes:
        offset = points - shape.position[:2]
        if shape.kind == 'cylinder':
            distance = np.maximum(np.linalg.norm(offset, axis=1) - shape.size[0], 0.0)
        else:
            local = offset @ shape.rotation[:2, :2]  # world -> box frame (rotation about z only)
            outside = np.maximum(np.abs(local) - np.asarray(shape.size[:2]) / 2, 0.0)
            distance = np.linalg.norm(outside, axis=1)
        best = np.minimum(best, distance)
    return best


def covered_cells(occupancy, shapes, samples=5):
    """(H, W) bool: the cells of an OccupancyMap that a footprint overlaps (any of ``samples``^2 points
    spread over the cell lies inside a shape)."""
    rows, cols = np.indices(occupancy.data.shape)
    offsets = (np.arange(samples) + 0.5) / samples
    covered = np.zeros(occupancy.data.shape, dtype=bool)
    for du in offsets:
        for dv in offsets:
            x = occupancy.origin[0] + (cols + du) * occupancy.resolution
            y = occupancy.origin[1] + (rows + dv) * occupancy.resolution
            inside = footprint_distance(np.stack([x.ravel(), y.ravel()], axis=1), shapes) == 0
            covered |= inside.reshape(covered.shape)
    return covered


def map_errors(occupancy, shapes):
    """(largest distance from an occupied cell's centre to a footprint, largest distance from a covered
    cell's centre to the nearest occupied cell's centre) [m]: the two directions of the issue's check."""
    from scipy.ndimage import distance_transform_edt

    occupied = occupancy.occupied()
    rows, cols = np.nonzero(occupied)
    centres = occupancy.center_of(np.stack([rows, cols], axis=1))
    invented = footprint_distance(centres, shapes).max(initial=0.0)
    to_occupied = distance_transform_edt(~occupied, sampling=occupancy.resolution)
    missing = to_occupied[covered_cells(occupancy, shapes)].max(initial=0.0)
    return float(invented), float(missing)
