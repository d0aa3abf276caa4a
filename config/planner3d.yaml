# APPlanner3D private parameters: the values of config/planner.yaml (table 2.1 and the 2D planner's bounds, so
# that the arena plans as APPlanner2D does) plus the 3D ones (see quad_control/planning3d/config.py).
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
clearanceMargin: 0.1
maxAcc: 0.4               # [m/s^2] as config/planner.yaml (the controllers err less at gentler accelerations)
maxJerk: 10.0             # [m/s^3] the jerk bound of every segment (the default, written out)
maxPoints: 200000
unknownIsOccupied: true   # voxels outside the octomap's leaves count as occupied
# 3D: the octomap is worlds/octo/<world>.bt (the launch file sets ~world), or ~octomap_file.
navResolution3D: 0.2      # [m] cell of the 3D navigation function (a multiple of the octomap's 0.1 m)
minAltitude: 0.0          # [m] floor (the ground)
maxAltitude: 4.5          # [m] ceiling, below the octomaps' 5 m top
etaFloor: 0.3             # [m] floor's range of influence, cut per segment to the goal's height
etaCeiling: 0.3           # [m] ceiling's range of influence
showOctomap: true         # occupied voxels as a MarkerArray on /octomapVoxels
