"""quad_control.config: declaration, validation on construction, loading from mappings, YAML and (faked) ROS."""
import dataclasses
import glob
import math
import os
import re
from dataclasses import dataclass
from typing import ClassVar

import pytest
import yaml

from quad_control import PACKAGE_DIR
from quad_control.config import Config, ConfigError, param
from quad_control.control.config import ControllerConfig, mission_config
from quad_control.mapping.octomap_builder import OctomapBuildConfig
from quad_control.mapping.projection import ProjectionConfig
from quad_control.planning.config import PlannerConfig
from quad_control.planning.mission import load_mission
from quad_control.sim.settings import SimulatorConfig
from quad_control.sim.wind import WindConfig, WindConfigError
from quad_control.vehicle import load_vehicle

CONFIG_DIR = os.path.join(PACKAGE_DIR, 'config')


@dataclass(frozen=True)
class Pump(Config):
    """A configuration of every kind of field the mechanism supports."""

    ALIASES: ClassVar = {'gain': ('kp', 'ki')}
    SECTIONS: ClassVar = {'fast': 'overrides for the fast variant'}

    rate: float = param(100.0, gt=0, unit='Hz', doc='Loop rate.')
    kp: float = param(1.0, ge=0, doc='Proportional gain.')
    ki: float = param(0.5, ge=0, doc='Integral gain.')
    steps: int = param(3, ge=1, le=10, doc='Steps per tick.')
    tilt: float = param(0.5, gt=0, lt=math.pi / 2, unit='rad', doc='Bound.')
    mode: str = param('auto', choices=('auto', 'manual'), doc='Mode.')
    enabled: bool = param(False, doc='On.')
    spawn: list[float] = param([0.0, 1.0, 2.0], length=3, unit='m', doc='Position.')
    names: list[str] = param([], doc='Node names.')
    plain: float = 2.0


def test_defaults_are_valid_and_values_are_coerced_to_the_declared_types():
    pump = Pump()
    assert (pump.rate, pump.steps, pump.spawn, pump.names, pump.plain) == (100.0, 3, [0.0, 1.0, 2.0], [], 2.0)
    assert Pump().spawn is not pump.spawn  # a list default is copied for each instance
    coerced = Pump(rate=50, steps=4.0, spawn=(1, 2, 3), plain=1)
    assert type(coerced.rate) is float and type(coerced.steps) is int and type(coerced.plain) is float
    assert coerced.spawn == [1.0, 2.0, 3.0] and all(type(v) is float for v in coerced.spawn)


@pytest.mark.parametrize('override, message', [
    ({'rate': 0.0}, 'parameter rate must be > 0 [Hz], got 0.0'),
    ({'rate': -5}, 'parameter rate must be > 0 [Hz], got -5.0'),
    ({'tilt': 1.6}, 'parameter tilt must be > 0 and < 1.5708 [rad], got 1.6'),
    ({'steps': 11}, 'parameter steps must be >= 1 and <= 10, got 11'),
    ({'steps': 2.5}, 'parameter steps must be an integer, got 2.5'),
    ({'steps': True}, 'parameter steps must be an integer, got True'),
    ({'rate': 'fast'}, "parameter rate must be a number [Hz], got 'fast'"),
    ({'rate': True}, 'parameter rate must be a number [Hz], got True'),
    ({'kp': math.nan}, 'parameter kp must be finite, got nan'),
    ({'plain': math.inf}, 'parameter plain must be finite, got inf'),
    ({'enabled': 1}, 'parameter enabled must be true or false, got 1'),
    ({'mode': 'turbo'}, "parameter mode must be one of 'auto', 'manual', got 'turbo'"),
    ({'mode': 3}, 'parameter mode must be a string, got 3'),
    ({'spawn': [0.0, 1.0]}, 'parameter spawn must be a list of 3 numbers [m], got [0.0, 1.0]'),
    ({'spawn': 'abc'}, "parameter spawn must be a list of 3 numbers [m], got 'abc'"),
    ({'spawn': [0.0, 'x', 1.0]}, "parameter spawn[1] must be a number [m], got 'x'"),
    ({'names': 'monitor'}, "parameter names must be a list of strings, got 'monitor'"),
])
def test_bad_values_name_the_parameter_the_value_and_the_bound(override, message):
    with pytest.raises(ConfigError) as caught:
        Pump(**override)
    assert str(caught.value) == message


def test_errors_read_as_one_message_or_name_a_parameter():
    assert str(ConfigError('set both ~origin_x and ~origin_y')) == 'set both ~origin_x and ~origin_y'
    error = ConfigError('must be > 0, got 0.0', 'rate', shown='~rate', where='f.yaml')
    assert (str(error), error.parameter, error.field) == ('f.yaml: parameter ~rate must be > 0, got 0.0', '~rate',
                                                          'rate')
    assert issubclass(ConfigError, ValueError) and issubclass(WindConfigError, ConfigError)


def test_a_mutable_config_is_checked_again_by_validate():
    config = SimulatorConfig()
    config.rtf = -1.0
    with pytest.raises(ConfigError, match='parameter rtf must be >= 0, got -1.0'):
        config.validate()


@pytest.mark.parametrize('values, message', [
    ({'kpp': 1.0}, 'unknown parameter ~kpp; did you mean ~kp?'),
    ({'RATE': 1.0}, 'unknown parameter ~RATE; did you mean ~rate?'),
    ({'fats': {}}, 'unknown parameter ~fats; did you mean ~fast?'),
    ({'fast': {'kpp': 1.0}}, 'unknown parameter ~fast/kpp; did you mean ~fast/kp?'),
    ({'zzz': 1}, 'unknown parameter ~zzz (not a parameter of Pump)'),
    ({'kpp': 1.0, 'stepz': 2, 'zzz': 1},
     'unknown parameters: ~kpp (did you mean ~kp?), ~stepz (did you mean ~steps?), ~zzz'),
    ({'fast': 3}, '~fast must be a namespace (a mapping of parameter names to values), got 3'),
    ({'fast': {'kp': -1}}, 'parameter ~fast/kp must be >= 0, got -1.0'),
    ({'spawn': [0, 1]}, 'parameter ~spawn must be a list of 3 numbers [m], got [0, 1]'),
    ({'gain': -2.0}, 'parameter ~gain must be >= 0, got -2.0'),
    ({'gain': 2.0, 'ki': 1.0}, '~gain sets ~kp and ~ki, but ~ki is also given with another value (1.0 != 2.0): '
                               'give one of them'),
])
def test_loading_refuses_unknown_names_with_the_closest_one_and_names_bad_values(values, message):
    with pytest.raises(ConfigError) as caught:
        Pump.from_mapping(values, prefix='~')
    assert str(caught.value) == message


def test_loading_applies_aliases_sections_and_extra_names():
    assert Pump.from_mapping({'gain': 2.0}) == Pump(kp=2.0, ki=2.0)
    assert Pump.from_mapping({'gain': 2.0, 'kp': 2.0}).ki == 2.0  # the same value twice is no contradiction
    values = {'rate': 10.0, 'fast': {'rate': 20.0, 'gain': 3.0}}
    assert Pump.from_mapping(values).rate == 10.0  # a section is checked, applied only when asked for
    fast = Pump.from_mapping(values, section='fast')
    assert (fast.rate, fast.kp, fast.ki) == (20.0, 3.0, 3.0)
    with pytest.raises(ConfigError, match=r'parameter ~fast/rate must be > 0 \[Hz\], got 0.0'):
        Pump.from_mapping({'fast': {'rate': 0.0}}, prefix='~', section='fast')
    with pytest.raises(ValueError, match='no section'):
        Pump.from_mapping({}, section='slow')
    # The Manager's waypoints share a namespace with nothing else, but they could: patterns and classes.
    waypoints = {'x0': 1.0, 'yaw0': 0.0, 'steadyTime0': 1.0}
    assert Pump.from_mapping({**waypoints, 'rate': 5.0}, extra=[r'(x|y|z|yaw|steadyTime)\d+']).rate == 5.0
    assert Pump.from_mapping({'rate': 5.0, 'world': 'arena'}, extra=[SimulatorConfig]).rate == 5.0
    with pytest.raises(ConfigError, match='unknown parameter x0'):
        Pump.from_mapping({'x0': 1.0})
    with pytest.raises(ConfigError, match='expected|namespace'):
        Pump.from_mapping([1, 2])


def test_planner_aliases_of_table_2_1():
    both = PlannerConfig.from_dict({'eta': 1.5})
    assert (both.eta, both.etaObst, both.etaWall) == (1.5, 1.5, 1.5)
    assert PlannerConfig.from_dict({'sampleTime': 0.004}).sample_times == (0.004,) * 3
    assert PlannerConfig.from_dict({'sampleTime': 0.004, 'variableSampleTime': True}).variableSampleTime
    with pytest.raises(ConfigError, match='eta sets etaObst and etaWall, but etaObst'):
        PlannerConfig.from_dict({'eta': 1.5, 'etaObst': 1.75})
    with pytest.raises(ConfigError, match=r'parameter ~eta must be > 0 \[m\], got -1.0'):
        PlannerConfig.from_mapping({'eta': -1.0}, prefix='~')
    with pytest.raises(ConfigError, match=r'parameter sampleTimeMin \(0.02 s\) exceeds sampleTimeMax'):
        PlannerConfig(sampleTimeMin=0.02)


def test_every_yaml_file_of_config_loads_into_its_dataclass():
    path = os.path.join(CONFIG_DIR, '{}.yaml').format
    planner = PlannerConfig.load_yaml(path('planner'))
    assert (planner.etaObst, planner.etaWall, planner.kr, planner.navRatio) == (1.75, 1.2, 3.0, 2)
    passivity, hierarchical = (mission_config(kind) for kind in ('passivity', 'hierarchical'))
    assert (passivity.kp, passivity.model_scale, hierarchical.kp, hierarchical.kpi) == (10.0, 0.9, 60.75, 91.125)
    assert ControllerConfig.load_yaml(path('controller')) == passivity
    simulator = SimulatorConfig.load_yaml(path('simulator'))
    assert simulator.spawn == [0.0, -9.0, 0.0] and simulator.spawn_yaw == 1.5707963
    wind = WindConfig.load_yaml(path('wind'), namespace='wind')
    assert wind.force_enu().tolist() == [1.0, 0.0, 0.0]
    assert load_vehicle(path('hummingbird')).mass > 0 and len(load_mission(path('mission'))[0]) == 4
    from quad_control.planning3d.config import Planner3DConfig
    planner3d = Planner3DConfig.load_yaml(path('planner3d'))
    assert (planner3d.etaObst, planner3d.kr, planner3d.navResolution3D) == (1.75, 3.0, 0.2)
    assert len(load_mission(path('mission3d'))[0]) == 4
    covered = {'planner', 'controller', 'simulator', 'wind', 'hummingbird', 'mission', 'planner3d', 'mission3d'}
    assert {os.path.basename(p)[:-5] for p in glob.glob(path('*'))} == covered  # a new file needs a line here


@pytest.mark.parametrize('name, edit, loader, message', [
    ('planner.yaml', {'kR': 3.0}, PlannerConfig.load_yaml, 'unknown parameter kR; did you mean kr?'),
    ('controller.yaml', {'kpp': 1.0}, ControllerConfig.load_yaml, 'unknown parameter kpp; did you mean kp?'),
    ('controller.yaml', {'hierarchical': {'kpdd': 1.0}}, ControllerConfig.load_yaml,
     'unknown parameter hierarchical/kpdd; did you mean hierarchical/kpd?'),
    ('simulator.yaml', {'spawn': 'abc'}, SimulatorConfig.load_yaml,
     "parameter spawn must be a list of 3 numbers [m], got 'abc'"),
    ('wind.yaml', {'wind': {'enabled': True, 'fxx': 1.0}},
     lambda p: WindConfig.load_yaml(p, namespace='wind'), 'unknown parameter wind/fxx; did you mean wind/fx?'),
    ('wind.yaml', {'fx': 1.0}, lambda p: WindConfig.load_yaml(p, namespace='wind'),
     'unknown parameter fx: this file holds only wind/'),
])
def test_a_yaml_typo_is_refused_with_the_file_and_the_closest_name(tmp_path, name, edit, loader, message):
    with open(os.path.join(CONFIG_DIR, name)) as stream:
        values = yaml.safe_load(stream)
    values.update(edit)
    target = tmp_path / name
    target.write_text(yaml.safe_dump(values))
    with pytest.raises(ConfigError) as caught:
        loader(str(target))
    assert str(caught.value) == f'{target}: {message}'


def test_an_unreadable_yaml_file_is_named(tmp_path):
    broken = tmp_path / 'planner.yaml'
    broken.write_text('kr: [1, 2\n')
    with pytest.raises(ConfigError, match=f'{broken}: cannot read the parameters'):
        PlannerConfig.load_yaml(str(broken))
    with pytest.raises(ConfigError, match='cannot read the parameters'):
        PlannerConfig.load_yaml(str(tmp_path / 'missing.yaml'))


def test_wind_and_simulator_rules():
    with pytest.raises(WindConfigError, match="parameter wind/model must be one of '', 'hummingbird'"):
        WindConfig(model='firefly')
    with pytest.raises(WindConfigError, match='parameter wind/link must be one of'):
        WindConfig(link='rotor_9')
    assert WindConfig(fx=1.0).force_enu().tolist() == [0.0, 0.0, 0.0]  # disabled by default (table 1.1)
    with pytest.raises(ConfigError, match="parameter wait_for_nodes must hold node names, got '/' at position 1"):
        SimulatorConfig(wait_for_nodes=['mission_monitor', '/'])
    with pytest.raises(ConfigError, match=r'parameter settle_time must be >= 0 and <= 60 \[s\], got 61.0'):
        SimulatorConfig(settle_time=61)


def test_world_building_options():
    with pytest.raises(ConfigError, match=r'parameter leaf_size must be finite \[m\], got nan'):
        OctomapBuildConfig(leaf_size=math.nan)
    with pytest.raises(ConfigError, match='parameter rays_per_leaf must be an integer'):
        OctomapBuildConfig(rays_per_leaf=1.5)
    with pytest.raises(ConfigError, match=r'parameter width must be >= 0, got -1'):
        ProjectionConfig(width=-1)
    with pytest.raises(ConfigError, match=r'parameter occupancy_min_z \(2.0 m\) exceeds occupancy_max_z'):
        ProjectionConfig(occupancy_min_z=2.0, occupancy_max_z=1.0)
    with pytest.raises(ConfigError, match='unknown parameter ~leaf; did you mean ~leaf_size?'):
        OctomapBuildConfig.from_mapping({'leaf': 0.1}, prefix='~')


@pytest.mark.parametrize('cls', [PlannerConfig, ControllerConfig, SimulatorConfig, WindConfig,
                                 OctomapBuildConfig, ProjectionConfig])
def test_every_parameter_is_documented_in_the_table(cls):
    table = cls.parameter_table().split('\n\n')[0].splitlines()
    fields = dataclasses.fields(cls)
    assert len(table) == 2 + len(fields)
    for field, row in zip(fields, table[2:], strict=True):
        cells = [c.strip() for c in re.split(r'(?<!\\)\|', row.strip('|'))]  # '\|' is a pipe in a cell
        assert len(cells) == 6 and cells[0] == field.name and cells[5], f'{cls.__name__}.{field.name}: {row}'
    assert ('``eta`` sets etaObst, etaWall.' in cls.parameter_table()) == (cls is PlannerConfig)


class FakeParameterServer:
    """rospy's parameter calls over a dict, as the master answers them for node ``node``."""

    def __init__(self, node, params):
        self.node, self.params = node, params

    def _resolve(self, key):
        return self.node + '/' + key[1:] if key.startswith('~') else key

    def _tree(self, key):
        prefix = self._resolve(key).rstrip('/') + '/'
        tree = {}
        for name, value in self.params.items():
            if name.startswith(prefix):
                *parents, leaf = name[len(prefix):].split('/')
                node = tree
                for parent in parents:
                    node = node.setdefault(parent, {})
                node[leaf] = value
        return tree

    def has_param(self, key):
        return self._resolve(key) in self.params or bool(self._tree(key))

    def get_param(self, key, default=None):
        resolved = self._resolve(key)
        if resolved in self.params:
            return self.params[resolved]
        return self._tree(key) or default


@pytest.fixture
def server(monkeypatch):
    rospy = pytest.importorskip('rospy')

    def install(node, params):
        fake = FakeParameterServer(node, params)
        monkeypatch.setattr(rospy, 'has_param', fake.has_param)
        monkeypatch.setattr(rospy, 'get_param', fake.get_param)
    return install


def test_ros_loader_refuses_a_typo_of_the_planner_with_the_closest_name(server):
    from quad_control.ros.params import ParameterError, load_config
    assert ParameterError is ConfigError
    with open(os.path.join(CONFIG_DIR, 'planner.yaml')) as stream:
        params = {f'/planner/{k}': v for k, v in yaml.safe_load(stream).items()}
    server('/planner', {**params, '/planner/kR': 3.0})
    with pytest.raises(ParameterError, match=r'^unknown parameter ~kR; did you mean ~kr\?$'):
        load_config(PlannerConfig, '~', aliases={'etaObst': 'eta', 'etaWall': 'eta'})
    server('/planner', {**params, '/planner/eta': 2.0, '/planner/sampleTime': 0.005})
    with pytest.raises(ParameterError, match='~eta sets ~etaObst and ~etaWall, but ~etaObst'):
        load_config(PlannerConfig, '~', aliases={'etaObst': 'eta', 'etaWall': 'eta'})
    del params['/planner/etaObst'], params['/planner/etaWall']
    server('/planner', {**params, '/planner/eta': 2.0, '/planner/sampleTime': 0.005})
    config = load_config(PlannerConfig, '~', aliases={'etaObst': 'eta', 'etaWall': 'eta'})
    assert (config.etaObst, config.etaWall, config.sample_times) == (2.0, 2.0, (0.005,) * 3)


def test_ros_loader_reads_the_controller_sections_and_refuses_their_typos(server):
    from quad_control.ros.params import ParameterError, load_config
    with open(os.path.join(CONFIG_DIR, 'controller.yaml')) as stream:
        values = yaml.safe_load(stream)
    params = {f'/controller/{k}': v for k, v in values.items() if k != 'hierarchical'}
    params.update({f'/controller/hierarchical/{k}': v for k, v in values['hierarchical'].items()})
    server('/controller', params)
    assert load_config(ControllerConfig, '~') == mission_config('passivity')
    assert load_config(ControllerConfig, '~', section='hierarchical') == mission_config('hierarchical')
    assert load_config(ControllerConfig, '~hierarchical/').kp == 60.75
    server('/controller', {**params, '/controller/kpp': 1.0})
    with pytest.raises(ParameterError, match=r'^unknown parameter ~kpp; did you mean ~kp\?$'):
        load_config(ControllerConfig, '~')
    server('/controller', {**params, '/controller/hierarchical/kpdd': 1.0})
    with pytest.raises(ParameterError, match=r'^unknown parameter ~hierarchical/kpdd; did you mean '
                                             r'~hierarchical/kpd\?$'):
        load_config(ControllerConfig, '~')
    server('/controller', {**params, '/controller/hierarchical/kp': 'high'})
    with pytest.raises(ParameterError, match="parameter ~hierarchical/kp must be a number"):
        load_config(ControllerConfig, '~')


def test_ros_loader_reads_global_namespaces(server):
    from quad_control.ros.params import load_config
    server('/simulator', {'/wind/enabled': True, '/wind/fy': 3})
    assert load_config(WindConfig, namespace='/wind/').force_enu().tolist() == [0.0, 3.0, 0.0]
    assert load_config(SimulatorConfig) == SimulatorConfig()  # nothing set: the defaults
    server('/simulator', {'/wind/enabled': True, '/wind/fz': 'down'})
    with pytest.raises(WindConfigError, match=r"^parameter /wind/fz must be a number \[N\], got 'down'$"):
        load_config(WindConfig, namespace='/wind/')
    server('/simulator', {'/wind': 5})
    with pytest.raises(ConfigError, match='/wind holds the value 5, expected a namespace'):
        load_config(WindConfig, namespace='/wind/')


def test_the_config_modules_import_no_rospy():
    import subprocess
    import sys
    code = 'import sys, quad_control.config, quad_control.planning.config, quad_control.control.config; ' \
           'import quad_control.sim.settings, quad_control.sim.wind; print("rospy" in sys.modules)'
    assert subprocess.run([sys.executable, '-c', code], capture_output=True, text=True).stdout.strip() == 'False'
