"""Configuration of the artificial-potential planner: every parameter of the report's table 2.1, plus our bounds.

Field names are the ROS private parameter names of APPlanner2D (table 2.1, alphabetical there); defaults are the
table's. The fields after ``sampleTimeMax`` are ours: they bound what the original left unbounded (acceleration
of the whole trajectory, clearance, number of integration steps, planning wall time). Declared, checked and
loaded with :mod:`quad_control.config`: ``eta`` is an alias of ``etaObst`` and ``etaWall``, and setting
``sampleTime`` makes the sample time constant (table 2.1).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from quad_control.config import Config, ConfigError, param

__all__ = ['ConfigError', 'PlannerConfig']


@dataclass
class PlannerConfig(Config):
    """Planner parameters (table 2.1 names and defaults; lengths in m, angles in rad, times in s)."""

    ALIASES: ClassVar = {'eta': ('etaObst', 'etaWall')}

    showPath: bool = param(False, doc='Publish the planned trajectory as nav_msgs/Path on /debugPath (frame '
                                      'worldNED).')
    showPathPoints: bool = param(False, doc='Publish the planned positions as geometry_msgs/PoseArray on '
                                            '/debugPathPoints.')
    eta: float = param(1.0, gt=0, unit='m', doc='Range of influence of every obstacle; when given it sets '
                                                'etaObst = etaWall = eta.')
    etaObst: float = param(1.0, gt=0, unit='m', doc='Range of influence eta_0 of the obstacles other than the '
                                                    'wall, Eq. (2.2).')
    etaWall: float = param(1.0, gt=0, unit='m', doc='Range of influence eta_0 of the outer wall, Eq. (2.2).')
    gamma: float = param(2.0, choices=(2.0, 3.0), doc='Exponent gamma of the repulsive force, Eq. (2.2).')
    goalDistAvg: float = param(0.1, ge=0, unit='m', doc='Goal distance beyond which the goal does not ask for a '
                                                        'sample time finer than sampleTimeMax.')
    goalDistMin: float = param(0.05, ge=0, unit='m', doc='Goal distance under which sampleTimeMin is used '
                                                         '(between the two: their average).')
    ka: float = param(1.0, gt=0, unit='1/s', doc='Attractive gain k_a, Eq. (2.1).')
    kr: float = param(1.0, gt=0, unit='m^3/s for gamma 2', doc='Repulsive gain k_r,i = k_r of every obstacle, '
                                                              'Eq. (2.2).')
    maxVel_o: float = param(0.0, ge=0, unit='rad/s', doc='Maximum yaw rate; 0 means unlimited.')
    maxVel_p: float = param(0.0, ge=0, unit='m/s', doc='Maximum linear speed, cap of the total force (2.3); 0 '
                                                       'means unlimited.')
    maxVerticalAcc: float = param(5.0, gt=0, unit='m/s^2', doc='Maximum vertical acceleration |a_z|.')
    navErrTolerance: float = param(0.005, gt=0, unit='m', doc='Distance at which the escape path counts its end '
                                                              'point as reached.')
    navEta: float = param(0.5, ge=0, unit='m', doc='Growth of the obstacles in the navigation-function submap '
                                                   '(clearance kept by the escape path).')
    navFuncRadius: float = param(3.0, gt=0, unit='m', doc='Half side of the square submap, centred on the UAV, '
                                                          'on which the navigation function is built.')
    navMaxDisp: float = param(0.01, gt=0, unit='m', doc='Least progress towards the goal over one second of '
                                                        'trajectory; less than this is a local minimum.')
    navMaxFt: float = param(0.1, gt=0, unit='m/s', doc='Total-force norm under which the UAV, away from the '
                                                       'goal, is in a local minimum.')
    navRatio: int = param(1, ge=1, doc='Submap cell size as a multiple of the occupancy-grid resolution.')
    navSampleTime: float = param(0.0, ge=0, unit='s', doc="Sample time of the escape path; 0 means "
                                                          "sampleTimeMin (table 2.1's default).")
    navVelocity: float = param(1.0, gt=0, unit='m/s', doc='Cruise speed along the escape path.')
    o_eps: float = param(0.01, gt=0, unit='rad', doc="A waypoint's yaw is reached when the absolute wrapped yaw "
                                                     "error is at most o_eps.")
    p_eps: float = param(0.01, gt=0, unit='m', doc="A waypoint's position is reached when the position error "
                                                   "norm is at most p_eps.")
    qDiffMin: float = param(0.0, ge=0, unit='m', doc='Maximum displacement of one step taken with sampleTimeMin; '
                                                     '0 means unlimited.')
    qDiffMax: float = param(0.0, ge=0, unit='m', doc='Maximum displacement of one step taken with sampleTimeMax; '
                                                     '0 means unlimited.')
    rate: float = param(100.0, gt=0, unit='Hz', doc="Rate of the node's idle loop (requests are planned as soon "
                                                    "as they arrive).")
    sampleTime: float = param(0.01, gt=0, unit='s', doc='Constant sample time, used instead of the variable one '
                                                        'when variableSampleTime is false.')
    sampleTimeMin: float = param(0.001, gt=0, unit='s', doc='Finest sample time (near obstacles or the goal), '
                                                            'section 2.1.')
    sampleTimeMax: float = param(0.01, gt=0, unit='s', doc='Coarsest sample time (far from obstacles and goal), '
                                                           'section 2.1.')
    variableSampleTime: bool = param(True, doc='False when sampleTime is given (the report: then a constant T '
                                               'is used); set by the loaders.')
    maxAcc: float = param(2.0, gt=0, unit='m/s^2', doc='Bound on the norm of the commanded linear acceleration '
                                                       'anywhere in the trajectory (and, read in rad/s^2, on the '
                                                       'yaw acceleration).')
    maxJerk: float = param(10.0, gt=0, unit='m/s^3', doc='Bound on the norm of the commanded linear jerk anywhere '
                                                         'in the trajectory (and, read in rad/s^3, on the yaw '
                                                         'jerk): the acceleration is continuous, piecewise linear.')
    minClearance: float = param(0.1, ge=0, unit='m', doc='Least distance from the planned centre to any occupied '
                                                         'cell; a plan that passes closer is refused with status '
                                                         'COLLISION (a safety net: the potentials and the escape '
                                                         'normally keep far more).')
    maxSteps: int = param(2000000, ge=1, doc='Bound on the number of integration steps of one request.')
    maxPlanTime: float = param(5.0, gt=0, unit='s', doc='Bound on the wall time spent planning one request.')
    clearanceMargin: float = param(0.1, ge=0, unit='m', doc="Margin added to the vehicle's radius (rotor tips, "
                                                         "from the URDF): a waypoint nearer an occupied cell than "
                                                         "radius + clearanceMargin is refused, and so is a plan "
                                                         "passing nearer (status COLLISION).")
    maxAltitude: float = param(10.0, gt=0, unit='m', doc='Ceiling above the ground: a pose with NED z < '
                                                         '-maxAltitude is refused.')
    maxPoints: int = param(200000, ge=2, doc='Bound on the points of one plan (about 27 MB on the wire), estimated '
                                             'before integrating (hover samples plus the fewest travel samples) '
                                             'and enforced after each segment.')
    unknownIsOccupied: bool = param(True, doc='Map cells of unknown occupancy (-1) count as occupied; false plans '
                                              'through them as free.')

    def check(self) -> None:
        if self.sampleTimeMin > self.sampleTimeMax:
            self.fail('sampleTimeMin', f'({self.sampleTimeMin} s) exceeds sampleTimeMax ({self.sampleTimeMax} s)')
        if self.goalDistMin > self.goalDistAvg:
            self.fail('goalDistMin', f'({self.goalDistMin} m) exceeds goalDistAvg ({self.goalDistAvg} m)')

    @classmethod
    def complete(cls, given: dict[str, Any]) -> dict[str, Any]:
        """Table 2.1: a given ``sampleTime`` makes the sample time constant (unless variableSampleTime is given)."""
        if 'sampleTime' in given and 'variableSampleTime' not in given:
            return {**given, 'variableSampleTime': False}
        return given

    @property
    def nav_sample_time(self) -> float:
        """Sample time [s] of the escape path (navSampleTime, or sampleTimeMin when it is 0)."""
        return self.navSampleTime if self.navSampleTime > 0 else self.sample_times[0]

    @property
    def sample_times(self) -> tuple[float, float, float]:
        """(min, average, max) sample times [s] of section 2.1 (all equal with a constant sampleTime)."""
        if not self.variableSampleTime:
            return (self.sampleTime,) * 3
        return (self.sampleTimeMin, 0.5 * (self.sampleTimeMin + self.sampleTimeMax), self.sampleTimeMax)

    @classmethod
    def from_dict(cls, params: Any) -> PlannerConfig:
        """A config from a mapping of parameter names (e.g. config/planner.yaml): :meth:`Config.from_mapping`."""
        return cls.from_mapping(params or {})
