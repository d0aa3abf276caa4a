"""3D distance fields against analytic distances (a sphere, a box), the .bt decoder against octomap-python, and
the obstacles' labelling (26-connectivity, the outer wall first)."""
import numpy as np
import pytest

from quad_control.planning3d.distance import DistanceFields3D
from quad_control.planning3d.octree import OctreeVoxels, read_voxels
from quad_control.planning3d.voxels import label_obstacles, voxel_map

RES = 0.1


def world(occupied_nen, res=RES):
    """A VoxelMap from an (north, east, up) occupancy, lowest corner at the origin."""
    enu = np.ascontiguousarray(np.asarray(occupied_nen).transpose(1, 0, 2))
    return voxel_map(OctreeVoxels(enu, np.ones_like(enu), res, np.zeros(3)))


def centres_grid(shape, res=RES):
    idx = np.indices(shape).reshape(3, -1).T
    return (idx + 0.5) * res


def test_box_distance_and_gradient_match_the_analytic_box():
    occ = np.zeros((40, 40, 30), dtype=bool)
    occ[15:25, 12:28, 0:10] = True  # north [1.5, 2.5], east [1.2, 2.8], up [0, 1.0]
    fields = DistanceFields3D(world(occ), eta_wall=1.0, eta_obst=1.0)
    rng = np.random.default_rng(1)
    grid = rng.uniform([0.3, 0.3, 0.06], [3.7, 3.7, 2.5], size=(2000, 3))
    lo, hi = np.array([1.5, 1.2, 0.0]), np.array([2.5, 2.8, 1.0])
    outside = grid - np.clip(grid, lo, hi)  # from the nearest point of the box, (north, east, up)
    exact = np.linalg.norm(outside, axis=1)
    keep = (exact > 0.15) & (exact < 0.9)
    ned = grid[keep] * [1, 1, -1]
    eta, grad = fields.sample(ned)
    # Trilinear between voxel centres: within a fraction of a voxel of the exact distance to the cube.
    assert np.max(np.abs(eta[:, 0] - exact[keep])) < 0.35 * RES
    expected = outside[keep] / exact[keep][:, None] * [1, 1, -1]  # NED: up -> -down
    cosine = np.sum(grad[:, 0] * expected, axis=1) / np.linalg.norm(grad[:, 0], axis=1)
    assert np.percentile(cosine, 5) > 0.99
    assert cosine.min() > 0.9


def test_sphere_distance_and_gradient_match_the_analytic_sphere():
    n = 50
    centre, radius = np.array([2.5, 2.5, 2.5]), 0.8
    c = centres_grid((n, n, n))
    occ = (np.linalg.norm(c - centre, axis=1) <= radius).reshape(n, n, n)
    fields = DistanceFields3D(world(occ), 1.0, 1.0)
    rng = np.random.default_rng(2)
    direction = rng.normal(size=(1000, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    r = rng.uniform(radius + 0.15, radius + 0.9, size=1000)
    points = centre + direction * r[:, None]
    eta, grad = fields.sample(points * [1, 1, -1])
    # A voxelised sphere is within half a voxel diagonal of the true one.
    assert np.max(np.abs(eta[:, 0] - (r - radius))) < 0.9 * RES
    cosine = np.sum(grad[:, 0] * direction * [1, 1, -1], axis=1) / np.linalg.norm(grad[:, 0], axis=1)
    # The voxelised sphere's facets tilt the gradient by a few degrees at most.
    assert np.median(cosine) > 0.99
    assert np.percentile(cosine, 5) > 0.95
    assert cosine.min() > 0.8
    exact = fields.exact_clearance(points * [1, 1, -1])
    assert np.max(np.abs(exact - (r - radius))) < 0.9 * RES
    assert np.all(exact <= eta[:, 0] + 0.35 * RES)


def test_fields_are_per_obstacle_and_active_sets_cover_the_range():
    occ = np.zeros((60, 30, 20), dtype=bool)
    occ[10:14, 10:14, 0:20] = True
    occ[40:44, 10:14, 0:20] = True
    fields = DistanceFields3D(world(occ), 0.5, 0.5)
    assert len(fields.fields) == 2  # [0]: the northern one (met first: the "wall"), [1]: the southern one
    eta, grad = fields.sample([[1.7, 1.2, -1.0]])  # 0.3 m north of the southern one's north face (1.4)
    assert eta[0, 1] == pytest.approx(0.3, abs=0.02) and eta[0, 0] == np.inf
    assert np.allclose(grad[0, 1], [1.0, 0.0, 0.0], atol=1e-6)
    assert fields.active[15, 12, 10] == 2 and fields.level[15, 12, 10] == 0  # 0.15 m from the southern one
    assert fields.active[38, 12, 10] == 1 and fields.level[38, 12, 10] == 0  # 0.15 m from the northern one
    assert fields.active[22, 12, 10] == 0 and fields.level[22, 12, 10] == 1  # 0.85 m: within twice the range
    assert fields.active[27, 12, 10] == 0 and fields.level[27, 12, 10] == 2  # 1.25 m from both: beyond


def test_obstacles_are_26_connected_and_the_wall_is_met_first():
    occ = np.zeros((10, 10, 5), dtype=bool)
    occ[2, 2, 2] = occ[3, 3, 3] = True  # corner to corner: one obstacle
    occ[9, 0:10, 0:5] = True  # the northmost row: met first by the scan
    occ[5, 7, 0] = True
    labels, obstacles = label_obstacles(occ)
    assert len(obstacles) == 3
    assert obstacles[0].is_wall and obstacles[0].voxels == 50
    assert labels[2, 2, 2] == labels[3, 3, 3]
    assert labels[5, 7, 0] != labels[2, 2, 2]
    assert [o.is_wall for o in obstacles] == [True, False, False]


def test_decoder_matches_octomap_python_on_the_arena():
    from quad_control.mapping.projection import octree_leaves, read_octree
    voxels = read_voxels('worlds/octo/arena.bt')
    leaves = octree_leaves(read_octree('worlds/octo/arena.bt'))
    assert voxels.resolution == pytest.approx(leaves.resolution)
    assert np.allclose(voxels.lower, leaves.lower.min(axis=0))
    expected = int(np.sum(np.round(leaves.sizes[leaves.occupied] / leaves.resolution) ** 3))
    assert int(voxels.occupied.sum()) == expected
    fine = leaves.sizes < 1.5 * leaves.resolution
    idx = np.floor((leaves.centres[fine] - voxels.lower) / voxels.resolution).astype(int)
    assert np.array_equal(voxels.occupied[idx[:, 0], idx[:, 1], idx[:, 2]], leaves.occupied[fine])
    assert voxels.known.all()


def test_decoder_refuses_a_truncated_file(tmp_path):
    from quad_control.mapping.projection import OctreeReadError
    data = open('worlds/octo/arena.bt', 'rb').read()
    path = tmp_path / 'cut.bt'
    path.write_bytes(data[:len(data) // 2])
    with pytest.raises(OctreeReadError, match='truncated'):
        read_voxels(str(path))
    with pytest.raises(OctreeReadError, match='does not exist'):
        read_voxels(str(tmp_path / 'missing.bt'))
