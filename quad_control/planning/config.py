"""Configuration of the artificial-potential planner: every parameter of the report's table 2.1, plus our bounds.

Field names are the ROS private parameter names of APPlanner2D (table 2.1, alphabetical there); defaults are the
table's. The fields after ``sampleTimeMax`` are ours: they bound what the original left unbounded (acceleration
of the whole trajectory, clearance, number of integration steps, planning wall time).
"""
import dataclasses
import math
from dataclasses import dataclass


class ConfigError(ValueError):
    """A planner parameter has an invalid value (the message names the parameter)."""


@dataclass
class PlannerConfig:
    """Planner parameters (table 2.1 names and defaults; lengths in m, angles in rad, times in s)."""

    showPath: bool = False
    """Publish the planned trajectory as nav_msgs/Path on /debugPath (frame worldNED)."""
    showPathPoints: bool = False
    """Publish the planned positions as geometry_msgs/PoseArray on /debugPathPoints."""
    eta: float = 1.0
    """Range of influence of every obstacle [m]; when set as a parameter it sets etaObst = etaWall = eta."""
    etaObst: float = 1.0
    """Range of influence eta_0 of the obstacles other than the wall [m], Eq. (2.2)."""
    etaWall: float = 1.0
    """Range of influence eta_0 of the outer wall [m], Eq. (2.2)."""
    gamma: float = 2.0
    """Exponent gamma of the repulsive force, 2 or 3, Eq. (2.2)."""
    goalDistAvg: float = 0.1
    """Goal distance [m] beyond which the goal does not ask for a sample time finer than sampleTimeMax."""
    goalDistMin: float = 0.05
    """Goal distance [m] under which sampleTimeMin is used (between the two: their average)."""
    ka: float = 1.0
    """Attractive gain k_a [1/s], Eq. (2.1)."""
    kr: float = 1.0
    """Repulsive gain k_r,i = k_r of every obstacle [m^3/s for gamma 2], Eq. (2.2)."""
    maxVel_o: float = 0.0
    """Maximum yaw rate [rad/s]; 0 means unlimited."""
    maxVel_p: float = 0.0
    """Maximum linear speed [m/s], cap of the total force (2.3); 0 means unlimited."""
    maxVerticalAcc: float = 5.0
    """Maximum vertical acceleration |a_z| [m/s^2]."""
    navErrTolerance: float = 0.005
    """Distance [m] at which the escape path counts its end point as reached."""
    navEta: float = 0.5
    """Growth [m] of the obstacles in the navigation-function submap (clearance kept by the escape path)."""
    navFuncRadius: float = 3.0
    """Half side [m] of the square submap, centred on the UAV, on which the navigation function is built."""
    navMaxDisp: float = 0.01
    """Least progress [m] towards the goal over one second of trajectory; less than this is a local minimum."""
    navMaxFt: float = 0.1
    """Total-force norm [m/s] under which the UAV, away from the goal, is in a local minimum."""
    navRatio: int = 1
    """Submap cell size as a multiple of the occupancy-grid resolution."""
    navSampleTime: float = 0.0
    """Sample time [s] of the escape path; 0 means sampleTimeMin (table 2.1's default)."""
    navVelocity: float = 1.0
    """Cruise speed [m/s] along the escape path."""
    o_eps: float = 0.01
    """A waypoint's yaw is reached when the absolute wrapped yaw error is at most o_eps [rad]."""
    p_eps: float = 0.01
    """A waypoint's position is reached when the position error norm is at most p_eps [m]."""
    qDiffMin: float = 0.0
    """Maximum displacement [m] of one step taken with sampleTimeMin; 0 means unlimited."""
    qDiffMax: float = 0.0
    """Maximum displacement [m] of one step taken with sampleTimeMax; 0 means unlimited."""
    rate: float = 100.0
    """Rate [Hz] of the node's idle loop (requests are planned as soon as they arrive)."""
    sampleTime: float = 0.01
    """Constant sample time [s], used instead of the variable one when ``variableSampleTime`` is false."""
    sampleTimeMin: float = 0.001
    """Finest sample time [s] (near obstacles or the goal), section 2.1."""
    sampleTimeMax: float = 0.01
    """Coarsest sample time [s] (far from obstacles and goal), section 2.1."""
    variableSampleTime: bool = True
    """False when the user set ``sampleTime`` (the node sets this; the report: then a constant T is used)."""
    maxAcc: float = 2.0
    """Bound [m/s^2] on the norm of the commanded linear acceleration anywhere in the trajectory (and, read in
    rad/s^2, on the yaw acceleration)."""
    minClearance: float = 0.1
    """Least distance [m] from the planned centre to any occupied cell; a plan that passes closer is refused
    with status COLLISION (a safety net: the potentials and the escape normally keep far more)."""
    maxSteps: int = 2000000
    """Bound on the number of integration steps of one request."""
    maxPlanTime: float = 5.0
    """Bound [s] on the wall time spent planning one request."""
    clearanceMargin: float = 0.1
    """Margin [m] added to the vehicle's radius (rotor tips, from the URDF): a waypoint nearer an occupied cell
    than radius + clearanceMargin is refused, and so is a plan passing nearer (status COLLISION)."""
    maxAltitude: float = 10.0
    """Ceiling [m] above the ground: a pose with NED z < -maxAltitude is refused."""
    maxPoints: int = 200000
    """Bound on the points of one plan (about 27 MB on the wire), estimated before integrating (hover samples
    plus the fewest travel samples) and enforced after each segment."""
    unknownIsOccupied: bool = True
    """Map cells of unknown occupancy (-1) count as occupied; false plans through them as free."""

    def __post_init__(self):
        self.validate()

    @property
    def nav_sample_time(self):
        """Sample time [s] of the escape path (navSampleTime, or sampleTimeMin when it is 0)."""
        return self.navSampleTime if self.navSampleTime > 0 else self.sample_times[0]

    @property
    def sample_times(self):
        """(min, average, max) sample times [s] of section 2.1 (all equal with a constant sampleTime)."""
        if not self.variableSampleTime:
            return (self.sampleTime,) * 3
        return (self.sampleTimeMin, 0.5 * (self.sampleTimeMin + self.sampleTimeMax), self.sampleTimeMax)

    def validate(self):
        """Raise :class:`ConfigError` naming the first parameter with an invalid value."""
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, float) and not math.isfinite(value):
                raise ConfigError(f'parameter {f.name} must be finite, got {value}')
        positive = ('etaObst', 'etaWall', 'ka', 'kr', 'maxVerticalAcc', 'navErrTolerance', 'navFuncRadius',
                    'navMaxDisp', 'navMaxFt', 'navVelocity', 'o_eps', 'p_eps', 'rate', 'sampleTime',
                    'sampleTimeMin', 'sampleTimeMax', 'maxAcc', 'maxPlanTime', 'maxAltitude')
        for name in positive:
            if not getattr(self, name) > 0:
                raise ConfigError(f'parameter {name} must be positive, got {getattr(self, name)}')
        for name in ('maxVel_o', 'maxVel_p', 'qDiffMin', 'qDiffMax', 'navSampleTime', 'navEta',
                     'goalDistAvg', 'goalDistMin', 'minClearance', 'clearanceMargin'):
            if getattr(self, name) < 0:
                raise ConfigError(f'parameter {name} must be >= 0, got {getattr(self, name)}')
        if self.gamma not in (2.0, 3.0):
            raise ConfigError(f'parameter gamma must be 2 or 3 (Eq. 2.2), got {self.gamma}')
        if self.sampleTimeMin > self.sampleTimeMax:
            raise ConfigError(f'parameter sampleTimeMin ({self.sampleTimeMin}) exceeds sampleTimeMax '
                              f'({self.sampleTimeMax})')
        if self.goalDistMin > self.goalDistAvg:
            raise ConfigError(f'parameter goalDistMin ({self.goalDistMin}) exceeds goalDistAvg ({self.goalDistAvg})')
        for name, least in (('navRatio', 1), ('maxSteps', 1), ('maxPoints', 2)):
            value = getattr(self, name)
            if int(value) != value or value < least:
                raise ConfigError(f'parameter {name} must be an integer >= {least}, got {value}')

    @classmethod
    def from_dict(cls, params):
        """A config from a mapping of parameter names (e.g. config/planner.yaml); ``eta`` sets both ranges.

        Unknown names raise :class:`ConfigError` (a typo must not silently keep a default).
        """
        params = dict(params or {})
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(params) - names)
        if unknown:
            raise ConfigError(f'unknown planner parameter(s): {", ".join(unknown)}')
        if 'eta' in params:
            params['etaObst'] = params['etaWall'] = params['eta']
        if 'sampleTime' in params and 'variableSampleTime' not in params:
            params['variableSampleTime'] = False
        return cls(**params)
