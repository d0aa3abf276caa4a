"""3D planning on the octomap (the report's list of improvements: "3D planning could be implemented, using
the octomap instead of the occupancy grid").

- :mod:`.octree`: a .bt read straight into a voxel grid (occupied, free, unknown);
- :mod:`.voxels`: the planner's voxel map (axes north, east, up) and its 26-connected obstacles, the outer wall
  by MapAnalyzer's rule;
- :mod:`.distance`: exact 3D Euclidean distance fields and gradients per obstacle (eta_i of Eq. (2.2));
- :mod:`.lookup`: their per-cell trilinear terms, and the floor and the ceiling (:class:`~.lookup.Planes`);
- :mod:`.navigation`, :mod:`.escape`: the local-minimum escape by a 26-connected 3D navigation function;
- the inner loop is the 2D planner's, dimension-generic: the potentials loop
  (:func:`quad_control.planning.integrator.run_potentials`), the escape follower
  (:func:`quad_control.planning.follower.follow_path`), the jerk-limited kinematics;
- :mod:`.planner`: :class:`~.planner.APPlanner3D`; :mod:`.config`: :class:`~.config.Planner3DConfig`.
"""
