# worldFile.test: 3 waypoints (world NED) in the world the test writes: from the ground at NED (-3, 0), climb to
# 1 m while flying north past a pillar to NED (3, 0), then descend there to 5 cm (a vertical last leg: braking
# near the ground tilts the UAV, and a rotor tip that touches drags it). The package's mission has 4 waypoints:
# none of them may leak in.
x0: -3.0
y0: 0.0
z0: 0.0
x1: 3.0
y1: 0.0
z1: -1.0
x2: 3.0
y2: 0.0
z2: -0.05
steadyTime0: 1.0
steadyTime1: 1.0
