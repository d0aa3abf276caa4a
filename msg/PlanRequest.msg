# Waypoints to connect in order, hover time after each segment, and the map.
# An empty map (width or height 0) reuses the last map the planner analysed.
UAVPose[] q
float64[] steadyTime
nav_msgs/OccupancyGrid map
