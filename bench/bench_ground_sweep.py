"""Benchmark: the ground phases (take-off, touchdown, resting) over winds and model errors, both controllers.

Each case flies, in-process (PyBullet core, quad_control.control.closed_loop.fly, the controller nodes'
tick), from the arena's ground: 1 m up, 1 m north, down to 5 cm, and the landing phase; then 1 s with the
motors off. It is evaluated as a mission is (quad_control.evaluation.mission.evaluate): max position error
over the whole flight and after the take-off, yaw error, touchdown speed (the body's as it comes within 3 mm
of its resting height, after a tilted vehicle touched with one foot and levelled onto the others), bounce, and
the resting position's horizontal distance to the last waypoint. The issue's bounds are marked: `ok` all three
(3 cm whole flight, 0.15 m/s, 5 cm), `landing ok` the landing's two (0.15 m/s, 5 cm); `feet` whether the
airframe's shapes let it meet that wind from that side on its feet (quad_control.ground: below the tilt at which
a rotor disc reaches lower than the feet, bench/bench_ground_geometry.py), with the counts among those cases.

Usage (inside `source script/env.sh`):
    python3 bench/bench_ground_sweep.py [--winds 0 1.5 3] [--directions 8] [--scales 0.7 0.8 0.9 1.0 1.1 1.2]
                                        [--controllers passivity hierarchical] [--jobs 1]
The whole sweep (winds 0, 1, 2, 3 N x 8 directions x 6 scales x 2 controllers, 300 flights) takes about
3 s of CPU per flight (9 s of wall time under `nice` on the shared machine). A landing on one foot in 2 N is
sensitive to the state it arrives in (a 1 % change of the take-off moved 3 of 48 cases): judge a change to
it over ``--directions 24`` (the 8 directions are the arms and the diagonals, a poor sample; bench/README.md).
"""
import argparse
import math
import multiprocessing
import os

import numpy as np

from quad_control import ground
from quad_control.control.closed_loop import fly_hop
from quad_control.control.config import controller_model, mission_config
from quad_control.control.flight import Phase
from quad_control.control.hierarchical import Controller
from quad_control.control.passivity import PController
from quad_control.evaluation.mission import FlightLog, evaluate
from quad_control.sim.simulator import QuadSimulator
from quad_control.vehicle import load_vehicle

LAWS = {'passivity': PController, 'hierarchical': Controller}
BOUNDS = {'max_position_error': 0.03, 'touchdown_speed': 0.15, 'landing_error_horizontal': 0.05}
SPAWN_YAW = math.pi / 2


def fly_case(kind, wind_n, direction, scale, truth=None):
    """Fly one case; returns the MissionEvaluation. ``direction`` [rad] of the wind force in world ENU."""
    truth = truth or load_vehicle()
    wind = (wind_n * math.cos(direction), wind_n * math.sin(direction), 0.0)
    cfg = mission_config(kind, model_scale=scale)
    ctrl = LAWS[kind](cfg, controller_model(cfg, vehicle=truth))
    sim = QuadSimulator(truth, world='arena', spawn_enu=(0.0, -9.0, 0.0), wind_enu=wind, spawn_yaw=SPAWN_YAW)
    try:
        log, poses, _ = fly_hop(sim, ctrl, cfg)
        off = np.flatnonzero(log.mask(Phase.MOTORS_OFF))
        motors_off_t = float(log.time[off[0]]) if off.size else float('nan')
        times, positions, yaws = list(log.time), list(log.position), list(log.yaw)
        for _ in range(1000):  # at rest with the motors off: where it ends
            sim.step(0.0, (0.0, 0.0, 0.0))
            state = sim.state()
            times.append(sim.time)
            positions.append(state.position)
            yaws.append(state.euler[2])
    finally:
        sim.close()
    tracked = ~np.isnan(log.desired_position[:, 0])
    flight = FlightLog(odom_t=np.array(times), odom_position=np.array(positions), odom_yaw=np.array(yaws),
                       desired_t=log.time[tracked], desired_position=log.desired_position[tracked],
                       desired_yaw=log.desired_yaw[tracked], waypoints=np.array(poses),
                       collision_t=np.zeros(0), motors_off_t=motors_off_t)
    return evaluate(flight)


def _quiet_worker():
    """PyBullet prints from C to file descriptor 1 (its build time, importer warnings): in a worker that went
    into the middle of the parent's rows (one row in 150 was lost to it); the worker's goes to standard error."""
    os.dup2(2, 1)


def on_feet(vehicle, wind_n, direction):
    """The wind ``wind_n`` [N] towards world ENU ``direction`` [rad] tilts the vehicle (heading SPAWN_YAW) within
    the tilt at which its feet stay its lowest point: the upwind side goes down, at body FRD angle -(direction
    + pi - yaw)."""
    return wind_n <= ground.wind_limit(vehicle, -(direction + math.pi - SPAWN_YAW))


def _row(args):
    kind, wind_n, direction, scale = args
    return args, fly_case(kind, wind_n, direction, scale)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--winds', type=float, nargs='+', default=[0.0, 1.0, 2.0, 3.0], help='[N]')
    parser.add_argument('--directions', type=int, default=8, help='wind directions, evenly spaced')
    parser.add_argument('--scales', type=float, nargs='+', default=[0.7, 0.8, 0.9, 1.0, 1.1, 1.2])
    parser.add_argument('--controllers', nargs='+', default=list(LAWS), choices=list(LAWS))
    parser.add_argument('--jobs', type=int, default=1)
    args = parser.parse_args()
    cases = [(kind, w, 2 * math.pi * k / args.directions, s) for kind in args.controllers for s in args.scales
             for w in args.winds for k in range(args.directions if w > 0 else 1)]
    print(f'{"law":12s} {"scale":>5s} {"wind N":>6s} {"dir deg":>7s} {"whole cm":>8s} {"after cm":>8s} '
          f'{"yaw rad":>7s} {"td m/s":>6s} {"bounce mm":>9s} {"rest cm":>7s}  ok  landing ok  feet')
    failures = landing_failures = 0
    vehicle = load_vehicle()
    footed = footed_ok = footed_landed = 0
    with multiprocessing.Pool(args.jobs, initializer=_quiet_worker) as pool:
        for (kind, w, d, s), r in pool.imap(_row, cases):
            ok = (r.max_position_error <= BOUNDS['max_position_error']
                  and r.touchdown_speed <= BOUNDS['touchdown_speed']
                  and r.landing_error_horizontal <= BOUNDS['landing_error_horizontal'])
            landed = (r.touchdown_speed <= BOUNDS['touchdown_speed']
                      and r.landing_error_horizontal <= BOUNDS['landing_error_horizontal'])
            failures += not ok
            landing_failures += not landed
            feet = on_feet(vehicle, w, d)
            footed += feet
            footed_ok += feet and ok
            footed_landed += feet and landed
            print(f'{kind:12s} {s:5.2f} {w:6.1f} {math.degrees(d):7.0f} {100 * r.max_position_error:8.2f} '
                  f'{100 * r.max_position_error_tracking:8.2f} {r.max_yaw_error:7.4f} {r.touchdown_speed:6.3f} '
                  f'{1000 * r.bounce:9.2f} {100 * r.landing_error_horizontal:7.2f}  {"yes" if ok else "NO ":3s} '
                  f'{"yes" if landed else "NO ":10s} {"yes" if feet else "no"}',
                  flush=True)
    print(f'{len(cases) - failures} of {len(cases)} cases within 3 cm (whole flight), 0.15 m/s at touchdown '
          f'and 5 cm of the last waypoint at rest; {len(cases) - landing_failures} of {len(cases)} within the '
          f'landing\'s two (0.15 m/s, 5 cm)')
    print(f'{footed} of {len(cases)} cases meet their wind on their feet (the others tilt past the airframe\'s '
          f'limit for that side); of those, {footed_ok} within all three bounds and {footed_landed} within the '
          f'landing\'s two')


if __name__ == '__main__':
    main()
