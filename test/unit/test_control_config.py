"""ControllerConfig: table 3.1's names and defaults, validation, and the controller's (scaled) model."""
import numpy as np
import pytest
import yaml

from quad_control import PACKAGE_DIR
from quad_control.control.config import ControllerConfig, controller_model, mission_config
from quad_control.vehicle import load_vehicle

TABLE_3_1 = {'c0': 1000.0, 'estFilterRate': 10000.0, 'estimator': True, 'estFilterBand': 10.0,
             'filterRate': 50000.0, 'Ibx': 0.007, 'Iby': 0.007, 'Ibz': 0.012, 'ko': 100.0, 'koi': 0.0,
             'kod': 1.0, 'kp': 100.0, 'kpi': 0.0, 'kpd': 10.0, 'k1': 100.0, 'k2': 100.0, 'landing': False,
             'm': 0.68, 'plotTrajectory': False, 'rate': 1000.0, 'v': 100.0}


def test_every_table_3_1_parameter_has_its_default():
    cfg = ControllerConfig()
    for name, default in TABLE_3_1.items():
        assert getattr(cfg, name) == default, name
        assert type(getattr(cfg, name)) is type(default), name


@pytest.mark.parametrize('field, value', [('kp', -1.0), ('c0', 0.0), ('k1', float('nan')), ('max_tilt', 1.6),
                                          ('rate', 0.0), ('failsafe_thrust_ratio', 1.5)])
def test_bad_values_are_refused_with_the_parameter_name(field, value):
    with pytest.raises(ValueError, match=field):
        ControllerConfig(**{field: value})


def test_model_is_the_true_vehicle_scaled():
    truth = load_vehicle()
    model = controller_model(ControllerConfig(model_scale=0.9), vehicle=truth)
    assert model.mass == pytest.approx(0.9 * 0.716)  # docs/ROS_API.md, Controllers: 0.644 kg
    np.testing.assert_allclose(model.inertia, 0.9 * truth.inertia)
    assert model.max_rotor_thrust == truth.max_rotor_thrust


def test_explicit_table_values_override_the_scaled_model():
    cfg = ControllerConfig(model_scale=0.9, m=0.612, Ibx=0.0063, Ibz=0.0108)
    model = controller_model(cfg, explicit={'m', 'Ibx', 'Ibz'})
    assert model.mass == 0.612
    assert model.inertia[0, 0] == 0.0063 and model.inertia[2, 2] == 0.0108
    assert model.inertia[1, 1] == pytest.approx(0.9 * load_vehicle().inertia[1, 1])  # Iby not set: scaled


def test_mission_yaml_loads_for_both_laws_through_the_one_loader():
    path = f'{PACKAGE_DIR}/config/controller.yaml'
    mission = ControllerConfig.load_yaml(path)
    assert mission.model_scale == 0.9 and mission.landing and mission.estimator and mission.kp == 10.0
    hierarchical = ControllerConfig.load_yaml(path, section='hierarchical')
    assert (hierarchical.kp, hierarchical.kpi, hierarchical.integral_limit, hierarchical.model_scale) == \
        (60.75, 91.125, 0.1, 0.9)
    with open(path) as stream:
        params = yaml.safe_load(stream)
    overrides = params.pop('hierarchical')
    assert hierarchical == ControllerConfig(**{**params, **overrides})


def test_mission_config_refuses_an_unknown_law_and_checks_the_overrides():
    with pytest.raises(ValueError, match="controller kind must be one of passivity, hierarchical, got 'pid'"):
        mission_config('pid')
    with pytest.raises(ValueError, match='parameter kp must be >= 0'):
        mission_config('passivity', kp=-1.0)
