"""Eqs. (2.1)-(2.3) against hand-computed values, and the integration loop against them."""
import math

import numpy as np
import pytest

from quad_control.planning import potentials
from quad_control.planning.config import PlannerConfig
from quad_control.planning.kinematics import step


def test_attractive_paraboloid_within_unit_error():
    # |e| = 0.5 <= 1: f = ka e.
    assert potentials.attractive_force([0.3, 0.4, 0.0], 2.0) == pytest.approx([0.6, 0.8, 0.0])


def test_attractive_cone_beyond_unit_error():
    # |e| = 5 > 1: f = ka e / |e| = 2 (0.6, 0.8, 0).
    assert potentials.attractive_force([3.0, 4.0, 0.0], 2.0) == pytest.approx([1.2, 1.6, 0.0])


def test_attractive_is_continuous_at_unit_error():
    e = np.array([0.6, 0.8, 0.0])
    assert potentials.attractive_force(e * (1 - 1e-9), 1.5) == pytest.approx(potentials.attractive_force(
        e * (1 + 1e-9), 1.5), abs=1e-8)


@pytest.mark.parametrize('gamma, expected', [
    (2.0, 1.0 / 0.25 * (1 / 0.5 - 1 / 2.0)),         # 4 * 1.5 = 6
    (3.0, 1.0 / 0.25 * (1 / 0.5 - 1 / 2.0) ** 2),    # 4 * 2.25 = 9
])
def test_repulsive_inside_range(gamma, expected):
    assert potentials.repulsive_magnitude(0.5, 2.0, 1.0, gamma) == pytest.approx(expected)
    force = potentials.repulsive_force(0.5, [0.0, -1.0], 2.0, 3.0, gamma)
    assert force == pytest.approx([0.0, -3.0 * expected])


@pytest.mark.parametrize('gamma', [2.0, 3.0])
def test_repulsive_vanishes_at_and_beyond_the_range(gamma):
    assert potentials.repulsive_magnitude(2.0, 2.0, 1.0, gamma) == pytest.approx(0.0)
    assert potentials.repulsive_magnitude(2.5, 2.0, 1.0, gamma) == 0.0


def test_total_force_sums_and_caps():
    # f_a = (0, 1, 0) (cone), f_r = (0.5, -0.25): total (0.5, 0.75, 0), |f| = 0.901 -> capped to 0.3.
    f = potentials.total_force([0.0, 2.0, 0.0], [0.5, -0.25], 1.0, 0.0)
    assert f == pytest.approx([0.5, 0.75, 0.0])
    capped = potentials.total_force([0.0, 2.0, 0.0], [0.5, -0.25], 1.0, 0.3)
    assert np.linalg.norm(capped) == pytest.approx(0.3)
    assert capped / 0.3 == pytest.approx(f / np.linalg.norm(f))


def test_step_is_an_acceleration_limited_euler_step():
    cfg = PlannerConfig(maxAcc=2.0)
    state = (0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    # Desired 0.3 m/s north from rest with dt = 0.01: dv limited to 0.02 m/s, x advances dt (0 + 0.02) / 2.
    nxt = step(state, (0.3, 0.0, 0.0), 0.0, 0.01, cfg)
    assert nxt[4] == pytest.approx(0.02)
    assert nxt[0] == pytest.approx(0.01 * 0.01)
    # Unsaturated: v_{k+1} = f_t exactly (the report's Euler step with f_t as velocity).
    moving = (0.0, 0.0, -1.0, 0.0, 0.3, 0.0, 0.0, 0.0)
    nxt = step(moving, (0.29, 0.01, 0.0), 0.0, 0.01, cfg)
    assert nxt[4:6] == pytest.approx((0.29, 0.01))
    assert nxt[0] == pytest.approx(0.01 * (0.3 + 0.29) / 2)
    assert math.isclose(nxt[2], -1.0)
