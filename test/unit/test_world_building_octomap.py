"""Octomap building (issue 6, step 1): leaves occupied exactly where the bodies are, a real .bt, bad input."""
import os
import shutil
import subprocess

import numpy as np
import octomap
import pytest
from test_world_building_helpers import box, cylinder, sphere, write_world

from quad_control.frames import euler_to_rotation
from quad_control.mapping.octomap_builder import OctomapBuildConfig, build_octomap
from quad_control.mapping.voxelize import BoundingBox, OctomapBuildError, voxelize_world
from quad_control.world import WorldError, parse_sdf

LEAF = 0.1
SMALL = dict(center_x=0.0, center_y=0.0, center_z=0.5, size_x=2.0, size_y=2.0, size_z=1.0, leaf_size=LEAF)


def grid_of(tmp_path, models, ground=True, **box_kwargs):
    config = OctomapBuildConfig(**{**SMALL, **box_kwargs})
    world = write_world(tmp_path / 'w.world', models, ground=ground)
    grid, _ = voxelize_world(parse_sdf(world), config.box, config.leaf_size)
    return grid


def leaf_boxes(grid):
    """Lower and upper corners (nx, ny, nz, 3) [m] of every leaf of the grid."""
    index = np.stack(np.indices(grid.occupied.shape), axis=-1) + grid.index_lo
    return index * grid.leaf, (index + 1) * grid.leaf


def test_box_leaf_range_follows_octomap_keys_inclusive():
    # 20 m at 0.1 m spans keys -100 .. 100: 201 leaves, the grid the 201 x 201 map is made of.
    lo, hi = BoundingBox((0, 0, 2.51), (20, 20, 5)).leaf_range(0.1)
    assert lo.tolist() == [-100, -100, 0] and hi.tolist() == [100, 100, 50]


def test_aligned_box_fills_exactly_its_leaves(tmp_path):
    grid = grid_of(tmp_path, [box('b', (0.15, 0.1, 0.35, 0, 0, 0), (0.3, 0.2, 0.5))])
    expected = np.zeros_like(grid.occupied)
    i0 = -grid.index_lo
    expected[i0[0]:i0[0] + 3, i0[1]:i0[1] + 2, i0[2] + 1:i0[2] + 6] = True  # [0, .3] x [0, .2] x [.1, .6]
    assert grid.occupied.sum() == 3 * 2 * 5
    np.testing.assert_array_equal(grid.occupied, expected)


def test_offset_box_fills_every_leaf_it_overlaps(tmp_path):
    # [0.025, 0.375] x [0.025, 0.275] x [0.125, 0.675] overlaps 4 x 3 x 6 leaves, the outer ones by a quarter.
    low, high = np.array([0.025, 0.025, 0.125]), np.array([0.375, 0.275, 0.675])
    grid = grid_of(tmp_path, [box('b', (*(low + high) / 2, 0, 0, 0), high - low)])
    lo, hi = leaf_boxes(grid)
    assert grid.occupied.sum() == 4 * 3 * 6
    np.testing.assert_array_equal(grid.occupied, np.all((lo < high) & (hi > low), axis=-1))


@pytest.mark.parametrize('per_leaf, crossed_count', [(1, 36), (2, 72)])
def test_leaves_only_grazed_between_their_lines_stay_free(tmp_path, per_leaf, crossed_count):
    # [0.07, 0.33] x [0.07, 0.23] x [0.17, 0.63] overlaps its outer leaves by 3 cm. A leaf is occupied when one
    # of its per_leaf x per_leaf lines along x, y or z crosses the box: the centre lines (0.05 into a leaf) miss
    # a 3 cm overlap, so leaves overlapped so on two axes stay free; lines at 0.025 and 0.075 catch them all.
    low, high = np.array([0.07, 0.07, 0.17]), np.array([0.33, 0.23, 0.63])
    models = [box('b', (*(low + high) / 2, 0, 0, 0), high - low)]
    grid, _ = voxelize_world(parse_sdf(write_world(tmp_path / 'w.world', models)),
                             OctomapBuildConfig(**SMALL).box, LEAF, rays_per_leaf=per_leaf)
    lo, hi = leaf_boxes(grid)
    overlap = (lo < high) & (hi > low)
    spread = (np.arange(per_leaf) + 0.5) / per_leaf * LEAF
    line_in = np.zeros(overlap.shape, dtype=bool)  # some line position of the leaf lies inside, per axis
    for offset in spread:
        line_in |= (lo + offset > low) & (lo + offset < high)
    crossed = np.zeros_like(grid.occupied)
    for axis in range(3):
        others = [a for a in range(3) if a != axis]
        crossed |= overlap[..., axis] & np.all(line_in[..., others], axis=-1)
    assert np.all(overlap, axis=-1).sum() == 72 and crossed.sum() == crossed_count
    np.testing.assert_array_equal(grid.occupied, crossed)


def test_sphere_is_filled_between_its_inner_and_outer_leaves(tmp_path):
    centre, radius = np.array([0.02, -0.04, 0.5]), 0.33
    grid = grid_of(tmp_path, [sphere('s', (*centre, 0, 0, 0), radius)])
    lo, hi = leaf_boxes(grid)
    nearest = np.clip(centre, lo, hi)  # the point of each leaf nearest to the centre
    touches = np.linalg.norm(nearest - centre, axis=-1) <= radius
    centre_inside = np.linalg.norm((lo + hi) / 2 - centre, axis=-1) < radius
    assert np.all(grid.occupied <= touches), 'a leaf the sphere does not touch is occupied'
    assert np.all(centre_inside <= grid.occupied), 'a leaf whose centre is inside the sphere is free'
    volume = grid.occupied.sum() * LEAF ** 3
    assert 4 / 3 * np.pi * radius ** 3 < volume < 4 / 3 * np.pi * (radius + np.sqrt(3) * LEAF) ** 3


def test_rotated_box_keeps_its_volume_to_a_leaf(tmp_path):
    rpy, size, centre = (0.2, 0.1, 0.5), np.array([0.8, 0.3, 0.4]), np.array([0.1, -0.2, 0.5])
    grid = grid_of(tmp_path, [box('b', (*centre, *rpy), size)])
    lo, hi = leaf_boxes(grid)
    local = ((lo + hi) / 2 - centre) @ euler_to_rotation(*rpy)  # world -> box frame, row vectors
    outside = np.linalg.norm(np.maximum(np.abs(local) - size / 2, 0), axis=-1)
    inside = np.all(np.abs(local) < size / 2, axis=-1)
    assert np.all(inside <= grid.occupied), 'a leaf whose centre is inside the box is free'
    assert outside[grid.occupied].max() <= np.sqrt(3) / 2 * LEAF, 'an occupied leaf lies off the box'


def test_ground_plane_stays_out_and_thin_slab_between_leaf_centres_is_found(tmp_path):
    # The ground (z = 0) only touches the lowest layer's boundary; a 3 cm slab at z in [0.56, 0.59] lies
    # between the centre heights 0.55 and 0.65, so only the vertical rays can see it.
    grid = grid_of(tmp_path, [box('slab', (0.0, 0.0, 0.575, 0, 0, 0), (0.4, 0.4, 0.03))])
    layers = grid.occupied.sum(axis=(0, 1))
    assert layers[5] == 16 and layers.sum() == 16  # layer 5 spans z in [0.5, 0.6)


@pytest.mark.parametrize('normal, height', [((0, 0, 1), 0.25), ((0, 0.6, 0.8), 0.4)])
def test_plane_fills_the_leaves_reaching_behind_it(tmp_path, normal, height):
    plane = (f'<model name="p"><static>true</static><pose>0 0 {height} 0 0 0</pose><link name="l">'
             f'<collision name="c"><geometry><plane><normal>{" ".join(map(str, normal))}</normal></plane>'
             '</geometry></collision></link></model>')
    grid = grid_of(tmp_path, [plane], ground=False)
    lo, hi = leaf_boxes(grid)
    corners = np.stack([np.where(np.array(bits, dtype=bool), hi, lo) for bits in np.ndindex(2, 2, 2)])
    behind = ((corners - [0, 0, height]) @ np.asarray(normal, dtype=float)).min(axis=0) < -1e-9
    assert behind.any() and not behind.all()
    np.testing.assert_array_equal(grid.occupied, behind)
    if normal == (0, 0, 1):
        assert grid.occupied.sum(axis=(0, 1)).tolist()[:4] == [441, 441, 441, 0]  # z < 0.3: 21 x 21 leaves


def test_bodies_entered_at_the_same_point_are_both_filled(tmp_path):
    # Like the arena's wall corners: rays along +x enter both boxes at x = -0.6 (the same ray fraction).
    models = [box('a', (-0.55, 0.0, 0.5, 0, 0, 0), (0.1, 1.0, 1.0)),
              box('b', (-0.1, 0.45, 0.5, 0, 0, 0), (1.0, 0.1, 1.0))]
    grid = grid_of(tmp_path, models, ground=False)
    lo, hi = leaf_boxes(grid)
    in_a = np.all((lo < [-0.5, 0.5, 1.0]) & (hi > [-0.6, -0.5, 0.0]), axis=-1)
    in_b = np.all((lo < [0.4, 0.5, 1.0]) & (hi > [-0.6, 0.4, 0.0]), axis=-1)
    assert grid.occupied.sum() == 100 + 100 - 10
    np.testing.assert_array_equal(grid.occupied, in_a | in_b)


def test_octree_file_round_trip_and_debian_tools(tmp_path):
    world = write_world(tmp_path / 'w.world', [cylinder('c', (0.3, -0.2, 0.5, 0, 0, 0), 0.25, 0.6)])
    output = tmp_path / 'octo' / 'w.bt'
    path, grid = build_octomap(OctomapBuildConfig(world=world, output=str(output), **SMALL))
    assert path == str(output) and os.listdir(output.parent) == ['w.bt']  # no temporary file left
    tree = octomap.OcTree(0.1)
    assert tree.readBinary(str(output).encode())
    assert tree.getResolution() == pytest.approx(LEAF)
    centres = grid.centres(np.ones_like(grid.occupied))
    states = np.array([tree.isNodeOccupied(tree.search(c)) for c in centres]).reshape(grid.occupied.shape)
    np.testing.assert_array_equal(states, grid.occupied)  # every box leaf known, occupied as sampled
    np.testing.assert_allclose(tree.getMetricMin(), grid.index_lo * LEAF, atol=1e-6)
    if shutil.which('convert_octree') is None:
        pytest.skip('octomap-tools not installed: convert_octree unavailable (apt-get install octomap-tools)')
    converted = tmp_path / 'w.ot'
    run = subprocess.run(['convert_octree', str(output), str(converted)], capture_output=True, timeout=30)
    assert run.returncode == 0, run.stderr
    back = octomap.OcTree.read(str(converted).encode())
    assert back.getNumLeafNodes() == tree.getNumLeafNodes() and back.size() == tree.size()
    if shutil.which('bt2vrml') is None:
        pytest.skip('octomap-tools not installed: bt2vrml unavailable (apt-get install octomap-tools)')
    run = subprocess.run(['bt2vrml', str(output)], capture_output=True, timeout=30)
    assert run.returncode == 0, run.stderr
    assert (output.parent / 'w.bt.wrl').stat().st_size > 0


@pytest.mark.parametrize('override, message', [
    (dict(size_x=0.0), 'empty'), (dict(size_z=-5.0), 'inverted'), (dict(leaf_size=0.0), 'leaf size'),
    (dict(leaf_size=-0.1), 'leaf size'),  # a NaN leaf is refused by the config itself (test_config.py)
    (dict(leaf_size=0.0005), 'more than'), (dict(center_x=4000.0), 'OctoMap can address'),
    (dict(rays_per_leaf=0), 'rays_per_leaf')])
def test_bad_box_or_leaf_is_refused_and_nothing_written(tmp_path, override, message):
    output = tmp_path / 'out' / 'x.bt'
    config = OctomapBuildConfig(**{**SMALL, **override, 'output': str(output)})
    with pytest.raises(OctomapBuildError, match=message):
        build_octomap(config)
    assert not output.parent.exists()


def test_unknown_world_is_refused_and_nothing_written(tmp_path):
    output = tmp_path / 'x.bt'
    with pytest.raises(WorldError, match="unknown world 'atlantis'"):
        build_octomap(OctomapBuildConfig(world='atlantis', output=str(output)))
    assert not output.exists()
