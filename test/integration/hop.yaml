# A short mission for the launch tests (world NED): take-off to 1 m above the start, hover 0.5 s, land.
x0: -9.0
y0: 0.0
z0: 0.0
yaw0: 0.0
steadyTime0: 0.5
x1: -9.0
y1: 0.0
z1: -1.0
x2: -9.0
y2: 0.0
z2: -0.05
