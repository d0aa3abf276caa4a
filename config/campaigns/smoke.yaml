# Smoke campaign: 8 short flights over both controllers, the arena and random layouts, wind up to 2 N in any
# horizontal direction and the controller's model 20% off either way (rosrun quad_control campaign
# config/campaigns/smoke.yaml --out /tmp/smoke). Keys and distributions: docs/ROS_API.md, Tools: campaign.
# The UAV spawns at the mission's first waypoint and lands at its last (no spawn/goal keys: see poses.yaml).
flights: 8
seed: 1
world:
  choice:
    - arena
    - random: {pillars: 4, radius: [0.2, 0.35], boxes: 2, size: [0.4, 1.0], keep_out: 1.2, seed: 3, layouts: 2}
mission: short_mission.yaml
controller: {choice: [PController, Controller]}
model_scale: [0.8, 1.2]
wind: {speed: [0.0, 2.0], direction_deg: [0.0, 360.0], z: 0.0}
motor_time_constant_scale: 1.0
time_limit: 300
sim_margin: 20
