# Sampled spawn and goal: the short mission (config/campaigns/short_mission.yaml) taking off anywhere along the
# arena's open south side, heading north or east, and landing anywhere in a 4 m x 4 m square in the middle, on the
# arena and on random layouts drawn around each flight's spawn and goal (rosrun quad_control campaign
# config/campaigns/poses.yaml --out /tmp/poses). A draw the planner refuses (inside a pillar, nearer to one than
# its clearance bound, off the map) is recorded in the row's pose_refusals and drawn again (20 draws at most).
# Keys: docs/ROS_API.md, Tools: campaign.
flights: 8
seed: 4
world:
  choice:
    - arena
    - random: {pillars: 4, radius: [0.2, 0.35], boxes: 2, size: [0.4, 1.0], keep_out: 1.2, seed: 3}
mission: short_mission.yaml
planner: APPlanner2D        # APPlanner3D needs the world's octree (worlds/octo/arena.bt): arena only
controller: {choice: [PController, Controller]}
spawn: {x: [-4.0, 4.0], y: -9.0, yaw_deg: {choice: [0.0, 90.0]}}   # world ENU [m], ENU heading [deg]
goal: {x: [-2.0, 2.0], y: [-2.0, 2.0]}                           # world ENU [m] of the landing point
model_scale: [0.9, 1.1]
wind: {speed: [0.0, 1.0], direction_deg: [0.0, 360.0], z: 0.0}
time_limit: 300
sim_margin: 20
