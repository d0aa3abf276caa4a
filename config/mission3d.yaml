# Manager private parameters for the 3D world (worlds/obstacles3d.world), world NED [m, rad]: take off where the
# simulator spawns the UAV (ENU (0, -9), as in the arena), cross the world northwards at 1.5 m (over the low box,
# through the gate, under the beam, round the pillar: only a 3D plan can keep this line), land 5 cm above the
# ground at the north end.
x0: -9.0
y0: 0.0
z0: 0.0
yaw0: 0.0
x1: -9.0
y1: 0.0
z1: -1.5
yaw1: 0.0
x2: 7.5
y2: 0.0
z2: -1.5
yaw2: 0.0
x3: 7.5
y3: 0.0
z3: -0.05
steadyTime0: 1.0
steadyTime1: 1.0
steadyTime2: 1.0
