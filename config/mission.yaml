# Manager private parameters (docs/ROS_API.md, Manager): the report's mission in world NED [m, rad].
# A: spawn point on the ground, B: 1 m above it facing west, C: beyond the pillars, D: 5 cm above the ground.
# yaw3 is absent on purpose: it defaults to the previous yaw. steadyTime<i>: hover [s] after segment i.
x0: -9.0
y0: 0.0
z0: 0.0
yaw0: 0.0
x1: -9.0
y1: 0.0
z1: -1.0
yaw1: -1.5707963267948966
x2: 6.0
y2: 0.0
z2: -1.0
yaw2: 0.0
x3: 6.0
y3: 0.0
z3: -0.05
steadyTime0: 1.0
steadyTime1: 1.0
steadyTime2: 1.0
