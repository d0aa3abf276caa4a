# Wind (table 1.1): a constant force on the UAV in world ENU [N]; the mission pushes 1 N along world x.
wind:
  enabled: true
  fx: 1.0
  fy: 0.0
  fz: 0.0
  model: hummingbird
  link: base_link
