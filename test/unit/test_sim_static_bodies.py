"""The world's static bodies are maximal-coordinate objects (a cost saving, quad_control/world.py): a flight
touching the floor and a pillar is the same bit for bit as with fixed-base multibodies."""
import numpy as np
import pybullet

from quad_control.sim.simulator import QuadSimulator
from quad_control.vehicle import GRAVITY, load_vehicle


def push_into_a_pillar(monkeypatch, maximal):
    """Settle, climb, get pushed north into pillar_1 by a 3 N wind, fall to the floor; the ENU positions."""
    create = pybullet.createMultiBody
    asked = []

    def created(*args, **kwargs):
        asked.append(kwargs.get('useMaximalCoordinates'))
        kwargs['useMaximalCoordinates'] = maximal
        return create(*args, **kwargs)

    monkeypatch.setattr(pybullet, 'createMultiBody', created)
    vehicle = load_vehicle()
    weight = vehicle.mass * GRAVITY
    with QuadSimulator(vehicle, world='arena', spawn_enu=(0.0, -9.0, 0.0)) as sim:
        monkeypatch.setattr(pybullet, 'createMultiBody', create)
        assert asked == [True] * 7  # the arena's static bodies, as world.spawn_in_pybullet creates them
        sim.settle(0.2)
        positions, touched = [], set()
        for k in range(6000):
            if k == 1500:
                sim.set_wind((0.0, 3.0, 0.0))
            sim.step((1.2 if k < 500 else 0.9 if k < 1000 else 1.0 if k < 4000 else 0.0) * weight, (0.0, 0.0, 0.0))
            positions.append(sim.raw_enu()[0])
            touched.update(sim.contacts())
    return np.array(positions), touched


def test_static_bodies_as_maximal_coordinate_objects_change_nothing(monkeypatch):
    maximal, touched = push_into_a_pillar(monkeypatch, True)
    multibody, touched_too = push_into_a_pillar(monkeypatch, False)
    assert touched == touched_too == {'ground_plane', 'pillar_1'}
    np.testing.assert_array_equal(maximal, multibody)
