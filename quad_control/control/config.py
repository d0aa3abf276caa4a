"""Typed configuration of the Controller and PController nodes (report table 3.1) and the controller's model.

The fields named as in table 3.1 keep the table's defaults; the others (snake_case) are this package's
additions for the flight phases, the saturations and the failsafe, with defaults chosen from the vehicle's
physics. The mission values are in ``config/controller.yaml``.
"""
from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from quad_control import PACKAGE_DIR
from quad_control.config import Config, param
from quad_control.vehicle import VehicleModel, load_vehicle

MODEL_PARAMETERS = ('m', 'Ibx', 'Iby', 'Ibz')
"""Table 3.1 names that, when set explicitly, override the scaled vehicle model."""
KINDS = ('passivity', 'hierarchical')
"""The control laws: PController's passivity-based one and Controller's hierarchical one."""


@dataclass(frozen=True)
class ControllerConfig(Config):
    """Parameters of the Controller and PController nodes (table 3.1 names first; units in each field).

    The gains' units depend on the law, written ``Controller's; PController's``: the hierarchical Controller's
    are accelerations per unit error (Eqs. (3.1), (3.5)), the passivity-based PController's forces and torques
    (Eqs. (3.9), (3.10)).
    ``m``, ``Ibx``, ``Iby``, ``Ibz`` are used only when set explicitly (see :func:`controller_model`).
    The section ``hierarchical/`` holds overrides that only the Controller node reads.
    """

    SECTIONS: ClassVar = {'hierarchical': 'overrides read by the Controller node (its gains are accelerations)'}

    c0: float = param(1000.0, gt=0, unit='1/s', doc='Estimator gain of Eq. (3.8); the estimate follows the true '
                                                    'wrench with time constant 1/c0.')
    estFilterRate: float = param(10000.0, gt=0, unit='Hz', doc="Internal rate of the estimate's low-pass "
                                                               "filter.")
    estimator: bool = param(True, doc='Enable the wrench estimator (PController only).')
    estFilterBand: float = param(10.0, gt=0, unit='rad/s', doc="Bandwidth of both poles of the estimate's "
                                                               "low-pass filter.")
    filterRate: float = param(50000.0, gt=0, unit='Hz', doc='Internal rate of the desired-attitude derivative '
                                                            'filter.')
    Ibx: float = param(0.007, gt=0, unit='kg m^2', doc='Model inertia about body x (only when set explicitly).')
    Iby: float = param(0.007, gt=0, unit='kg m^2', doc='Model inertia about body y (only when set explicitly).')
    Ibz: float = param(0.012, gt=0, unit='kg m^2', doc='Model inertia about body z (only when set explicitly).')
    ko: float = param(100.0, ge=0, unit='1/s^2; N m/rad', doc='Attitude gain: K_o of Eq. (3.5) (Controller), '
                                                               'K_O of Eq. (3.10) (PController).')
    koi: float = param(0.0, ge=0, unit='1/s^3; N m/(rad s)', doc='Attitude integral gain.')
    kod: float = param(1.0, ge=0, unit='1/s; N m s/rad', doc='Attitude-rate gain: of Eq. (3.5) (Controller), '
                                                              'D_O of Eq. (3.10) (PController).')
    kp: float = param(100.0, ge=0, unit='1/s^2; N/m', doc='Position gain: K_p of Eq. (3.1) (Controller), K_P '
                                                           'of Eq. (3.9) (PController).')
    kpi: float = param(0.0, ge=0, unit='1/s^3; N/(m s)', doc='Position integral gain.')
    kpd: float = param(10.0, ge=0, unit='1/s; N s/m', doc='Velocity gain: of Eq. (3.1) (Controller), K_D of '
                                                           'Eq. (3.9) (PController).')
    k1: float = param(100.0, gt=0, unit='rad/s', doc='Bandwidth of the first pole of the desired-attitude '
                                                     'filter.')
    k2: float = param(100.0, gt=0, unit='rad/s', doc='Bandwidth of the second pole of the desired-attitude '
                                                     'filter.')
    landing: bool = param(False, doc='Land and switch the motors off after the last trajectory point (else '
                                     'hover there).')
    m: float = param(0.68, gt=0, unit='kg', doc='Model mass (only when set explicitly).')
    plotTrajectory: bool = param(False, doc='Publish the desired point being tracked on /plotTrajectory.')
    rate: float = param(1000.0, gt=0, unit='Hz', doc='Nominal control rate; its period is the step when '
                                                     'odometry stamps do not advance.')
    v: float = param(100.0, ge=0, unit='1/s', doc='Coupling parameter nu of Eq. (3.10).')
    model_scale: float = param(1.0, gt=0, doc="Scale of the true vehicle's mass and inertia giving the "
                                              "controller's model.")
    max_tilt: float = param(0.6, gt=0, lt=math.pi / 2, unit='rad', doc='Bound on the demanded roll and pitch '
                                                                       '(< pi/2 keeps Eqs. (3.3)-(3.4) '
                                                                       'defined).')
    min_lift_acceleration: float = param(2.0, gt=0, unit='m/s^2', doc='Least upward specific thrust demanded '
                                                                      '(> 0 keeps u_T > 0).')
    max_yaw_error: float = param(0.5, gt=0, unit='rad', doc="Bound on the heading error fed back (keeps the yaw "
                                                            "moment within the rotors' reach).")
    max_approach_speed: float = param(0.0, ge=0, unit='m/s', doc='Controller: most horizontal speed a position '
                                                                  'error asks, (kp / kpd) |e| of Eq. (3.1) (0: '
                                                                  'unbounded).')
    takeoff_idle: bool = param(False, doc='Take-off from rest: motors idle (no thrust) until the reference '
                                          'leaves the start.')
    takeoff_kpi: float = param(0.0, ge=0, unit='1/s^3', doc='While the vehicle stands on the ground it takes '
                                                             'off from, the rate at which the weight the model '
                                                             'misses is learnt before lift-off: Controller, the '
                                                             'gain of the vertical position integral (0: kpi; the '
                                                             'horizontal integral is held there); PController, '
                                                             'the estimate\'s vertical force grows by m '
                                                             'takeoff_kpi e_z per second (0: not learnt there), '
                                                             'and, pivoted on a foot before lift-off, from an '
                                                             'error below the reference only.')
    takeoff_torque_share: float = param(0.5, gt=0, le=1, doc="Share of the rotors' roll and pitch torque "
                                                               'authority the law may demand on the ground at '
                                                               'take-off: from the start of a flight from rest '
                                                               'until its lowest foot first rises 2 cm above the '
                                                               'ground (in flight 0.5).')
    landing_torque_share: float = param(0.5, gt=0, le=1, doc="Share of the rotors' roll and pitch torque "
                                                               'authority the law may demand while a foot is down '
                                                               'on the take-off ground again after lift-off (a '
                                                               "landing's contact, within 2 mm) and the vehicle "
                                                               'is tilted beyond level_tolerance (in flight 0.5).')
    integral_limit: float = param(0.5, ge=0, unit='m s', doc='Anti-windup bound on each component of the '
                                                             'position-error integral.')
    attitude_integral_limit: float = param(0.2, ge=0, unit='rad s', doc='Anti-windup bound on each component '
                                                                        'of the attitude-error integral.')
    odom_timeout: float = param(0.5, gt=0, unit='s', doc='Wall time without odometry that triggers the '
                                                         'failsafe.')
    failsafe_thrust_ratio: float = param(0.95, ge=0, le=1, doc='Failsafe thrust as a fraction of the estimated '
                                                               'hover thrust (< 1: a slow descent).')
    landing_speed: float = param(0.2, gt=0, unit='m/s', doc='Descent speed of the landing phase.')
    landing_acceleration: float = param(0.5, gt=0, unit='m/s^2', doc='Acceleration used to reach and leave the '
                                                                     'landing speed.')
    ground_clearance: float = param(0.01, ge=0, unit='m', doc='Height above the take-off ground below which the '
                                                              'vehicle counts as grounded.')
    touchdown_speed: float = param(0.05, ge=0, unit='m/s', doc='Vertical speed below which a grounded vehicle '
                                                               'counts as landed (and below which a vehicle '
                                                               'starting a flight counts as resting).')
    touchdown_time: float = param(0.3, gt=0, unit='s', doc='Time over which the thrust is ramped to zero after '
                                                           'touchdown (phase landed) once level, before motors '
                                                           'off.')
    level_rate: float = param(0.5, gt=0, unit='rad/s', doc='Landed: rate at which the desired roll and pitch go '
                                                           'to zero before the spin-down (a vehicle that '
                                                           'touched with one foot comes down onto the others '
                                                           'at about 0.17 m x this rate).')
    level_tolerance: float = param(0.02, gt=0, unit='rad', doc='Landed: tilt below which the vehicle counts as '
                                                               'level on its feet and the spin-down starts.')
    blend_time: float = param(2.0, gt=0, unit='s', doc='Time over which a replacing trajectory absorbs its '
                                                       'offset from the tracked point.')

    @property
    def period(self) -> float:
        """Nominal control period 1 / rate [s]."""
        return 1.0 / self.rate


def controller_model(config: ControllerConfig, explicit: Iterable[str] = (),
                     vehicle: VehicleModel | None = None) -> VehicleModel:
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


def mission_config(kind: str, path: str | None = None, **overrides: Any) -> ControllerConfig:
    """ControllerConfig of the mission YAML (config/controller.yaml) for ``kind`` 'passivity' or 'hierarchical'.

    The hierarchical law reads the file's ``hierarchical:`` section over the top level, as the Controller node
    does with its private parameters; ``overrides`` (field names) win over both.
    """
    if kind not in KINDS:
        raise ValueError(f'controller kind must be one of {", ".join(KINDS)}, got {kind!r}')
    path = path or os.path.join(PACKAGE_DIR, 'config', 'controller.yaml')
    config = ControllerConfig.load_yaml(path, section='hierarchical' if kind == 'hierarchical' else None)
    return dataclasses.replace(config, **overrides)
