# AscTec Hummingbird rotor and motor constants (RotorS values), read by the simulator and the controllers.
# Masses, inertias and rotor positions come from the URDF named here (the single source of the body model).
urdf: worlds/hummingbird/hummingbird.urdf
motor_constant: 8.54858e-06     # k_f: rotor thrust = k_f w^2 [N s^2 / rad^2]
moment_constant: 0.016          # rotor drag torque = moment_constant * thrust [m]
max_rot_velocity: 838.0         # rotor speed limit [rad/s] (lower limit 0)
time_constant_up: 0.0125        # first-order motor lag while speeding up [s]
time_constant_down: 0.025       # first-order motor lag while slowing down [s]
# Spin direction seen from above, per rotor link: front/back clockwise, left/right counter-clockwise.
rotors:
  - {link: rotor_0, direction: cw}    # front
  - {link: rotor_1, direction: ccw}   # left
  - {link: rotor_2, direction: cw}    # back
  - {link: rotor_3, direction: ccw}   # right
