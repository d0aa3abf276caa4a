"""NavigationFunc: a wavefront with a single minimum (the goal) and a descending path."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from quad_control.planning.navigation import NavigationFunc

OFFSETS = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc]


def neighbours(free, r, c):
    h, w = free.shape
    for dr, dc in OFFSETS:
        rr, cc = r + dr, c + dc
        if 0 <= rr < h and 0 <= cc < w and free[rr, cc] and (not (dr and dc) or free[r + dr, c] or free[r, c + dc]):
            yield rr, cc, np.hypot(dr, dc)


def test_empty_grid_values_are_octile_distances():
    nav = NavigationFunc(np.ones((7, 9), dtype=bool), (0, 0))
    r, c = np.indices((7, 9))
    expected = np.maximum(r, c) + (np.sqrt(2) - 1) * np.minimum(r, c)
    assert nav.values == pytest.approx(expected)


def test_path_goes_around_a_wall_without_cutting_its_corner():
    free = np.ones((7, 7), dtype=bool)
    free[1:6, 3] = False  # a wall with gaps at rows 0 and 6
    nav = NavigationFunc(free, (3, 6))
    path = nav.path((3, 0))
    assert tuple(path[0]) == (3, 0) and tuple(path[-1]) == (3, 6)
    assert all(free[r, c] for r, c in path)
    assert min(path[:, 0]) == 0 or max(path[:, 0]) == 6  # through one of the gaps
    steps = np.abs(np.diff(path, axis=0))
    assert steps.max() == 1
    for (r0, c0), (r1, c1) in zip(path[:-1], path[1:], strict=True):
        if r0 != r1 and c0 != c1:
            assert free[r1, c0] or free[r0, c1]


def test_unreachable_start_is_refused():
    free = np.ones((5, 5), dtype=bool)
    free[:, 2] = False
    nav = NavigationFunc(free, (2, 4))
    assert not nav.reachable((2, 0))
    with pytest.raises(ValueError, match='cannot reach'):
        nav.path((2, 0))
    with pytest.raises(ValueError, match='not free'):
        NavigationFunc(free, (0, 2))


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1), st.floats(0.0, 0.45))
def test_no_local_minimum_and_paths_descend(seed, density):
    rng = np.random.default_rng(seed)
    free = rng.random((12, 15)) >= density
    goal = tuple(int(v) for v in rng.integers(0, (12, 15)))
    free[goal] = True
    nav = NavigationFunc(free, goal)
    values = nav.values
    for r, c in zip(*np.nonzero(np.isfinite(values)), strict=True):
        if (r, c) == goal:
            continue
        # Every reachable cell but the goal has a connected neighbour with a strictly smaller value.
        best = min(values[rr, cc] for rr, cc, _ in neighbours(free, r, c))
        assert best < values[r, c]
    reachable = np.argwhere(np.isfinite(values))
    start = tuple(reachable[rng.integers(len(reachable))])
    path = nav.path(start)
    along = values[path[:, 0], path[:, 1]]
    assert np.all(np.diff(along) < 0)
    assert tuple(path[-1]) == goal
