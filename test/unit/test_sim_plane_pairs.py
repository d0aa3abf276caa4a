"""The simulator switches the UAV's collision pair with a ground plane off far above it (a cost saving): the
flight is the same bit for bit as with the pair always on, and the UAV still lands on the plane."""
import numpy as np
import pytest

import quad_control.sim.simulator as simulator
from quad_control.sim.simulator import QuadSimulator
from quad_control.vehicle import load_vehicle


def climb_and_drop(monkeypatch, off_gap):
    """Climb at 1.3 m g for 1.2 s, coast, fall with the motors off and land; (positions (N, 3), pair states)."""
    monkeypatch.setattr(simulator, 'PLANE_PAIR_OFF', off_gap)
    vehicle = load_vehicle()
    with QuadSimulator(vehicle, world='arena', spawn_enu=(0.0, -9.0, 0.0)) as sim:
        sim.settle(0.2)
        positions, states = [], []
        for k in range(3000):
            thrust = 1.3 * vehicle.mass * 9.81 if k < 1200 else 0.0
            sim.step(thrust, (0.0, 0.0, 0.0))
            positions.append(sim.state_enu().position)
            states.append(sim._planes[0][2])
        return np.array(positions), states


def test_switching_the_plane_pair_off_aloft_changes_nothing(monkeypatch):
    switched, states = climb_and_drop(monkeypatch, simulator.PLANE_PAIR_OFF)
    always_on, on_states = climb_and_drop(monkeypatch, float('inf'))
    assert all(on_states) and not all(states) and states[-1]  # off aloft, on again before the landing
    assert switched[:, 2].max() > 2.0  # well above the 0.25 m gap (measured 2.66 m; off from step 681 to 2223)
    np.testing.assert_array_equal(switched, always_on)
    # Landed: at rest on the plane at the settled height (the centre of mass 3 cm up).
    assert switched[-1, 2] == pytest.approx(switched[0, 2], abs=2e-3)
