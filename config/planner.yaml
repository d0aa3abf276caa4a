# APPlanner2D private parameters for the report's mission (SPEC section 7: the original's launch values).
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
