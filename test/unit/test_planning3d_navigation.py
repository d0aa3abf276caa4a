"""The 3D navigation function (26-connected wavefront): no local minimum, descending paths end at the goal
without touching or cutting blocked cells; the 3D escape around a wall."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from quad_control.planning3d.navigation import OFFSETS, NavigationFunc3D, move_allowed


def random_free(seed, shape=(12, 10, 8), density=0.3):
    rng = np.random.default_rng(seed)
    free = rng.random(shape) > density
    goal = tuple(int(v) for v in rng.integers(0, shape))
    free[goal] = True
    return free, goal


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10 ** 6))
def test_no_local_minimum(seed):
    free, goal = random_free(seed)
    nav = NavigationFunc3D(free, goal)
    values = nav.values
    assert values[goal] == 0.0
    padded = np.pad(values, 1, constant_values=np.inf)
    reachable = np.argwhere(np.isfinite(values))
    best = np.full(len(reachable), np.inf)
    for d in OFFSETS:
        allowed = np.pad(move_allowed(free, tuple(d)), [(max(0, -s), max(0, s)) for s in d],
                         constant_values=False)
        r = reachable
        n = padded[r[:, 0] + 1 + d[0], r[:, 1] + 1 + d[1], r[:, 2] + 1 + d[2]]
        best = np.minimum(best, np.where(allowed[r[:, 0], r[:, 1], r[:, 2]], n, np.inf))
    others = np.any(reachable != goal, axis=1)
    # Every reachable cell but the goal has an allowed neighbour strictly lower: the goal is the only minimum.
    assert np.all(best[others] < values[tuple(reachable[others].T)])
    assert np.all(~np.isfinite(values[~free]))


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10 ** 6))
def test_descending_path_reaches_the_goal_through_free_cells(seed):
    free, goal = random_free(seed)
    nav = NavigationFunc3D(free, goal)
    starts = np.argwhere(np.isfinite(nav.values))
    start = tuple(starts[seed % len(starts)])
    cells = nav.path(start)
    assert tuple(cells[0]) == start and tuple(cells[-1]) == goal
    assert np.all(free[tuple(cells.T)])
    steps = np.diff(cells, axis=0)
    assert np.all(np.abs(steps) <= 1) and np.all(np.any(steps != 0, axis=1))
    assert np.all(np.diff(nav.values[tuple(cells.T)]) < 0)
    for a, d in zip(cells[:-1], steps, strict=True):  # no blocked cell in a move's bounding box
        lo, hi = np.minimum(a, a + d), np.maximum(a, a + d) + 1
        assert free[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]].all()


def test_path_over_a_wall_is_the_shortest():
    free = np.ones((9, 5, 6), dtype=bool)
    free[4, :, :4] = False  # a wall across the grid, 4 cells high: the way is over it
    nav = NavigationFunc3D(free, (8, 2, 0))
    cells = nav.path((0, 2, 0))
    assert cells[:, 2].max() >= 4  # over the wall
    # Climb to the wall's top (3 diagonal moves and one up: a diagonal may not clip the wall's edge), two
    # moves across it, and the same down: 6 sqrt(2) + 4 cells.
    assert nav.values[0, 2, 0] == pytest.approx(6 * np.sqrt(2) + 4)


def test_unreachable_and_bad_goal():
    free = np.ones((5, 5, 5), dtype=bool)
    free[2] = False
    nav = NavigationFunc3D(free, (0, 0, 0))
    assert not nav.reachable((4, 4, 4))
    with pytest.raises(ValueError, match='cannot reach'):
        nav.path((4, 4, 4))
    with pytest.raises(ValueError, match='not free'):
        NavigationFunc3D(free, (2, 0, 0))
