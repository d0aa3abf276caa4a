"""QuadSimulator.contacts() skips Bullet's contact query while the UAV is beyond CONTACT_GAP of every static
world body (a cost saving): its answers equal the query's at every step, through a take-off, a push into a
pillar and a fall onto the ground."""
import numpy as np
import pybullet

import quad_control.sim.simulator as simulator
from quad_control.sim.simulator import QuadSimulator
from quad_control.vehicle import GRAVITY, load_vehicle


QUERY = pybullet.getContactPoints


def queried(sim):
    """The contacts as Bullet reports them (what contacts() returned before it could skip the query)."""
    points = QUERY(bodyA=sim._uav, physicsClientId=sim._client)
    return sorted({sim.world_bodies.get(point[2], f'body_{point[2]}') for point in points})


def test_contacts_equal_the_query_at_every_step(monkeypatch):
    calls = []

    def counted(*args, **kwargs):
        calls.append(1)
        return QUERY(*args, **kwargs)

    vehicle = load_vehicle()
    weight = vehicle.mass * GRAVITY
    with QuadSimulator(vehicle, world='arena', spawn_enu=(0.0, -9.0, 0.0)) as sim:
        sim.settle(0.2)
        monkeypatch.setattr(simulator.pybullet, 'getContactPoints', counted)
        seen, steps = set(), 0
        # Climbing slowly, pushed north (ENU +y) into pillar_1 at (0, -5) by a 3 N wind, then dropped onto the floor.
        for k in range(6000):
            if k == 1500:
                sim.set_wind((0.0, 3.0, 0.0))
            thrust = (1.2 if k < 500 else 0.9 if k < 1000 else 1.0 if k < 4000 else 0.0) * weight
            sim.step(thrust, (0.0, 0.0, 0.0))
            answer = sim.contacts()
            assert answer == queried(sim), f'step {k}'
            seen.update(answer)
            steps += 1
            if k == 3999:
                _, pressed, height = sim.state_enu().position
        skipped = 1.0 - len(calls) / steps
        assert {'ground_plane', 'pillar_1'} <= seen
    print(f'pressed against the pillar at y = {pressed:.3f} m, z = {height:.3f} m; query skipped at {skipped:.3f}')
    assert -5.35 < pressed < -5.25  # stopped by the pillar (0.25 m radius), not through it (measured -5.27)
    # Bullet was asked only near a body: on the floor, along the pillar and on the floor again (measured 0.32).
    assert 0.2 < skipped < 0.6


def test_a_dynamic_world_body_is_always_queried(tmp_path):
    world = tmp_path / 'crate.world'
    world.write_text(
        '<?xml version="1.0"?><sdf version="1.6"><world name="w">'
        '<model name="ground_plane"><static>true</static><link name="l"><collision name="c"><geometry><plane>'
        '<normal>0 0 1</normal><size>20 20</size></plane></geometry></collision></link></model>'
        '<model name="crate"><pose>3 3 0.25 0 0 0</pose><link name="l"><collision name="c"><geometry><box>'
        '<size>0.5 0.5 0.5</size></box></geometry></collision></link></model></world></sdf>')
    with QuadSimulator(load_vehicle(), world=str(world), spawn_enu=(0.0, 0.0, 0.0)) as sim:
        assert not sim._far_from_world()
        sim.reset(spawn_enu=(0.0, 0.0, 5.0))
        assert not sim._far_from_world()


def test_clearance_is_the_gap_to_the_nearest_body():
    with QuadSimulator(load_vehicle(), world='arena', spawn_enu=(0.0, -9.0, 2.0)) as sim:
        # 2 m above the floor (bottom of the UAV), 4 m from pillar_1 and 1.5 m from wall_south: the floor's
        # gap is the bottom's height minus the sphere's extra below it.
        z = sim.state_enu().position[2]
        np.testing.assert_allclose(sim._clearance(), z - sim._radius, atol=1e-9)
        assert sim._far_from_world()
