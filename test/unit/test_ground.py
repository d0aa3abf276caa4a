"""The tilt up to which the vehicle stands on its feet (quad_control.ground), checked against PyBullet's shapes."""
import dataclasses
import math

import numpy as np
import pytest

from quad_control import ground
from quad_control.control.flight import FlightManager
from quad_control.sim.probe import lowest_point
from quad_control.vehicle import VehicleModelError, load_vehicle


@pytest.fixture(scope='module')
def model():
    return load_vehicle()


def test_the_hummingbird_stands_on_its_feet_up_to_0_247_rad_along_an_arm(model):
    # The rotor tips (0.27 m out, their bottoms 7.5 mm above the base) against the feet (0.12 m out along
    # the arm, their bottoms 3 cm below): 0.0275 cos(t) + 0.01 = 0.15 sin(t).
    assert ground.tilt_limit(model, 0.0) == pytest.approx(0.2469, abs=2e-4)
    assert ground.wind_limit(model, 0.0) == pytest.approx(1.77, abs=0.01)
    # Across a diagonal the foot is 0.17 m out and the nearest rims 0.22 m.
    assert ground.tilt_limit(model, math.pi / 4) == pytest.approx(0.6734, abs=2e-4)
    assert ground.wind_limit(model, math.pi / 4) == pytest.approx(5.60, abs=0.01)
    tilts, winds = ground.limits(model, np.radians([0.0, 90.0, 180.0, 270.0, 45.0, 135.0]))
    np.testing.assert_allclose(tilts[:4], tilts[0], atol=2e-4)  # the "+" layout: every arm alike
    np.testing.assert_allclose(tilts[4:], tilts[4], atol=2e-4)
    assert np.all(np.diff(ground.limits(model, np.radians(np.arange(0.0, 46.0, 5.0)))[1]) > 0)


@pytest.mark.parametrize('degrees', [0.0, 20.0, 45.0, 90.0, 200.0])
def test_pybullet_finds_the_same_lowest_part(model, degrees):
    """Wherever the hand computation puts a foot or a rotor lower by more than PyBullet's contact margin (about
    1 mm on the discs), PyBullet's closest point to a plane below is on that part."""
    direction = math.radians(degrees)
    limit = ground.tilt_limit(model, direction)
    checked = 0
    for tilt in np.linspace(max(0.0, limit - 0.1), limit + 0.1, 9):
        foot, rotor = ground._depths(model, direction, np.array([tilt]))
        if abs(rotor[0] - foot[0]) < 1.5e-3:
            continue
        point = lowest_point(model, float(tilt), direction)
        on_foot = np.min(np.linalg.norm(model.feet[:, :2] - point[:2], axis=1)) < 0.011
        assert on_foot == (foot[0] > rotor[0]), (tilt, point)
        checked += 1
    assert checked >= 6


def test_longer_legs_stand_in_a_stronger_wind(model):
    longer = dataclasses.replace(model, feet=model.feet + [0.0, 0.0, 0.02])
    # 2 cm longer: 0.0475 cos(t) + 0.01 = 0.15 sin(t).
    assert ground.tilt_limit(longer, 0.0) == pytest.approx(0.3702, abs=2e-4)
    assert ground.wind_limit(longer, 0.0) == pytest.approx(2.73, abs=0.01)


def test_an_airframe_without_feet_or_with_rotors_as_low_is_refused(model):
    with pytest.raises(VehicleModelError, match='no <sphere> collision'):
        ground.tilt_limit(dataclasses.replace(model, feet=np.zeros((0, 3)), foot_radii=()), 0.0)
    from quad_control.control.config import ControllerConfig
    with pytest.raises(ValueError, match='no landing feet'):
        FlightManager(ControllerConfig(), dataclasses.replace(model, feet=np.zeros((0, 3)), foot_radii=()))
    low = dataclasses.replace(model, rotor_positions=model.rotor_positions + [0.0, 0.0, 0.04])
    with pytest.raises(VehicleModelError, match='as low as the feet on level ground'):
        ground.tilt_limit(low, 0.0)


def test_a_wind_past_the_weakest_side_is_warned_about(model):
    assert ground.wind_warning(model, np.array([1.5, -0.5, 0.0])) is None
    message = ground.wind_warning(model, np.array([0.0, 2.0, 0.3]))
    assert message is not None
    assert '2.00 N' in message and '0.277 rad' in message and '0.247 rad' in message and '1.77 N' in message


def test_the_flight_manager_watches_the_models_feet(model):
    """The touchdown's foot height comes from the vehicle's URDF feet: 2 cm longer legs, tilted 0.2 rad towards
    a foot, put the lowest foot 2 cm (1 - cos(0.2)) higher above the take-off ground than the Hummingbird's."""
    from quad_control.control.config import ControllerConfig
    from quad_control.state import RigidBodyState
    flights = [FlightManager(ControllerConfig(), vehicle)
               for vehicle in (model, dataclasses.replace(model, feet=model.feet + [0.0, 0.0, 0.02]))]
    k = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, -1.0], [1.0, 1.0, 0.0]]) / math.sqrt(2.0)  # about (1, -1, 0)
    rotation = np.eye(3) + math.sin(0.2) * k + (1.0 - math.cos(0.2)) * k @ k  # the (+, +) foot goes down
    assert rotation[2, 0] == rotation[2, 1] == pytest.approx(math.sin(0.2) / math.sqrt(2.0))
    tilted = RigidBodyState(position=np.zeros(3), velocity=np.zeros(3), rotation=rotation,
                            angular_velocity=np.zeros(3))
    heights = []
    for flight in flights:
        flight.ground_z = 0.0
        heights.append(flight.foot_height(tilted))
    # The default is the package's vehicle; on level ground at rest every foot is down.
    assert FlightManager(ControllerConfig()).feet == flights[0].feet
    assert heights[1] - heights[0] == pytest.approx(0.02 * (1.0 - math.cos(0.2)), abs=2e-4)
    # The Hummingbird's lowest foot, 0.17 m out towards the tilt: 0.0305 (1 - cos) - 0.17 sin(0.2) (sphere lowest
    # point turned with the body).
    assert heights[0] == pytest.approx(0.0305 * (1 - math.cos(0.2)) - 0.1697 * math.sin(0.2), abs=5e-4)
