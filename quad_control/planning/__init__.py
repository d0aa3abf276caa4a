"""Motion planning (report chapter 2): artificial potentials with navigation-function escapes, no ROS.

Modules, in the order data flows through them:
  config       PlannerConfig: table 2.1's parameters and defaults, plus maxAcc, maxJerk, minClearance, maxSteps,
               maxPlanTime, clearanceMargin, maxAltitude, maxPoints, unknownIsOccupied.
  arrays       numpy.typing aliases (FloatArray, IntArray, BoolArray).
  outcome      Segment: the typed outcome of the inner loops (reached, stuck, bounds, ...).
  distance     exact distance (to the occupied squares) and gradient fields per obstacle, bilinear lookups.
  potentials   Eqs. (2.1)-(2.3) as numpy functions.
  field_lookup per-cell bilinear terms of the distance fields for the integration loop.
  kinematics   samples, bounds, the jerk-limited step (braking curve, speed cap), braking at a segment's end.
  integrator   the potentials loop: Euler integration of (2.3) until reached or stuck, over the 2D fields or
               (APPlanner3D) the 3D ones with the floor and the ceiling: the one fast path, its reason in
               its docstring.
  follower     flying the escape polyline at navVelocity, (M, 2) or (M, 3) (APPlanner3D's).
  navigation   NavigationFunc: the wavefront (8-connected Dijkstra) navigation function and its descent.
  escape       submap, grown obstacles, navigation function target, line-of-sight escape polyline.
  planner      APPlanner2D: request checks, segments, escapes, hovering, status and reason.
  mission      the Manager's waypoint parameters; summary: plan_summary of a trajectory; plan_tool: the
               plan_mission command.
  trajectory   TrajectoryArrays (shared).

Choices where the report leaves room (documented in the modules):
  * frames: requests and trajectories are world NED, the map world ENU; the repulsive forces act in the
    horizontal plane, the attractive force (2.1) on the position error (x, y, z) and, separately, on the
    wrapped yaw error; maxVel_p caps the position force, maxVel_o the yaw rate;
  * sample time (section 2.1): each obstacle asks for sampleTimeMin inside its range of influence, the
    average within twice it, sampleTimeMax beyond; the goal asks for sampleTimeMin within goalDistMin, the
    average within goalDistAvg; the finer of the two requests is used;
  * local minimum: total force below navMaxFt while the attraction alone would exceed it, or less than
    navMaxDisp of progress towards the goal over one second; a minimum that persists after an escape doubles
    the submap (navFuncRadius is its half side) until it covers the map;
  * the outer wall is the first region met scanning the map image from its top-left corner (highest y row
    of the grid, lowest x first; see quad_control.mapping.analyzer);
  * the velocity follows the force at |a| <= maxAcc and |j| <= maxJerk (constant jerk between samples, so the
    acceleration is continuous: no step at a start); so that it can always stop in time, the force is also
    bounded by braking distances (towards the nearest obstacle and the goal, with the jerk's ramp) and the
    escape path slows down before sharp corners. These bounds are inactive at the mission's speeds. maxVel_p
    bounds the speed's norm (3D) in every segment type (potentials, escape path, settling);
  * safety: the clearance bound is the vehicle's radius (its rotor tips, VehicleModel.radius from the URDF)
    plus clearanceMargin (at least minClearance). A waypoint nearer an occupied cell is refused with its
    distance; a plan passing nearer (exact distance to the cells' squares) is refused (status COLLISION)
    rather than returned. Unknown cells are occupied unless unknownIsOccupied is false;
  * requests too big to plan are refused before integrating: a pose above maxAltitude, |yaw| > 2 pi, or a
    plan whose points (hover samples plus the fewest travel samples) would exceed maxPoints.
"""
