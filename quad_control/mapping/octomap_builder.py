"""``build_octo``'s core: an SDF world -> OctoMap .bt file (report section 1.3; docs/ROS_API.md, World building).

:mod:`quad_control.mapping.voxelize` samples the bounding box's leaves in PyBullet; here the occupied leaves are
inserted as hits and every other leaf of the box as a miss, so the ``.bt`` tells free space from unknown as the
original's octomap did, and the tree is written with octomap-python (pruned, maximum likelihood), all or nothing.
"""
import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from quad_control import PACKAGE_DIR
from quad_control.config import Config, param
from quad_control.mapping.voxelize import BoundingBox, OctomapBuildError, VoxelGrid, voxelize_world
from quad_control.world import parse_sdf, resolve_world

OCTO_DIR = os.path.join(PACKAGE_DIR, 'worlds', 'octo')


@dataclass(frozen=True)
class OctomapBuildConfig(Config):
    """Parameters of ``build_octo`` (private ROS parameters of the same names; world ENU, metres).

    The box and the leaf are checked together by :meth:`BoundingBox.leaf_range` (empty or inverted box, leaf,
    number of leaves), the one place every caller of the voxelizer goes through.
    """

    world: str = param('arena', doc='World name in worlds/ or a path to an SDF file.')
    output: str = param('', doc='Path of the .bt to write; empty = worlds/octo/<world>.bt.')
    center_x: float = param(0.0, unit='m', doc='Bounding box centre, x.')
    center_y: float = param(0.0, unit='m', doc='Bounding box centre, y.')
    center_z: float = param(2.51, unit='m', doc='Bounding box centre, z (2.51 keeps the ground at z = 0 out of '
                                                'the box).')
    size_x: float = param(20.0, unit='m', doc='Bounding box size along x.')
    size_y: float = param(20.0, unit='m', doc='Bounding box size along y.')
    size_z: float = param(5.0, unit='m', doc='Bounding box size along z.')
    leaf_size: float = param(0.1, unit='m', doc='OctoMap leaf (resolution).')
    rays_per_leaf: int = param(2, doc='Sampling lines per leaf side along each axis (n x n per leaf; 2 catches '
                                     'overlaps beyond a quarter leaf).')

    @property
    def box(self) -> BoundingBox:
        """The bounding box to voxelise (world ENU)."""
        return BoundingBox((self.center_x, self.center_y, self.center_z), (self.size_x, self.size_y, self.size_z))


def default_octomap_path(world: str) -> str:
    """worlds/octo/<name>.bt for a world given by name or by path."""
    name = os.path.splitext(os.path.basename(world))[0]
    return os.path.join(OCTO_DIR, f'{name}.bt')


def write_octree(grid: VoxelGrid, path: str, chunk: int = 1_000_000) -> Any:
    """Write ``grid`` as an OctoMap binary tree (.bt) at ``path``, atomically (temp file, then rename).

    Occupied leaves get a hit, the box's other leaves a miss; ``writeBinary`` stores the maximum-likelihood,
    pruned tree. Returns the written tree (``octomap.OcTree``).
    """
    import octomap

    tree = octomap.OcTree(grid.leaf)
    for mask, hit in ((~grid.occupied, False), (grid.occupied, True)):
        points = grid.centres(mask)
        for first in range(0, len(points), chunk):  # bounded memory inside the binding
            tree.updateNodes(points[first:first + chunk], hit, lazy_eval=True)
    tree.updateInnerOccupancy()
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    handle, temp = tempfile.mkstemp(dir=folder, prefix='.', suffix='.bt.tmp')
    os.close(handle)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(temp, 0o666 & ~umask)  # mkstemp's 0600 would make the .bt private to its builder
    try:
        if not tree.writeBinary(temp.encode()):
            raise OctomapBuildError(f'octomap could not write {temp}')
        os.replace(temp, path)
    finally:
        if os.path.exists(temp):
            os.remove(temp)
    return tree


def build_octomap(config: OctomapBuildConfig,
                  log: Callable[[str], None] | None = None) -> tuple[str, VoxelGrid]:
    """``build_octo``: world -> .bt. Returns ``(path, VoxelGrid)``; nothing is written on an error.

    Raises
    ------
    quad_control.world.WorldError : unknown or malformed world.
    OctomapBuildError : bad box, leaf or rays_per_leaf, or the file cannot be written.
    """
    log = log or (lambda message: None)
    config.box.leaf_range(config.leaf_size)  # validate before any work
    world_path = resolve_world(config.world)
    models = parse_sdf(world_path)
    output = config.output or default_octomap_path(world_path)
    if os.path.isdir(output):
        raise OctomapBuildError(f'output {output} is a directory, expected a .bt file path')
    log(f'world {world_path}: {sum(len(m.shapes) for m in models)} shapes in {len(models)} models')
    grid, n_rays = voxelize_world(models, config.box, config.leaf_size, log, config.rays_per_leaf)
    try:
        tree = write_octree(grid, output)
    except OSError as err:
        raise OctomapBuildError(f'cannot write {output}: {err}') from None
    log(f'wrote {output}: {tree.getNumLeafNodes()} leaves, resolution {tree.getResolution()} m')
    return output, grid
