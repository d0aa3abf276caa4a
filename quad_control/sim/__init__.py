"""The PyBullet simulator of the Hummingbird (docs/ROS_API.md, Simulator), without ROS.

- :mod:`~quad_control.sim.allocation`: wrench command <-> rotor speeds ("+" layout), torque-first saturation;
- :mod:`~quad_control.sim.motors`: first-order motor lag (0.0125 s up, 0.025 s down);
- :mod:`~quad_control.sim.wind`: the constant wind force of table 1.1;
- :mod:`~quad_control.sim.simulator`: :class:`QuadSimulator`, the UAV in an SDF world stepped at 1 ms;
- :mod:`~quad_control.sim.collisions`: collision onsets (landing on the ground is not one);
- :mod:`~quad_control.sim.lockstep`, :mod:`~quad_control.sim.pacing`, :mod:`~quad_control.sim.settings`: the
  node's lockstep rendezvous, wall-clock pacing and typed parameters (``quad_control.nodes.simulator`` is the
  ROS adapter).
"""
