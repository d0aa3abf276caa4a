TrajectoryPoint[] points
