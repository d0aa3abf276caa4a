"""The ground phases in the in-process closed loop (PyBullet core, the controller nodes' tick): take-off from
the arena's floor, a short flight, touchdown and rest, with a model 20 % wrong and a 2 N wind in several
horizontal directions; and the contact the URDF gives the vehicle's feet.

Bounds are about 1.5-2x the values measured when they were set (beside each).
"""
import math

import numpy as np
import pytest

from quad_control.control.closed_loop import fly_hop
from quad_control.control.config import controller_model, mission_config
from quad_control.control.flight import Phase
from quad_control.control.hierarchical import Controller
from quad_control.control.passivity import PController
from quad_control.evaluation.mission import MissionCriteria, bounce, touchdown_at
from quad_control.sim.simulator import QuadSimulator
from quad_control.vehicle import load_vehicle


@pytest.fixture(scope='module')
def truth():
    return load_vehicle()


def hop(truth, scale, wind_enu, kind='passivity'):
    """Take off, 1 m up, 1 m north, down to 5 cm, land (PController, or Controller for kind 'hierarchical');
    returns (log, poses, start state)."""
    cfg = mission_config(kind, model_scale=scale)
    law = (PController if kind == 'passivity' else Controller)(cfg, controller_model(cfg, vehicle=truth))
    sim = QuadSimulator(truth, world='arena', spawn_enu=(0.0, -9.0, 0.0), wind_enu=wind_enu, spawn_yaw=math.pi / 2)
    try:
        return fly_hop(sim, law, cfg)
    finally:
        sim.close()


def test_the_urdf_gives_the_feet_a_realistic_friction(truth):
    """Bullet multiplies the two coefficients: 1.6 x the floor's 0.5 = 0.8, which holds the vehicle at rest
    against 0.8 m g = 5.6 N, more than the 3 N of the strongest wind flown."""
    assert truth.lateral_friction * 0.5 == pytest.approx(0.8)
    assert truth.restitution == 0.0


@pytest.mark.parametrize('direction_deg', [0, 45, 90, 135, 180, 225, 270, 315])
def test_a_vehicle_at_rest_holds_against_3_n_of_wind_from_any_direction(truth, direction_deg):
    """Motors off on the arena's floor, 3 N of wind: it neither slides nor tips (friction 0.8 holds 5.6 N; the
    wind's moment about the downwind feet, 3 N x 3 cm, is a tenth of the weight's, 7 N x 0.12 m)."""
    d = math.radians(direction_deg)
    with QuadSimulator(truth, world='arena', spawn_enu=(0.0, -9.0, 0.0),
                       wind_enu=(3.0 * math.cos(d), 3.0 * math.sin(d), 0.0)) as sim:
        sim.settle(0.2)
        start = sim.state().position
        # A first command wakes the settled body (asleep, its state would be frozen): the rotors idle at
        # 0.5 N for 0.1 s, then stop.
        for k in range(2000):
            sim.step(0.5 if k < 100 else 0.0, (0.0, 0.0, 0.0))
        state = sim.state()
    assert np.linalg.norm(state.position[:2] - start[:2]) < 1e-4  # measured 3e-9 m; at friction 0.4 (x 0.5): 5.4 m
    assert state.rotation[2, 2] > math.cos(1e-3)  # level: measured 0 tilt


# Scale 0.8 with the wind from 225 deg: hovering at the last point, 2 cm up and tilted into the wind, the
# vehicle already presses its upwind foot into the floor; the foot drags it (0.06 m/s) while its roll torque
# saturates against the foot's reaction. The touchdown was never confirmed (the thrust's magnitude stayed above
# the hover thrust) and it slid 1 m and lifted off; now a foot down while dragged is a touchdown, and the
# landed thrust is bounded by what friction holds (quad_control/control/flight.py).
@pytest.mark.parametrize('scale, direction', [(0.8, 0.0), (1.2, 0.5 * math.pi), (0.8, 1.25 * math.pi)])
def test_take_off_and_landing_with_20_percent_model_error_and_2_n_of_wind(truth, scale, direction):
    wind = (2.0 * math.cos(direction), 2.0 * math.sin(direction), 0.0)
    log, poses, start = hop(truth, scale, wind)
    phases = set(log.phase)
    # (From 225 deg the touchdown is confirmed at the landing's first step: the foot already drags it.)
    assert {Phase.TRACKING, Phase.LANDED} <= phases and log.phase[-1] is Phase.MOTORS_OFF
    # Whole flight, take-off included.
    max_error, max_landing = BOUNDS[(scale, direction)]
    assert np.nanmax(log.position_error) <= max_error
    # Touchdown: vertical speed as the body comes within 3 mm of its resting height (the mission evaluation's
    # ground_height: after a tilted vehicle touched with one foot and levelled onto the others) and no bounce.
    criteria = MissionCriteria()
    height = start.position[2] - log.position[:, 2]
    _, speed = touchdown_at(log.time, log.position, criteria)
    assert speed <= TOUCHDOWN[(scale, direction)]
    assert bounce(log.position, criteria) <= 5e-4  # measured 1e-5 m
    # At rest on the floor, near the last waypoint.
    assert abs(height[-1]) < 0.001  # measured 0 (on its feet)
    assert np.linalg.norm(log.position[-1, :2] - np.array(poses[-1][:2])) <= max_landing


# Per case: the touchdown speed [m/s] at 3 mm above the resting height, about 1.5x the values measured (beside);
# the issue's bound is 0.15. PController lands on a tilted foot at the flight's torque share
# (landing_torque_share 0.5 in config/controller.yaml): at these three corners the whole authority touched at
# 0.094, 0.227 and 0.061 m/s and rested 1.3-2.0 cm away, but over 24 wind directions in 2 N it kept only 25 of
# 72 landings within the issue's two landing bounds, against 62 at the flight's share (bench/README.md).
TOUCHDOWN = {(0.8, 0.0): 0.14,                # 0.107
             (1.2, 0.5 * math.pi): 0.11,      # 0.080
             (0.8, 1.25 * math.pi): 0.15}     # 0.128 (the issue's bound: the pivot onto the other feet)

# Per case (scale, wind direction): max position error over the whole flight [m] and the resting position's
# horizontal distance to the last waypoint [m], about 1.5x the values measured (beside). The whole-flight error
# is NOT within the issue's 3 cm: between the climb's start and lift-off the thrust nears the weight, friction
# lets go and the vehicle slides 2-4 cm on its feet while it pivots into the wind (at takeoff_torque_share 0.5,
# the flight's: 6.5-17 cm), and after the touchdown 3-5 cm while it pivots from the foot it touched with onto
# the others; see bench/bench_ground_sweep.py.
BOUNDS = {(0.8, 0.0): (0.055, 0.05),               # 0.0352 at 21.99 s, 0.0319
          (1.2, 0.5 * math.pi): (0.065, 0.058),    # 0.0443 at 0.88 s, 0.0376
          (0.8, 1.25 * math.pi): (0.08, 0.075)}    # 0.0520 at 21.86 s, 0.0483


def test_the_hierarchical_controller_lands_gently_in_the_mission_s_wind():
    """Controller, model 10 % under, 1 N along world x (the mission's): touchdown and rest within the issue's
    bounds, and the whole flight within the issue's 3 cm (its take-off's: the integral learns the weight on the
    feet at takeoff_kpi, the wind once the vehicle carries itself)."""
    log, poses, start = hop(load_vehicle(), 0.9, (1.0, 0.0, 0.0), kind='hierarchical')
    assert log.phase[-1] is Phase.MOTORS_OFF
    criteria = MissionCriteria()
    _, speed = touchdown_at(log.time, log.position, criteria)
    assert speed <= 0.14  # measured 0.051 m/s (0.078 at level_rate 0.5)
    assert bounce(log.position, criteria) <= 1e-3  # measured 0.43 mm (kp 60.75: 1e-5 m at kp 8)
    assert np.nanmax(log.position_error) <= 0.03  # measured 0.0213 at 1.6 s (0.1384 at kp 8)
    assert np.linalg.norm(log.position[-1, :2] - np.array(poses[-1][:2])) <= 0.03  # measured 0.0086


def test_model_30_percent_light_and_1_n_from_a_diagonal_within_all_three_of_the_issue_s_bounds(truth):
    """PController, scale 0.7, 1 N from 45 deg: tilted about a diagonal it touches with one foot 0.17 m out and
    pivots onto the others at level_rate (0.35 rad/s; at 0.5: 0.159 m/s); the weight the model misses is learnt
    on the feet (takeoff_kpi; without: 3.11 cm over the whole flight)."""
    log, poses, start = hop(truth, 0.7, (1.0 * math.cos(0.25 * math.pi), 1.0 * math.sin(0.25 * math.pi), 0.0))
    assert log.phase[-1] is Phase.MOTORS_OFF
    assert np.nanmax(log.position_error) <= 0.03  # measured 0.0260 at 1.7 s
    _, speed = touchdown_at(log.time, log.position, MissionCriteria())
    assert speed <= 0.15  # measured 0.139 m/s
    assert np.linalg.norm(log.position[-1, :2] - np.array(poses[-1][:2])) <= 0.05  # measured 0.0054
