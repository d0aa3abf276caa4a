"""The vehicle model read from the URDF and config/hummingbird.yaml (docs/ROS_API.md, Vehicle)."""
import os

import numpy as np
import pytest

from quad_control.vehicle import VehicleModelError, load_vehicle


@pytest.fixture(scope='module')
def model():
    return load_vehicle()


def test_masses_and_inertia_include_the_rotors(model):
    assert model.body_mass == pytest.approx(0.68)
    assert model.mass == pytest.approx(0.68 + 4 * 0.009)
    np.testing.assert_allclose(np.diag(model.body_inertia), [0.007, 0.007, 0.012])
    # Rotors at 0.17 m add m d^2 about the axes they are off, plus their own inertia.
    assert model.inertia[2, 2] == pytest.approx(0.012 + 4 * (0.009 * 0.17 ** 2 + 3.0e-5), rel=1e-3)
    assert model.inertia[0, 0] == pytest.approx(model.inertia[1, 1])
    assert model.inertia[0, 0] > 0.007


def test_rotor_layout_is_plus_with_front_back_clockwise(model):
    assert model.arm_length == pytest.approx(0.17)
    np.testing.assert_allclose(model.rotor_positions[:, :2], [[0.17, 0], [0, -0.17], [-0.17, 0], [0, 0.17]],
                               atol=1e-12)  # FRD: front, left (-y), back, right (+y)
    np.testing.assert_array_equal(model.rotor_directions, [-1, 1, -1, 1])
    assert model.max_rotor_thrust == pytest.approx(8.54858e-06 * 838 ** 2)


def test_scaled_model_is_the_controllers(model):
    wrong = model.scaled(0.9, 0.9)
    assert wrong.mass == pytest.approx(0.6444)
    np.testing.assert_allclose(wrong.inertia, 0.9 * model.inertia)
    assert model.mass == pytest.approx(0.716)


def test_bad_config_names_the_problem(tmp_path):
    bad = tmp_path / 'v.yaml'
    bad.write_text('urdf: worlds/hummingbird/hummingbird.urdf\nmotor_constant: 1\n')
    with pytest.raises(VehicleModelError, match='missing field'):
        load_vehicle(str(bad))
    with pytest.raises(VehicleModelError, match='cannot read'):
        load_vehicle(os.path.join(str(tmp_path), 'absent.yaml'))
