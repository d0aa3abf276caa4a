# Mission configuration of the controller nodes (SPEC section 8); parameters absent here keep table 3.1's
# defaults. Loaded into the node's private namespace: PController reads the top level; Controller reads the
# `hierarchical` section in preference (its gains are accelerations per unit error, Eqs. (3.1) and (3.5),
# where PController's are forces and torques, Eqs. (3.9)-(3.10)).
#
# The model is wrong on purpose: mass and inertia are the true vehicle's (config/hummingbird.yaml + URDF)
# scaled by model_scale; set m / Ibx / Iby / Ibz explicitly to override it.
model_scale: 0.9
landing: true
plotTrajectory: true
estimator: true

# Outer loop, Eq. (3.9): K_P / m = 11.6 s^-2 and K_D / m = 4.7 s^-1 (about 3.4 rad/s, damping 0.68) on the
# model mass 0.644 kg; the estimator removes the steady error the wind and the mass error would leave.
kp: 7.5
kpd: 3.0
# Inner loop, Eq. (3.10), in Euler coordinates with M = Q^T I Q (about 0.0068 kg m^2 in roll/pitch):
# M e'' + (M v + kod) e' + (kod v + ko) e = 0 -> poles near -11 and -146 rad/s with v = 10, kod = 1, ko = 1.
ko: 1.0
kod: 1.0
v: 10.0
# Estimator, Eq. (3.8): time constant 1/c0 = 0.1 s, smoothed by a 10 rad/s critically damped LP2Filter.
c0: 10.0
estFilterBand: 10.0
# Desired-attitude derivative filter: poles at 100 and 10 rad/s (the original's mission values).
k1: 100.0
k2: 10.0

hierarchical:
  # Eq. (3.1): 4 s^-2 and 4 s^-1 (2 rad/s, critically damped); the integral (1 s^-3) removes the steady error
  # the unmodelled weight and the wind leave (no estimator in this law). Eq. (3.5): 20 rad/s, damping 1.
  kp: 4.0
  kpd: 4.0
  kpi: 1.0
  ko: 400.0
  kod: 40.0
  k1: 100.0
  k2: 100.0
