"""Typed configuration of the Controller and PController nodes (report table 3.1) and the controller's model.

The fields named as in table 3.1 keep the table's defaults; the others (snake_case) are this package's
additions for the flight phases, the saturations and the failsafe, with defaults chosen from the vehicle's
physics. The mission values are in ``config/controller.yaml``.
"""
import dataclasses
import math
import os
from dataclasses import dataclass

import numpy as np
import yaml

from quad_control import PACKAGE_DIR
from quad_control.vehicle import load_vehicle

MODEL_PARAMETERS = ('m', 'Ibx', 'Iby', 'Ibz')
"""Table 3.1 names that, when set explicitly, override the scaled vehicle model."""


@dataclass(frozen=True)
class ControllerConfig:
    """Parameters of the controllers (units in brackets; table 3.1 names first).

    Attributes
    ----------
    c0 : estimator gain of Eq. (3.8) [1/s]; the estimate follows the true wrench with time constant 1/c0.
    estFilterRate : internal rate of the estimate's low-pass filter [Hz].
    estimator : enable the wrench estimator (PController only).
    estFilterBand : bandwidth of both poles of the estimate's low-pass filter [rad/s].
    filterRate : internal rate of the desired-attitude derivative filter [Hz].
    Ibx, Iby, Ibz : model inertia about body x, y, z [kg m^2] (used only when set explicitly, see
        :func:`controller_model`).
    ko : attitude gain: K_o of Eq. (3.5) [1/s^2] (Controller), K_O of Eq. (3.10) [N m/rad] (PController).
    koi : attitude integral gain [1/s^3] (Controller) or [N m/(rad s)] (PController).
    kod : attitude-rate gain: of Eq. (3.5) [1/s] (Controller), D_O of Eq. (3.10) [N m s/rad] (PController).
    kp : position gain: K_p of Eq. (3.1) [1/s^2] (Controller), K_P of Eq. (3.9) [N/m] (PController).
    kpi : position integral gain [1/s^3] (Controller) or [N/(m s)] (PController).
    kpd : velocity gain: of Eq. (3.1) [1/s] (Controller), K_D of Eq. (3.9) [N s/m] (PController).
    k1, k2 : bandwidths of the two poles of the desired-attitude filter [rad/s].
    landing : land and switch the motors off after the last trajectory point (else hover there).
    m : model mass [kg] (used only when set explicitly).
    plotTrajectory : publish the desired point being tracked on /plotTrajectory.
    rate : nominal control rate [Hz]; used as the step when odometry stamps do not advance.
    v : coupling parameter nu of Eq. (3.10) [1/s].
    model_scale : scale of the true vehicle's mass and inertia giving the controller's model.
    max_tilt : bound on the demanded roll and pitch [rad] (< pi/2 keeps Eqs. (3.3)-(3.4) defined).
    min_lift_acceleration : least upward specific thrust demanded [m/s^2] (> 0 keeps u_T > 0).
    max_yaw_error : bound on the heading error fed back [rad] (keeps the yaw moment within the rotors' reach).
    integral_limit : anti-windup bound on each component of the position-error integral [m s].
    attitude_integral_limit : anti-windup bound on each component of the attitude-error integral [rad s].
    odom_timeout : wall time without odometry that triggers the failsafe [s].
    failsafe_thrust_ratio : failsafe thrust as a fraction of the estimated hover thrust (< 1: slow descent).
    landing_speed : descent speed of the landing phase [m/s].
    landing_acceleration : acceleration used to reach and leave the landing speed [m/s^2].
    ground_clearance : height above the take-off ground below which the vehicle counts as grounded [m].
    touchdown_speed : vertical speed below which a grounded vehicle counts as landed [m/s] (and speed below
        which a vehicle starting a flight counts as resting on the ground).
    touchdown_time : time grounded and at rest before the motors are switched off [s].
    blend_time : time over which a replacing trajectory absorbs its offset from the tracked point [s].
    """

    c0: float = 1000.0
    estFilterRate: float = 10000.0
    estimator: bool = True
    estFilterBand: float = 10.0
    filterRate: float = 50000.0
    Ibx: float = 0.007
    Iby: float = 0.007
    Ibz: float = 0.012
    ko: float = 100.0
    koi: float = 0.0
    kod: float = 1.0
    kp: float = 100.0
    kpi: float = 0.0
    kpd: float = 10.0
    k1: float = 100.0
    k2: float = 100.0
    landing: bool = False
    m: float = 0.68
    plotTrajectory: bool = False
    rate: float = 1000.0
    v: float = 100.0
    model_scale: float = 1.0
    max_tilt: float = 0.6
    min_lift_acceleration: float = 2.0
    max_yaw_error: float = 0.5
    integral_limit: float = 0.5
    attitude_integral_limit: float = 0.2
    odom_timeout: float = 0.5
    failsafe_thrust_ratio: float = 0.95
    landing_speed: float = 0.2
    landing_acceleration: float = 0.5
    ground_clearance: float = 0.01
    touchdown_speed: float = 0.05
    touchdown_time: float = 0.05
    blend_time: float = 2.0

    def __post_init__(self):
        positive = ('c0', 'estFilterRate', 'estFilterBand', 'filterRate', 'Ibx', 'Iby', 'Ibz', 'k1', 'k2', 'm',
                    'rate', 'model_scale', 'max_tilt', 'min_lift_acceleration', 'max_yaw_error',
                    'odom_timeout', 'landing_speed', 'landing_acceleration', 'touchdown_time', 'blend_time')
        non_negative = ('ko', 'koi', 'kod', 'kp', 'kpi', 'kpd', 'v', 'integral_limit', 'attitude_integral_limit',
                        'failsafe_thrust_ratio', 'ground_clearance', 'touchdown_speed')
        for name in positive + non_negative:
            value = getattr(self, name)
            if not math.isfinite(value) or value < 0.0 or (name in positive and value == 0.0):
                bound = '> 0' if name in positive else '>= 0'
                raise ValueError(f'controller parameter {name} must be finite and {bound}, got {value!r}')
        if self.max_tilt >= math.pi / 2.0:
            raise ValueError(f'controller parameter max_tilt must be < pi/2 rad, got {self.max_tilt}')
        if self.failsafe_thrust_ratio > 1.0:
            raise ValueError('controller parameter failsafe_thrust_ratio must be <= 1 (a descent), '
                             f'got {self.failsafe_thrust_ratio}')

    @property
    def period(self):
        """Nominal control period 1 / rate [s]."""
        return 1.0 / self.rate


def controller_model(config, explicit=(), vehicle=None):
    """The controller's vehicle model: the true one scaled by ``model_scale``, overridden by explicit values.

    Parameters
    ----------
    config : ControllerConfig.
    explicit : names of the parameters the user set (e.g. from ``params.explicitly_set()``); the table 3.1
        names ``m``, ``Ibx``, ``Iby``, ``Ibz`` among them replace the scaled mass and diagonal inertia.
    vehicle : the true model (default :func:`quad_control.vehicle.load_vehicle`).

    Returns
    -------
    VehicleModel with mass [kg] and inertia (3, 3) body FRD [kg m^2] as the controller believes them.
    """
    base = (vehicle if vehicle is not None else load_vehicle()).scaled(config.model_scale, config.model_scale)
    explicit = set(explicit)
    inertia = base.inertia.copy()
    for axis, name in enumerate(('Ibx', 'Iby', 'Ibz')):
        if name in explicit:
            inertia[axis, axis] = getattr(config, name)
    mass = config.m if 'm' in explicit else base.mass
    return dataclasses.replace(base, mass=float(mass), inertia=np.asarray(inertia, dtype=float))


def mission_config(kind, path=None, **overrides):
    """ControllerConfig of the mission YAML (config/controller.yaml) for ``kind`` 'passivity' or 'hierarchical'.

    The hierarchical law reads the file's ``hierarchical:`` section over the top level, as the Controller node
    does with its private parameters; ``overrides`` win over both.
    """
    with open(path or os.path.join(PACKAGE_DIR, 'config', 'controller.yaml')) as stream:
        params = yaml.safe_load(stream)
    hierarchical = params.pop('hierarchical', {})
    if kind == 'hierarchical':
        params.update(hierarchical)
    params.update(overrides)
    return ControllerConfig(**params)
