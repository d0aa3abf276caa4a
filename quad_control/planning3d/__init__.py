"""3D planning on the octomap (the report's list of improvements: "3D planning could be implemented, using
the octomap instead of the occupancy grid").

- :mod:`.octree`: a .bt read straight into a voxel grid (occupied, free, unknown);
- :mod:`.voxels`: the planner's voxel map (axes north, east, up) and its 26-connected obstacles, the outer wall
  by MapAnalyzer's rule;
- :mod:`.distance`: exact 3D Euclidean distance fields and gradients per obstacle (eta_i of Eq. (2.2));
- :mod:`.lookup`: their per-cell trilinear terms; :mod:`.integrator`: the potentials (2.1)-(2.3) in 3D with the
  floor and the ceiling;
- :mod:`.navigation`, :mod:`.escape`, :mod:`.follower`: the local-minimum escape by a 26-connected 3D
  navigation function, flown with the 2D planner's speed and acceleration bounds;
- :mod:`.planner`: :class:`~.planner.APPlanner3D`; :mod:`.config`: :class:`~.config.Planner3DConfig`.
"""
