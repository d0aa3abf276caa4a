# A short mission for the smoke campaign (Manager parameters, world NED [m, rad]): take off 1 m above the spawn
# point, fly 2 m east (NED y), land. About 17 s simulated.
x0: -9.0
y0: 0.0
z0: 0.0
yaw0: 0.0
x1: -9.0
y1: 0.0
z1: -1.0
x2: -9.0
y2: 2.0
z2: -1.0
x3: -9.0
y3: 2.0
z3: -0.05
steadyTime0: 0.5
steadyTime1: 0.5
