"""A world's map (quad_control.mapping.world_map): the package's when it has one, else built once into a cache
keyed by the world file's SHA-256, never into the package; the box holds the arena's and the world's shapes."""
import os

import numpy as np
import pytest

from quad_control.mapping import world_map as wm
from quad_control.world import Shape, WorldModel, parse_sdf, resolve_world

WORLD = """<?xml version="1.0"?>
<sdf version="1.6"><world name="w">
  <model name="ground"><static>true</static><link name="l"><collision name="c"><geometry><plane>
    <normal>0 0 1</normal></plane></geometry></collision></link></model>
  <model name="tower"><static>true</static><pose>{x} 0 3 0 0 0</pose><link name="l"><collision name="c">
    <geometry><box><size>1 1 6</size></box></geometry></collision></link></model>
</world></sdf>
"""


@pytest.fixture
def fake_pipeline(monkeypatch):
    """Replaces the octomap and projection steps (their own tests run them) by writers of marker files."""
    calls = []

    def octomap(config, log):
        calls.append(('octomap', config))
        os.makedirs(os.path.dirname(config.output), exist_ok=True)  # as write_octree does
        with open(config.output, 'w') as stream:
            stream.write('bt')
        return config.output, None

    def projection(config, log=None):
        calls.append(('map', config))
        path = config.output + '.yaml'
        with open(path, 'w') as stream:
            stream.write('map')
        return path, None

    monkeypatch.setattr(wm, 'build_octomap', octomap)
    monkeypatch.setattr(wm, 'build_map', projection)
    return calls


def test_the_arena_uses_the_package_map(tmp_path, fake_pipeline):
    path, built = wm.world_map('arena', str(tmp_path))
    assert path.endswith(os.path.join('worlds', 'maps', 'arena.yaml')) and not built
    assert fake_pipeline == [] and os.listdir(tmp_path) == []


def test_a_world_outside_the_package_is_built_once_then_cached(tmp_path, fake_pipeline):
    world = tmp_path / 'mine.world'
    world.write_text(WORLD.format(x=0))
    cache = tmp_path / 'cache'
    path, built = wm.world_map(str(world), str(cache))
    assert built and path.startswith(str(cache)) and path.endswith('mine.yaml')
    assert [c[0] for c in fake_pipeline] == ['octomap', 'map']
    assert fake_pipeline[0][1].output == path[:-5] + '.bt' and fake_pipeline[1][1].octomap == path[:-5] + '.bt'
    # Cached: the same map, nothing built; a copy elsewhere of the same bytes too.
    assert wm.world_map(str(world), str(cache)) == (path, False)
    copy = tmp_path / 'elsewhere' / 'mine.world'
    copy.parent.mkdir()
    copy.write_text(WORLD.format(x=0))
    assert wm.world_map(str(copy), str(cache)) == (path, False)
    assert len(fake_pipeline) == 2
    # An edited world is another key: built anew, in another folder.
    world.write_text(WORLD.format(x=1))
    other, built = wm.world_map(str(world), str(cache))
    assert built and os.path.dirname(other) != os.path.dirname(path)


def test_the_box_holds_the_arena_box_and_the_shapes_with_a_margin():
    arena = wm.world_box(parse_sdf(resolve_world('arena')))
    assert (arena.center_x, arena.center_y, arena.center_z) == (0.0, 0.0, 2.51)
    assert (arena.size_x, arena.size_y, arena.size_z) == (20.0, 20.0, 5.0)
    tower = WorldModel('tower', True, (Shape('box', (1.0, 1.0, 6.0), np.array([12.0, 0.0, 3.0]), np.eye(3)),))
    box = wm.world_box([tower])
    lo = np.array([box.center_x, box.center_y, box.center_z]) - 0.5 * np.array([box.size_x, box.size_y, box.size_z])
    hi = lo + np.array([box.size_x, box.size_y, box.size_z])
    np.testing.assert_allclose(lo, [-10.0, -10.0, 0.01], atol=1e-9)
    np.testing.assert_allclose(hi, [12.5 + wm.MARGIN, 10.0, 6.01], atol=0.1 + 1e-9)  # whole leaves
    assert hi[0] >= 12.5 + wm.MARGIN and hi[2] >= 6.0


def test_bounds_of_a_rotated_box():
    quarter = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    low, high = wm.shape_bounds(Shape('box', (4.0, 1.0, 2.0), np.array([1.0, 1.0, 1.0]), quarter))
    np.testing.assert_allclose(low, [0.5, -1.0, 0.0])
    np.testing.assert_allclose(high, [1.5, 3.0, 2.0])


def test_world_files_name_the_octree_the_map_is_built_from(tmp_path, fake_pipeline):
    """The visualizer's voxels and the map server's map come from one resolution: the package's .bt for a
    world of worlds/ with a map, the cache folder's .bt (next to the map) for any other world."""
    arena = wm.world_files('arena', str(tmp_path))
    assert arena.packaged and arena.build is None and os.path.isfile(arena.octree)
    assert arena.octree.endswith(os.path.join('worlds', 'octo', 'arena.bt'))
    assert wm.world_files('obstacles3d', str(tmp_path)).octree.endswith(os.path.join('worlds', 'octo',
                                                                                    'obstacles3d.bt'))
    world = tmp_path / 'mine.world'
    world.write_text(WORLD.format(x=0))
    cache = tmp_path / 'cache'
    files = wm.world_files(str(world), str(cache))
    assert not files.packaged and files.build is not None
    assert not os.path.exists(files.octree) and not cache.exists()  # nothing built by the resolution
    path, built = wm.world_map(str(world), str(cache))
    assert built and path == files.yaml and os.path.isfile(files.octree)
    assert fake_pipeline[0][1].output == files.octree
    # A world of worlds/ without a package map (deadend) is built into the cache like any other.
    deadend = wm.world_files('deadend', str(cache))
    assert not deadend.packaged and deadend.octree.startswith(str(cache))
