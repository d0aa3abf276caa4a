# Private parameters of the Simulator node (docs/ROS_API.md, Simulator; the wind is in the global wind/* parameters,
# config/wind.yaml). Loaded by main.launch and scene.launch; the launch files' args override world, gui, rtf.
world: arena              # a world name in worlds/ or a path to an SDF world
spawn: [0.0, -9.0, 0.0]   # ENU position of the bottom of the UAV [m]: on the ground at (0, -9)
spawn_yaw: 1.5707963      # ENU heading [rad]: nose north, NED yaw 0, the mission's first pose
settle_time: 0.5          # motors-off time to come to rest on the ground before t = 0 [s]
gui: false                # PyBullet GUI (headless by default)
rtf: 1.0                  # real-time factor: 1 = paced to the wall clock, 0 = as fast as possible
lockstep: true            # with a controller connected, each step waits for the command answering it
lockstep_timeout: 1.0     # longest wait for that command [s, wall]; then the last command is reused
tf_rate: 100.0            # dynamic TF rate [Hz, simulated time] (odometry is published at every step)
clock_rate: 1000.0        # /clock rate [Hz, simulated time]; >= 1000 publishes it at every step
substeps: 10              # PyBullet sub-steps per 1 ms step (integration accuracy)
impact_speed: 1.0         # touching the ground faster than this [m/s] is a collision (landing is not)
wait_for_controller: false # hold the simulation at t = 0 until a controller is connected
wait_for_nodes: []        # nodes that must receive all their topics (odometry included) before t = 0
wait_for_nodes_timeout: 60.0 # longest wait for them [s, wall]; then the simulation starts without them
