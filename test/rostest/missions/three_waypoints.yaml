# worldFile.test: 3 waypoints (world NED) in the world the test writes: take off at NED (-3, 0), fly north past a
# pillar to NED (3, 0) while descending to 5 cm, facing north. The package's mission has 4: none may leak in.
x0: -3.0
y0: 0.0
z0: 0.0
x1: -3.0
y1: 0.0
z1: -1.0
x2: 3.0
y2: 0.0
z2: -0.05
steadyTime0: 1.0
steadyTime1: 1.0
