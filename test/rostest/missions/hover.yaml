# goal.test: take off from the arena's spawn point to 1 m and hover 40 s there (world NED), the time to send goals.
x0: -9.0
y0: 0.0
z0: 0.0
x1: -9.0
y1: 0.0
z1: -1.0
steadyTime0: 40.0
