"""The SDF world loader (quad_control/world.py): names, the arena's geometry, pose composition, errors, PyBullet."""
import os

import numpy as np
import pybullet
import pytest
from test_world_building_helpers import box, cylinder, sphere, write_world

from quad_control import PACKAGE_DIR
from quad_control.world import WORLDS_DIR, WorldError, parse_sdf, resolve_world, spawn_in_pybullet

ARENA = os.path.join(PACKAGE_DIR, 'worlds', 'arena.world')


def shapes_by_model(path):
    return {model.name: model.shapes for model in parse_sdf(path)}


def test_names_and_paths_resolve_to_the_world_file(tmp_path):
    assert resolve_world('arena') == ARENA == resolve_world('arena.world') == resolve_world(ARENA)
    other = write_world(tmp_path / 'x.world', [])
    assert resolve_world(other) == other
    assert WORLDS_DIR == os.path.join(PACKAGE_DIR, 'worlds')


def test_unknown_world_names_the_known_ones():
    with pytest.raises(WorldError, match=r"unknown world 'atlantis'.*'arena'"):
        resolve_world('atlantis')


def test_arena_is_the_spec_scene():
    # docs/ROS_API.md, Arena: walls 15 x 0.15 x 5 m centred (0, 7.425), (-7.425, 0), (7.425, 0); pillars of radius
    # 0.25 m and height 5 m at (0, -5), (-1, 0), (1.5, 3); everything static, standing on the ground.
    models = parse_sdf(ARENA)
    assert all(model.static for model in models)
    shapes = {model.name: model.shapes[0] for model in models}
    assert shapes['ground_plane'].kind == 'plane' and shapes['ground_plane'].size == (0, 0, 1)
    walls = {'wall_north': ((0, 7.425), (15, 0.15, 5)), 'wall_west': ((-7.425, 0), (0.15, 15, 5)),
             'wall_east': ((7.425, 0), (0.15, 15, 5))}
    for name, (xy, size) in walls.items():
        assert shapes[name].kind == 'box' and shapes[name].size == size
        np.testing.assert_allclose(shapes[name].position, [*xy, 2.5])
    pillars = [shape for name, shape in shapes.items() if name.startswith('pillar')]
    np.testing.assert_allclose(sorted(tuple(s.position) for s in pillars), [(-1, 0, 2.5), (0, -5, 2.5),
                                                                           (1.5, 3, 2.5)])
    assert all(s.kind == 'cylinder' and s.size == (0.25, 5) for s in pillars)
    for shape in shapes.values():
        np.testing.assert_allclose(shape.rotation, np.eye(3))


def test_model_link_and_collision_poses_compose_into_world_enu(tmp_path):
    # Model at (1, 0, 0) turned 90 deg about z, link 1 m ahead along the model's x, collision 0.5 m up, pitched
    # by 90 deg: the shape sits at (1, 1, 0.5) with its own x axis pointing down.
    world = tmp_path / 'w.world'
    world.write_text('<sdf version="1.6"><world name="w"><model name="m"><pose>1 0 0 0 0 1.5707963267948966'
                     '</pose><link name="l"><pose>1 0 0 0 0 0</pose><collision name="c"><pose>0 0 0.5 0 '
                     '1.5707963267948966 0</pose><geometry><box><size>1 2 3</size></box></geometry></collision>'
                     '</link></model></world></sdf>')
    (shape,) = shapes_by_model(str(world))['m']
    np.testing.assert_allclose(shape.position, [1, 1, 0.5], atol=1e-12)
    np.testing.assert_allclose(shape.rotation @ [1, 0, 0], [0, 0, -1], atol=1e-12)
    np.testing.assert_allclose(shape.rotation @ [0, 1, 0], [-1, 0, 0], atol=1e-12)


def test_non_static_models_and_default_names(tmp_path):
    world = tmp_path / 'w.world'
    world.write_text('<sdf><world name="w"><model><link name="l"><collision name="c"><geometry><sphere>'
                     '<radius>0.2</radius></sphere></geometry></collision></link></model></world></sdf>')
    (model,) = parse_sdf(str(world))
    assert model.name == 'model_0' and not model.static and model.shapes[0].size == (0.2,)


@pytest.mark.parametrize('body, message', [
    ('<sdf><world name="w"><model name="m"><pose>1 2 3 4 5</pose></model></world></sdf>', '6 finite numbers'),
    ('<sdf><world name="w"><model name="m"><link name="l"><collision name="c"><geometry><box><size>1 0 1'
     '</size></box></geometry></collision></link></model></world></sdf>', 'must be positive'),
    ('<sdf><world name="w"><model name="m"><link name="l"><collision name="c"><geometry><mesh><uri>a.dae'
     '</uri></mesh></geometry></collision></link></model></world></sdf>', r"unsupported geometry \['mesh'\]"),
    ('<sdf><world name="w"><model name="m"><link name="l"><collision name="c"/></link></model></world></sdf>',
     'without <geometry>'),
    ('<sdf><world name="w"><model name="m"><link name="l"><collision name="c"><geometry><cylinder><radius>1'
     '</radius></cylinder></geometry></collision></link></model></world></sdf>', '<length> needs 1'),
    ('<robot name="r"/>', r'expected <sdf><world>'), ('<sdf><world>', 'cannot read SDF world'),
    # Truncated in the middle of a model, NaN and infinite numbers, an empty file, an unknown shape, an include.
    ('<sdf><world name="w"><model name="m"><link name="l"><collision name="c"><geom', 'cannot read SDF world'),
    ('', 'cannot read SDF world'),
    ('<sdf><world name="w"><model name="m"><pose>0 nan 0 0 0 0</pose></model></world></sdf>', '6 finite numbers'),
    ('<sdf><world name="w"><model name="m"><link name="l"><pose>0 0 inf 0 0 0</pose></link></model></world></sdf>',
     'link l: <pose> needs 6 finite'),
    ('<sdf><world name="w"><model name="m"><link name="l"><collision name="c"><geometry><box><size>1 nan 1'
     '</size></box></geometry></collision></link></model></world></sdf>', '<size> needs 3 finite'),
    ('<sdf><world name="w"><model name="m"><link name="l"><collision name="c"><geometry><sphere><radius>inf'
     '</radius></sphere></geometry></collision></link></model></world></sdf>', '<radius> needs 1 finite'),
    ('<sdf><world name="w"><model name="m"><link name="l"><collision name="c"><geometry><capsule><radius>1'
     '</radius></capsule></geometry></collision></link></model></world></sdf>', r"unsupported geometry \['capsule'\]"),
    ('<sdf><world name="w"><model name="g"><link name="l"><collision name="c"><geometry><plane><normal>0 0 0'
     '</normal></plane></geometry></collision></link></model></world></sdf>', 'normal must not be zero'),
    ('<sdf><world name="w"><include><uri>model://ground_plane</uri></include></world></sdf>',
     r"<include> of 'model://ground_plane' is not supported")])
def test_malformed_worlds_are_refused_with_the_reason(tmp_path, body, message):
    world = tmp_path / 'bad.world'
    world.write_text(body)
    with pytest.raises(WorldError, match=message) as error:
        parse_sdf(str(world))
    assert str(world) in str(error.value)  # the message names the file


def test_spawned_bodies_match_the_parsed_geometry(tmp_path):
    world = write_world(tmp_path / 'w.world', [box('b', (1, 2, 0.5, 0, 0, 0.3), (0.4, 0.2, 1.0)),
                                               cylinder('c', (-1, 0, 1, 0, 0, 0), 0.25, 2),
                                               sphere('s', (0, -1, 0.3, 0, 0, 0), 0.3)])
    client = pybullet.connect(pybullet.DIRECT)
    try:
        bodies = spawn_in_pybullet(parse_sdf(world), client)
        names = {name: body for body, name in bodies.items()}
        assert sorted(names) == ['b', 'c', 'ground_plane', 's']
        for body in bodies:
            assert pybullet.getDynamicsInfo(body, -1, physicsClientId=client)[0] == 0.0  # static: fixed
        lo, hi = (np.array(v) for v in pybullet.getAABB(names['c'], physicsClientId=client))
        np.testing.assert_allclose(lo, [-1.25, -0.25, 0.0], atol=1e-6)
        np.testing.assert_allclose(hi, [-0.75, 0.25, 2.0], atol=1e-6)
        position, orientation = pybullet.getBasePositionAndOrientation(names['b'], physicsClientId=client)
        np.testing.assert_allclose(position, [1, 2, 0.5])
        assert pybullet.getEulerFromQuaternion(orientation)[2] == pytest.approx(0.3)
        hit = pybullet.rayTest([0, -1, 2], [0, -1, -1], physicsClientId=client)[0]
        assert hit[0] == names['s'] and hit[3][2] == pytest.approx(0.6, abs=1e-3)  # top of the sphere
    finally:
        pybullet.disconnect(physicsClientId=client)
