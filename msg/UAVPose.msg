# Flat outputs of a quadrotor: position and yaw (world NED unless a frame says otherwise).
geometry_msgs/Point position
float64 yaw
