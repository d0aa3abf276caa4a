"""Random layouts: obstacles outside the keep-out zones, the SDF written reads back, and the rasterised map is
the world-building pipeline's (checked on the arena, whose shipped map the pipeline built)."""
import os

import numpy as np

from quad_control import PACKAGE_DIR
from quad_control.campaign.layouts import LayoutSpec, _clearance, draw_layout, rasterise, write_sdf
from quad_control.mapping.occupancy import load_map
from quad_control.world import parse_sdf, resolve_world

START_GOAL = np.array([[0.0, -9.0], [0.0, 6.0]])  # the report's mission, ENU


def obstacles(models):
    return [m for m in models if m.name.startswith(('pillar_', 'box_'))]


def test_the_rasterised_arena_is_the_pipelines_map():
    shipped = load_map(os.path.join(PACKAGE_DIR, 'worlds', 'maps', 'arena.yaml'))
    mine = rasterise(parse_sdf(resolve_world('arena')))
    assert mine.data.shape == shipped.data.shape and mine.origin == shipped.origin
    assert np.array_equal(mine.data, shipped.data)  # 988 occupied cells, all the same


def test_layouts_keep_clear_of_start_and_goal_and_depend_on_their_seed():
    spec = LayoutSpec(pillars=8, boxes=4, keep_out=1.5, seed=5)
    for index in range(20):
        models = draw_layout(spec, index, START_GOAL)
        obs = obstacles(models)
        assert len(obs) == 12
        for m in obs:
            shape = m.shapes[0]
            assert _clearance(shape.kind, shape.size, shape.position[:2], START_GOAL) >= 1.5
            assert np.all(np.abs(shape.position[:2]) <= 6.8)
        occupancy = rasterise(models)
        rc = occupancy.cell_of(START_GOAL)
        assert not occupancy.occupied()[rc[:, 0], rc[:, 1]].any()
    same = draw_layout(spec, 3, START_GOAL)
    assert [m.shapes[0].position.tolist() for m in obstacles(same)] == \
           [m.shapes[0].position.tolist() for m in obstacles(draw_layout(spec, 3, START_GOAL))]
    other = draw_layout(spec, 4, START_GOAL)
    assert [m.shapes[0].position.tolist() for m in obstacles(same)] != \
           [m.shapes[0].position.tolist() for m in obstacles(other)]


def test_the_written_sdf_reads_back_as_the_same_world(tmp_path):
    models = draw_layout(LayoutSpec(pillars=3, boxes=2, seed=1), 0, START_GOAL)
    path = write_sdf(models, str(tmp_path / 'layout.world'))
    again = parse_sdf(path)
    assert [m.name for m in again] == [m.name for m in models]
    assert np.array_equal(rasterise(again).data, rasterise(models).data)
    # Walls and ground kept, pillars replaced: more occupied cells than the walls alone.
    walls = rasterise([m for m in models if not m.name.startswith(('pillar_', 'box_'))])
    assert rasterise(models).occupied().sum() > walls.occupied().sum() + 3 * 20
