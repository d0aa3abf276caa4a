"""Eqs. (2.1)-(2.3) against hand-computed values, and the integration loop against them."""
import math

import numpy as np
import pytest

from quad_control.planning import potentials
from quad_control.planning.config import PlannerConfig
from quad_control.planning.kinematics import Samples, at_rest, braking_acceleration, step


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


def test_step_is_a_jerk_limited_step():
    cfg = PlannerConfig(maxAcc=2.0, maxJerk=10.0)
    state = at_rest(0.0, 0.0, -1.0, 0.0)
    # Desired 0.3 m/s north from rest with dt = 0.01: the acceleration grows by maxJerk dt = 0.1 m/s^2, the
    # velocity by dt (0 + 0.1) / 2 and the position by dt^2 (2 * 0 + 0.1) / 6.
    nxt = step(state, (0.3, 0.0, 0.0), 0.0, 0.01, cfg)
    assert nxt[8] == pytest.approx(0.1)
    assert nxt[4] == pytest.approx(0.0005)
    assert nxt[0] == pytest.approx(0.01 ** 2 * 0.1 / 6)
    assert nxt[9:] == (0.0, 0.0, 0.0) and nxt[5:8] == (0.0, 0.0, 0.0) and math.isclose(nxt[2], -1.0)


@pytest.mark.parametrize('dt', [0.002, 0.006, 0.01])
@pytest.mark.parametrize('cap', [0.0, 0.3])
def test_step_reaches_the_desired_velocity_exactly_without_overshoot(dt, cap):
    cfg = PlannerConfig(maxAcc=2.0, maxJerk=10.0, maxVel_p=cap, maxVel_o=0.5)
    state = at_rest(0.0, 0.0, -1.0, 0.0)
    states = []
    for _ in range(int(1.0 / dt)):
        state = step(state, (0.0, 0.3, 0.0), -0.5, dt, cfg)
        states.append(state)
    states = np.array(states)
    # Time-optimal under the bounds: 0.3 m/s < maxAcc^2 / maxJerk, so a triangle of 2 sqrt(0.3 / 10) = 0.35 s;
    # at the speed cap the approach brakes at half the jerk (measured 0.42 s).
    done = int(np.argmax((states[:, 5] == 0.3) & (states[:, 9] == 0.0)))
    optimal = 2 * math.sqrt(0.3 / 10.0)
    assert states[done, 5] == 0.3 and done * dt <= (optimal if cap == 0 else 0.45) + 3 * dt
    assert np.all(np.diff(states[:, 5]) >= 0) and states[:, 5].max() == 0.3
    assert np.abs(np.diff(np.concatenate([[0.0], states[:, 9]]))).max() <= 10.0 * dt * (1 + 1e-12)
    # The yaw rate likewise (0.5 rad/s, in rad/s^2 and rad/s^3).
    assert states[-1, 7] == -0.5 and states[-1, 11] == 0.0 and states[:, 7].min() >= -0.5


@pytest.mark.parametrize('r', [1e-6, 4e-5, 1e-4, 1e-3, 0.01, 0.3, 3.0])
def test_braking_acceleration_lands_on_the_desired_velocity(r):
    # The step to m then ramping down by maxJerk dt per step adds exactly r to the velocity.
    dt, jerk = 0.002, 10.0
    m = braking_acceleration(r, dt, jerk)
    added, a = 0.5 * dt * m, m
    while a > 0:
        down = max(a - jerk * dt, 0.0)
        added += 0.5 * dt * (a + down)
        a = down
    assert added == pytest.approx(r, rel=1e-12, abs=1e-18)


def test_the_samples_grow_while_their_arrays_are_held():
    """Samples.as_arrays copies: a numpy view would export the array's buffer, and the next sample would raise
    BufferError while anything held the view (it did in a campaign flight on a Dask worker)."""
    samples = Samples()
    samples.add(0.0, at_rest(1.0, 2.0, -1.0, 0.5))
    held = samples.as_arrays()
    samples.add(0.01, at_rest(1.5, 2.0, -1.0, 0.5))
    assert len(samples) == 2 and held['x'].tolist() == [1.0]
    assert samples.as_arrays()['x'].tolist() == [1.0, 1.5]
    assert samples.column('x', 1).tolist() == [1.5] and samples.column('dt').tolist() == [0.0, 0.01]
