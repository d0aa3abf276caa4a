# One sample of a planned trajectory (world NED). v/a: linear = translational, angular.z = yaw rate/acc.
# t is the sample time of this point, i.e. the time step that separates it from the previous one [s].
UAVPose p
geometry_msgs/Accel v
geometry_msgs/Accel a
float64 t
