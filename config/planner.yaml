# APPlanner2D private parameters for the report's mission (the original package's launch values).
# Every other parameter keeps its table 2.1 default (see quad_control/planning/config.py).
sampleTimeMin: 0.002
sampleTimeMax: 0.01
etaWall: 1.2
etaObst: 1.75
ka: 1.0
kr: 3.0
maxVel_p: 0.3
maxVel_o: 0.5
navFuncRadius: 3.0
navEta: 0.5
navVelocity: 0.25
navSampleTime: 0.01
navRatio: 2
showPath: true
showPathPoints: true
# Our bounds beyond table 2.1 (defaults, written out so that they can be found; see PlannerConfig):
clearanceMargin: 0.1      # [m] added to the vehicle's radius (rotor tips, 0.27 m from the URDF): waypoints and
                          # plans nearer an occupied cell than radius + clearanceMargin are refused
maxAltitude: 10.0         # [m] ceiling: a pose with NED z < -maxAltitude is refused
maxPoints: 200000         # bound on the points of one plan, estimated before integrating (about 27 MB on the wire)
maxAcc: 0.4               # [m/s^2] bound on the acceleration's norm (and, in rad/s^2, the yaw's); default 2.0.
                          # The controllers' error grows with the commanded acceleration (their model is 10 %
                          # light): at 2.0 the escape's hand-overs (a 45 degree turn at 0.25 m/s) took 0.9 m/s^2
                          # and the Controller erred 2.5 cm there, at 0.4 it errs 1.4 cm; the plan takes 75.2 s
                          # instead of 74.5 s
maxJerk: 10.0             # [m/s^3] bound on the jerk's norm (and, in rad/s^3, on the yaw jerk) in every segment:
                          # the acceleration ramps instead of stepping
unknownIsOccupied: true   # unknown map cells (-1) count as occupied; false plans through them as free
