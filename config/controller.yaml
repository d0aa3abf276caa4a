# Mission configuration of the controller nodes (docs/ROS_API.md, Controllers); parameters absent here keep table 3.1's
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

# Gains tuned in closed loop on the planned mission (PyBullet core in-process, model 10% under, 1 N wind),
# from the original's kp 7.5, kpd 3, ko 1, v 10, k2 10: the errors come from the planner's acceleration
# steps (0 -> 2 m/s^2 at once), which the attitude must follow as fast as the rotors allow.
# Outer loop, Eq. (3.9): K_P / m = 15.5 s^-2, K_D / m = 6.2 s^-1 on the model mass 0.644 kg (3.9 rad/s,
# damping 0.79); the estimator removes the steady error the wind and the mass error would leave.
kp: 10.0
kpd: 4.0
# Inner loop, Eq. (3.10), in Euler coordinates (M = Q^T I Q, about 0.0068 kg m^2 in roll and pitch):
# M e'' + (M v + kod) e' + (kod v + ko) e = 0, i.e. (M s + kod)(s + v) + ko: poles near -5.1 and -294 rad/s
# in roll/pitch. A small v (5 rather than 10-30) tracked best: the attitude follows its filtered reference
# through the feed-forward terms, and a larger v turned every acceleration step into saturated torques.
ko: 1.0
kod: 2.0
v: 5.0
# Estimator, Eq. (3.8): time constant 1/c0 = 33 ms, smoothed by a 30 rad/s critically damped LP2Filter. Eq. (3.8)
# learns the weight the model misses and the wind only after lift-off (the ground carries the one, friction holds
# the other): the weight is learnt on the feet from the height error instead (takeoff_kpi, below), the wind's lag
# is the take-off's error. In-process mission: 10 / 10 gave 6.9 cm at 0.6 s after lift-off (2.45 cm after the
# take-off), 30 / 30 gives 3.0 cm (2.2 cm after the take-off).
c0: 30.0
estFilterBand: 30.0
# Ground phases: grounded (estimate and integrals held) only within 0.5 mm of the take-off ground, so the
# estimator starts learning at lift-off (1 cm held it 0.1 s into the climb: 3.4 cm at 2 mm, 3.0 cm at 0.5 mm);
# landing at 0.1 m/s, so that the touchdown is at most 0.15 m/s.
ground_clearance: 0.0005
# Motors idle on the ground (estimate held) until the plan's climb begins, so that the feet keep their grip while
# the start is held: at the exact model (scale 1.0) the hover thrust is the weight, and in 2 N from 45 or 225 deg
# the vehicle slid, pivoted on a foot and lay on its side (203 / 360 cm); idle: 6.3 cm. The mission's climb
# begins 5 ms after its start.
takeoff_idle: true
# From the climb's start until the lowest foot is 2 cm up, roll and pitch may use the rotors' whole torque
# authority (in flight half of it): on its feet, tilting into the wind pivots the body about its upwind feet
# against the weight the thrust does not carry yet. Hop in 2 N (bench/bench_ground_sweep.py): PController at
# scale 1.0 7.9 -> 3.1-4.4 cm over the whole flight, at 0.7 21.8 -> 3.9-4.9 cm; Controller at 0.7 23.1 -> 5.7 cm.
takeoff_torque_share: 1.0
# Landing on a foot, tilted (until level within level_tolerance): the flight's share. The estimate takes the
# foot's reaction torque for a disturbance, and at the whole authority the body levered itself up on the foot,
# in and out of contact: 2 N, 24 directions x scales 0.7, 1.0, 1.2, within the landing's two bounds (0.15 m/s,
# 5 cm) 25 of 72 instead of 62 (the Controller's below). The cost: in 2-2.5 N it slides 7-15 cm after touching
# (0.75: 45 of 72, resting within 4.1 cm, touching at up to 0.34 m/s; bench/README.md).
landing_torque_share: 0.5
# On its feet at take-off the estimate's vertical force grows with the height error towards the weight the
# model misses (Eq. (3.8) sees nothing there: the ground's reaction cancels it; PController._learn_weight): hop,
# model 30 % light, no wind: 3.15 -> 1.66 cm over the whole flight, 1 N: 3.28 -> 2.71 cm (1000: 2.34, 3.01 cm);
# pivoted on its upwind feet before lift-off it goes on learning from an error below the reference only
# (PController.LEARNS_ON_A_FOOT): 1 N 2.71 -> 2.16 cm, 1.5 N 3.54 -> 2.82 cm at that scale.
takeoff_kpi: 3000.0
landing_speed: 0.1
# Landed: level onto the other feet at 0.35 rad/s (the default 0.5: a vehicle tilted about a diagonal in 1 N
# pivots on its one foot 0.17 m out and touched at 0.149-0.160 m/s; 0.35: 0.113-0.139, bench_ground_sweep.py).
level_rate: 0.35
# Desired-attitude filter: both poles at 100 rad/s (k2 = 10 lagged the attitude rate fed forward: 4.9 cm).
k1: 100.0
k2: 100.0

hierarchical:
  # Eq. (3.1) with an integral action (this law has no estimator): s^3 + kpd s^2 + kp s + kpi = (s + 4.5)^3.
  # The integral is the only thing that learns the weight the model misses and the wind, and only once the
  # vehicle carries itself: with the earlier slow poles (kp 8, kpd 6, kpi 6: -4.8, -0.6 +- 1.0j) the take-off
  # lagged 17 cm; stiffer gains saturated the attitude loop at the planner's acceleration steps until the
  # plans were jerk-limited. Mission (in-process): 2.55 cm over the whole flight (17.1), 0.47 cm after the
  # take-off (1.40). A triple pole at -5 holds the mission (2.04 cm) but not a 2 N wind step in hover (the
  # bounded roll torque: a limit cycle of 70 cm); at -4.5 that step costs 5.0 cm, 3 N 14.5 cm.
  # Anti-windup: kpi * integral_limit = 9.1 m/s^2, above the 3 N wind and the -30 % model error together,
  # and no integration while the demand is beyond the tilt bound (Controller.compute).
  # Eq. (3.5): 20 rad/s, damping 1.25 (kod 40, damping 1, let a model 20 % heavier than the vehicle, i.e. an
  # inner loop 20 % stiffer than designed, ring against the rotors' lag in 2 N of wind: the hop diverged, 113 cm;
  # kod 50: 9.5 cm, the mission 2.59 cm instead of 2.55).
  kp: 60.75
  kpd: 13.5
  kpi: 91.125
  integral_limit: 0.1
  # On its feet at take-off the vertical integral learns the missing weight at this gain (the ground holds
  # the vehicle still): model 30 % light, no wind: 4.97 -> 1.14 cm over the hop (10000: 2.6, overshoot).
  takeoff_kpi: 3000.0
  # Landing on a foot, tilted, the whole authority: the vehicle holds its tilt while the foot it touched with
  # takes the weight (at the flight's share it could hold no tilt below 0.15-0.17 rad on one foot in 2 N, fell
  # onto the others and slid 3-5 cm). 2 N, 24 directions x scales 0.7, 1.0, 1.2: 59 of 72 within the landing's
  # two bounds instead of 42.
  landing_torque_share: 1.0
  # Motors idle on the ground until the plan's climb begins: the law's hover thrust (70-90 % of the weight
  # with the model's error) would leave the feet too little grip in wind (2 N, model 30 % light: it slid
  # 57 cm while the start was held; idle: 23 cm).
  takeoff_idle: true
  # A large error asks at most this horizontal speed (the cascaded reading of Eq. (3.1)'s PD): the demand
  # then stays within what the bounded torque turns the attitude by, where it swung between the tilt bounds
  # (a limit cycle of 57 cm after a slide on the ground, model 30 % light, 2 N). The mission never asks it
  # (4.5 rad/s x 1 cm).
  max_approach_speed: 0.5
  ko: 400.0
  kod: 50.0
