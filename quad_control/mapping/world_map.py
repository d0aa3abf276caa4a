"""The occupancy map of any SDF world: the package's map for a world of ``worlds/`` that has one, otherwise the
world-building pipeline of report section 1.3 (:func:`~quad_control.mapping.octomap_builder.build_octomap`, then
:func:`~quad_control.mapping.projection.build_map`) run once into a cache keyed by the world file's SHA-256.

The cache never writes into the package: its folder is ``<cache_root>/<first 16 hex digits of the key>/`` (the
map server's default root is ``$ROS_HOME/quad_control/maps``), holding ``<name>.bt``, ``<name>.pgm`` and
``<name>.yaml``. The key hashes the file's bytes with the pipeline's settings, so an edited world, or a changed
box or leaf, builds anew, and a world renamed or moved reuses its map. :func:`world_files` is where the map and
its octree are, for the map server and the visualizer alike. Both writers are atomic (temp file, then
rename), so a build interrupted, or two run at once, never leaves a half map that a later run would take.
"""
from __future__ import annotations

import dataclasses
import hashlib
import os
from collections.abc import Callable, Sequence

import numpy as np
import rospkg  # type: ignore[import-untyped]

from quad_control.mapping.octomap_builder import OctomapBuildConfig, build_octomap, default_octomap_path
from quad_control.mapping.projection import MAPS_DIR, ProjectionConfig, build_map
from quad_control.types import Vector3
from quad_control.world import WORLDS_DIR, Shape, WorldModel, parse_sdf, resolve_world

DEFAULT_BOX = OctomapBuildConfig()
"""The arena's box (world ENU): centre (0, 0, 2.51), 20 x 20 x 5 m, leaf 0.1 m; a world's box contains it."""
MARGIN = 2.0
"""Free space [m] kept around the world's shapes horizontally (the planner's walls need free cells beyond)."""
PIPELINE_VERSION = 1
"""Part of the cache key: raise it when the pipeline's output changes for the same world and settings."""


def shape_bounds(shape: Shape) -> tuple[Vector3, Vector3]:
    """(lower, upper) corners (3,) world ENU [m] of the axis-aligned box around a box, cylinder or sphere."""
    if shape.kind == 'box':
        half = 0.5 * np.asarray(shape.size)
    elif shape.kind == 'cylinder':
        half = np.array([shape.size[0], shape.size[0], 0.5 * shape.size[1]])
    elif shape.kind == 'sphere':
        half = np.full(3, shape.size[0])
    else:
        raise ValueError(f'no bounds for a {shape.kind}')
    extent = np.abs(shape.rotation) @ half
    return shape.position - extent, shape.position + extent


def world_box(models: Sequence[WorldModel], leaf: float = DEFAULT_BOX.leaf_size) -> OctomapBuildConfig:
    """The octomap settings for ``models``: a box holding the arena's box and every non-plane shape with
    :data:`MARGIN` around it horizontally, from just above the ground (as the arena's box: the ground layer
    stays out) to the top of the highest shape, rounded out to whole leaves."""
    base = DEFAULT_BOX.box
    lo = np.array(base.center) - 0.5 * np.array(base.size)
    hi = np.array(base.center) + 0.5 * np.array(base.size)
    for model in models:
        for shape in model.shapes:
            if shape.kind == 'plane':
                continue
            low, high = shape_bounds(shape)
            lo[:2] = np.minimum(lo[:2], low[:2] - MARGIN)
            hi[:2] = np.maximum(hi[:2], high[:2] + MARGIN)
            hi[2] = max(hi[2], high[2])
    size = np.ceil((hi - lo) / leaf - 1e-9) * leaf
    center = lo + 0.5 * size
    return OctomapBuildConfig(center_x=float(center[0]), center_y=float(center[1]), center_z=float(center[2]),
                              size_x=float(size[0]), size_y=float(size[1]), size_z=float(size[2]), leaf_size=leaf)


def package_map(world_path: str) -> str | None:
    """``worlds/maps/<name>.yaml`` for a world file of ``worlds/`` that has one, else None."""
    if os.path.dirname(os.path.abspath(world_path)) != os.path.abspath(WORLDS_DIR):
        return None
    name = os.path.splitext(os.path.basename(world_path))[0]
    path = os.path.join(MAPS_DIR, f'{name}.yaml')
    return path if os.path.isfile(path) else None


def cache_key(world_path: str, config: OctomapBuildConfig, projection: ProjectionConfig) -> str:
    """SHA-256 (hex) of the world file's bytes and the pipeline's settings."""
    digest = hashlib.sha256()
    with open(world_path, 'rb') as stream:
        digest.update(stream.read())
    digest.update(repr((PIPELINE_VERSION, config.box, config.leaf_size, config.rays_per_leaf,
                        projection.occupancy_min_z, projection.occupancy_max_z)).encode())
    return digest.hexdigest()


@dataclasses.dataclass(frozen=True)
class WorldFiles:
    """Where the map and the octree of a world are (they may not be built yet).

    Attributes
    ----------
    world : the SDF file.
    yaml : the map_server YAML (the package's ``worlds/maps/<name>.yaml``, or the cache's).
    octree : the OctoMap (.bt) the map was projected from (``worlds/octo/<name>.bt``, or the cache's).
    packaged : True for a world of ``worlds/`` with a map in the package (nothing to build).
    build : the octomap settings (box, leaf) of a map to build; None when ``packaged``.
    """

    world: str
    yaml: str
    octree: str
    packaged: bool
    build: OctomapBuildConfig | None = None


def default_cache_root() -> str:
    """The maps' cache root map_server and mission_visualizer share: ``$ROS_HOME/quad_control/maps``."""
    return os.path.join(rospkg.get_ros_home(), 'quad_control', 'maps')


def world_files(world: str, cache_root: str) -> WorldFiles:
    """The files of ``world`` (a name in ``worlds/`` or a path to an SDF file): the one resolution the map
    server (its map) and the visualizer (its voxels) share. Builds nothing; raises
    :class:`quad_control.world.WorldError` for an unknown or malformed world."""
    world_path = resolve_world(world)
    name = os.path.splitext(os.path.basename(world_path))[0]
    packaged = package_map(world_path)
    if packaged is not None:
        return WorldFiles(world_path, packaged, default_octomap_path(world_path), True)
    config = world_box(parse_sdf(world_path))
    projection = ProjectionConfig(world=world_path)
    folder = os.path.join(cache_root, cache_key(world_path, config, projection)[:16])
    return WorldFiles(world_path, os.path.join(folder, f'{name}.yaml'), os.path.join(folder, f'{name}.bt'), False,
                      config)


def world_map(world: str, cache_root: str, log: Callable[[str], None] | None = None) -> tuple[str, bool]:
    """The map_server YAML of ``world`` (a name in ``worlds/`` or a path to an SDF file), building it if needed.

    Returns ``(yaml path, built)``: the package's map, a cached one, or one just built into the cache
    (``built`` True). Raises :class:`quad_control.world.WorldError` for an unknown or malformed world and
    ValueError (OctomapBuildError, ...) when the pipeline fails; nothing is left in the cache then.
    """
    log = log or (lambda message: None)
    files = world_files(world, cache_root)
    if files.build is None:
        return files.yaml, False
    if os.path.isfile(files.yaml):
        log(f'map of {files.world}: cached {files.yaml}')
        return files.yaml, False
    config = files.build
    log(f'map of {files.world}: none yet, building it into {os.path.dirname(files.yaml)} (box centre '
        f'({config.center_x:.2f}, {config.center_y:.2f}, {config.center_z:.2f}), size ({config.size_x:.1f}, '
        f'{config.size_y:.1f}, {config.size_z:.1f}) m, leaf {config.leaf_size} m)')
    # The octree first, the map last: a visualizer waiting for the octree finds it whole (both are atomic).
    build_octomap(dataclasses.replace(config, world=files.world, output=files.octree), log)
    output = os.path.splitext(files.yaml)[0]
    path, _ = build_map(ProjectionConfig(world=files.world, octomap=files.octree, output=output), log=log)
    return path, True
