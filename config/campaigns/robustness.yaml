# The report's robustness campaign: its mission (config/mission.yaml, 74 s simulated) with a wind of 0-3 N in
# any horizontal direction and the controller's model mass and inertia 30% under to 30% over the truth, both
# controllers, on the arena and on random layouts (6 pillars, 3 boxes, 1.5 m clear of start and goal).
# The spawn and goal are the mission's (no spawn/goal keys); the planner is APPlanner2D (the default).
#   rosrun quad_control campaign config/campaigns/robustness.yaml --out results/robustness
flights: 200
seed: 2026
world:
  choice:
    - arena
    - random: {pillars: 6, radius: [0.2, 0.4], boxes: 3, size: [0.4, 1.2], keep_out: 1.5, seed: 11}
mission: ../mission.yaml
controller: {choice: [PController, Controller]}
model_scale: [0.7, 1.3]
wind: {speed: [0.0, 3.0], direction_deg: [0.0, 360.0], z: 0.0}
motor_time_constant_scale: 1.0
time_limit: 900
sim_margin: 30
