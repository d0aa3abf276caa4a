"""Every topic name of the package, in one place (as RotorS' default_topics.h).

Absolute names, as the original package used them; docs/ROS_API.md lists each with its type, frame and the
nodes at its two ends. Nodes and test nodes import these instead of writing the strings.
"""

CLOCK = '/clock'

# World and planning.
MAP = '/map'
MAP_METADATA = '/map_metadata'
PLAN_REQUEST = '/planRequest'
PLAN_STATUS = '/planStatus'
TRAJECTORY = '/trajectory'
DEBUG_PATH = '/debugPath'
DEBUG_PATH_POINTS = '/debugPathPoints'
OCTOMAP_VOXELS = '/octomapVoxels'  # APPlanner3D's occupied voxels (visualization_msgs/MarkerArray)

# Vehicle.
ODOMETRY_NED = '/hummingbird/odometryNED'
ODOMETRY_ENU = '/hummingbird/ground_truth/odometry'
WRENCH_NED = '/hummingbird/command/wrenchNED'
MOTOR_SPEED = '/hummingbird/motor_speed'
COLLISION = '/hummingbird/collision'
SATURATION = '/hummingbird/saturation'
FAULT = '/hummingbird/fault'

# Controller.
CONTROLLER_STATE = '/hummingbird/controller_state'
REFERENCE = '/hummingbird/reference'
PLOT_TRAJECTORY = '/plotTrajectory'
TRAJECTORY_POINT = '/trajectoryPoint'  # the same point under the original's second name

# Mission.
MISSION_RESULT = '/mission/result'
GOAL = '/mission/goal'  # geometry_msgs/PoseStamped from scripts, handled as NAV_GOAL (the Manager)
GOAL_STATUS = '/mission/goal_status'  # std_msgs/String, latched: "accepted: ..." | "refused: ..." per goal

# Global parameter namespaces.
WIND_NAMESPACE = '/wind/'

# Visualisation (mission_visualizer -> RViz; frame world, ENU).
VIZ_TRAIL = '/visualization/trail'
VIZ_DESIRED = '/visualization/desired'
VIZ_WAYPOINTS = '/visualization/waypoints'
VIZ_OCTOMAP = '/visualization/octomap'
NAV_GOAL = '/move_base_simple/goal'  # RViz's "2D Nav Goal" tool (config/mission.rviz)

# Exploration (issue 15): the simulated LIDAR, the map built in flight, the explorer's replanning.
LIDAR = '/hummingbird/lidar'  # sensor_msgs/PointCloud2, frame hummingbird/lidar (Simulator, ~lidar true)
MAP_VOXELS = '/octomapper/voxels'  # visualization_msgs/MarkerArray, occupied voxels, frame world (OctoMapper)
EXPLORER_STATUS = '/explorer/status'  # std_msgs/String, latched: each plan, replan, arrival or failure
