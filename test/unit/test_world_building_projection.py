"""Octree -> 2D map (issue 6, step 2): the height band, pruned leaves, the grid, unreadable files."""
import os

import numpy as np
import octomap
import pytest

from quad_control.mapping.occupancy import load_map
from quad_control.mapping.projection import (OctreeLeaves, OctreeReadError, ProjectionConfig, build_map,
                                             octree_leaves, project_leaves, read_octree, write_map)

RES = 0.1


def leaves(*rows):
    """OctreeLeaves from rows (x, y, z, size, occupied) [m]."""
    data = np.array(rows, dtype=float).reshape(-1, 5)
    return OctreeLeaves(data[:, :3], data[:, 3], data[:, 4].astype(bool), RES)


def frame(*rows):
    """The rows plus a free 1 m x 1 m floor of leaves at z = 2.05 m, which fixes the map's extent to [0, 1]^2."""
    xy = (np.stack(np.indices((10, 10)), axis=-1).reshape(-1, 2) + 0.5) * RES
    floor = np.column_stack([xy, np.full(100, 2.05), np.full(100, RES), np.zeros(100)])
    return leaves(*rows, *floor)


def test_band_keeps_leaves_whose_height_is_inside():
    # Finest leaves at z = 0.05 (the ground layer) and 4.95 are outside [0.1, 4.9]; 0.15 and 4.85 inside.
    grid = frame((0.05, 0.05, 0.05, RES, 1), (0.15, 0.05, 0.15, RES, 1), (0.25, 0.05, 4.85, RES, 1),
                 (0.35, 0.05, 4.95, RES, 1))
    occupancy = project_leaves(grid, 0.1, 4.9)
    assert occupancy.data.shape == (10, 10) and occupancy.origin == (0.0, 0.0, 0.0)
    assert occupancy.data[0, :4].tolist() == [0, 100, 100, 0]


def test_pruned_leaf_projects_its_whole_footprint_and_its_inner_heights():
    # A 0.4 m leaf centred at z = 0.2 holds finest heights 0.05 .. 0.35: inside the band from 0.1 m.
    grid = frame((0.6, 0.2, 0.2, 0.4, 1))
    occupancy = project_leaves(grid, 0.1, 4.9)
    expected = np.zeros((10, 10), dtype=bool)
    expected[0:4, 4:8] = True  # x in [0.4, 0.8], y in [0, 0.4]
    np.testing.assert_array_equal(occupancy.occupied(), expected)
    assert not project_leaves(grid, 0.36, 4.9).occupied().any()  # above its highest finest centre


def test_occupied_wins_over_free_and_uncovered_cells_are_unknown():
    grid = leaves((0.05, 0.05, 1.05, RES, 0), (0.05, 0.05, 1.15, RES, 1), (0.15, 0.05, 1.05, RES, 0),
                  (0.35, 0.05, 1.05, RES, 0))
    occupancy = project_leaves(grid, 0.1, 4.9)
    assert occupancy.data.tolist() == [[100, 0, -1, 0]]


def test_explicit_grid_coarser_than_the_leaves():
    grid = frame((0.35, 0.75, 1.05, RES, 1))
    occupancy = project_leaves(grid, 0.1, 4.9, resolution=0.2, origin=(-0.2, 0.0), width=8, height=3)
    assert occupancy.data.shape == (3, 8) and occupancy.resolution == 0.2
    assert not occupancy.occupied().any()  # y = 0.75 lies above the 3 rows (0 .. 0.6 m)
    taller = project_leaves(grid, 0.1, 4.9, resolution=0.2, origin=(-0.2, 0.0), width=8, height=4)
    assert np.argwhere(taller.occupied()).tolist() == [[3, 2]]  # x 0.3..0.4 in column [0.2, 0.4)
    assert (taller.data[:, 0] == -1).all() and (taller.data[:, 6:] == -1).all()  # no leaf at x < 0, x > 1
    assert (taller.data[:, 1:6] >= 0).all()


def test_bad_band_or_grid_is_refused():
    grid = frame()
    with pytest.raises(ValueError, match='inverted'):
        project_leaves(grid, 4.9, 0.1)
    with pytest.raises(ValueError, match='resolution'):
        project_leaves(grid, 0.1, 4.9, resolution=-0.1)
    with pytest.raises(ValueError, match='size'):
        project_leaves(grid, 0.1, 4.9, width=0)
    with pytest.raises(ValueError, match='coarser'):
        project_leaves(grid, 0.1, 4.9, resolution=1e-5)  # 1 m at 10 um: 1e10 cells


def test_tree_leaves_are_snapped_onto_the_resolution_grid(tmp_path):
    tree = octomap.OcTree(RES)
    xyz = (np.stack(np.indices((8, 8, 8)), axis=-1).reshape(-1, 3) - 96 + 0.5) * RES  # one 0.8 m block
    tree.updateNodes(xyz, True)
    path = tmp_path / 't.bt'
    assert tree.writeBinary(str(path).encode())
    found = octree_leaves(read_octree(str(path)))
    assert found.sizes.tolist() == [0.8] and found.occupied.all()
    np.testing.assert_allclose(found.lower[0], [-9.6] * 3, rtol=0, atol=1e-12)  # float32 is 2e-7 off


@pytest.mark.parametrize('content, message', [
    (None, 'does not exist'), (b'', 'not an OctoMap'), (b'P5\n10 10\n255\n', 'not an OctoMap'),
    (b'# Octomap OcTree binary file\nid ColorOcTree\nsize 1\nres 0.1\ndata\n', 'lacks'),
    ('truncated', 'truncated or corrupt')])
def test_unreadable_octree_is_refused_and_no_map_written(tmp_path, content, message):
    path = tmp_path / 'bad.bt'
    if content == 'truncated':
        tree = octomap.OcTree(RES)
        tree.updateNodes(np.random.default_rng(0).uniform(-2, 2, (500, 3)), True)
        tree.writeBinary(str(path).encode())
        path.write_bytes(path.read_bytes()[:300])
    elif content is not None:
        path.write_bytes(content)
    config = ProjectionConfig(octomap=str(path), output=str(tmp_path / 'maps' / 'bad'))
    with pytest.raises(OctreeReadError, match=message):
        build_map(config)
    assert not (tmp_path / 'maps').exists()


def test_directory_instead_of_octree_is_refused(tmp_path):
    with pytest.raises(OctreeReadError, match='not a file'):
        read_octree(str(tmp_path))


def test_map_written_whole_or_not_at_all(tmp_path):
    occupancy = project_leaves(frame((0.35, 0.75, 1.05, RES, 1)), 0.1, 4.9)
    path = write_map(occupancy, str(tmp_path / 'm'))
    back = load_map(path)
    np.testing.assert_array_equal(back.data, occupancy.data)
    assert sorted(os.listdir(tmp_path)) == ['m.pgm', 'm.yaml']
    (tmp_path / 'x.pgm').mkdir()  # the image cannot be renamed into place: the YAML must not appear either
    with pytest.raises(OSError):
        write_map(occupancy, str(tmp_path / 'x'))
    assert sorted(os.listdir(tmp_path)) == ['m.pgm', 'm.yaml', 'x.pgm']
