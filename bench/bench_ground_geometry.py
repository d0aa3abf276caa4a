#!/usr/bin/env python3
"""Benchmark: the winds the airframe can take off and land in on its feet, from its URDF's shapes.

Hovering in a wind F the vehicle tilts into it by atan(F / m g); past the tilt at which a rotor disc reaches
lower than every foot, a take-off pivoted on its upwind feet, or a touchdown, meets the floor with a rotor first
(quad_control.ground). For each wind direction relative to the body (0 deg: along an arm of the "+" layout) it
prints that tilt, the wind it balances, and what PyBullet's own shapes put lowest just below and just above it
(quad_control.sim.probe); then, for each of ``--winds``, how much longer the legs would have to be for the
weakest direction.

Usage (inside `source script/env.sh`):
    python3 bench/bench_ground_geometry.py [--vehicle config/hummingbird.yaml] [--step 5] [--winds 1 2 3]
"""
import argparse
import dataclasses
import math
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from quad_control import ground  # noqa: E402
from quad_control.sim.probe import lowest_point  # noqa: E402
from quad_control.vehicle import DEFAULT_CONFIG, VehicleModelError, load_vehicle  # noqa: E402


def part(model, tilt, direction):
    """'foot' or 'rotor': the part PyBullet puts lowest at ``tilt`` towards ``direction``."""
    point = lowest_point(model, tilt, direction)
    return 'foot' if np.min(np.linalg.norm(model.feet[:, :2] - point[:2], axis=1)) < 1.1 * max(model.foot_radii) \
        else 'rotor'


def extension_for(model, wind, direction):
    """How much longer [m] the legs must be for a foot to stay lowest at ``wind``'s hover tilt (bisection)."""
    tilt = ground.hover_tilt(model, wind)
    low, high = 0.0, 0.5
    for _ in range(40):
        mid = 0.5 * (low + high)
        longer = dataclasses.replace(model, feet=model.feet + [0.0, 0.0, mid])
        low, high = (low, mid) if ground.tilt_limit(longer, direction) >= tilt else (mid, high)
    return high


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--vehicle', default=DEFAULT_CONFIG, help='vehicle YAML naming the URDF')
    parser.add_argument('--step', type=float, default=5.0, help='direction step [deg]')
    parser.add_argument('--winds', type=float, nargs='+', default=[1.0, 2.0, 3.0], help='[N]')
    args = parser.parse_args()
    if not 0.0 < args.step <= 90.0:
        parser.error(f'--step must be in (0, 90] deg, got {args.step}')
    if not all(math.isfinite(w) and w >= 0.0 for w in args.winds):
        parser.error(f'--winds must be finite and >= 0 N, got {args.winds}')
    try:
        model = load_vehicle(args.vehicle)
        ground.tilt_limit(model, 0.0)  # refuses an airframe without feet, or with rotors as low
    except VehicleModelError as err:
        parser.error(str(err))
    # A "+" layout with its feet on the diagonals repeats every 90 deg and mirrors at 45: 0-45 says it all.
    symmetric = all(np.allclose(sorted(map(tuple, np.round(points @ rot, 6))), sorted(map(tuple, np.round(points, 6))))
                    for points in (model.feet[:, :2], model.rotor_positions[:, :2])
                    for rot in (np.array([[0.0, -1.0], [1.0, 0.0]]), np.array([[0.0, 1.0], [1.0, 0.0]])))
    end = 45.0 if symmetric else 360.0 - args.step
    directions = np.radians(np.arange(0.0, end + 1e-9, args.step))
    tilts, winds = ground.limits(model, directions)
    print(f'{model.urdf_path}: mass {model.mass:.3f} kg, {len(model.feet)} feet, {len(model.rotor_radii)} rotor discs'
          + (' (the layout repeats every 90 deg and mirrors at 45)' if symmetric else ''))
    print(f'{"wind from [deg off body x]":>26} {"tilt limit [rad]":>16} {"wind limit [N]":>14} '
          f'{"PyBullet at -0.02 / +0.02 rad":>30}')
    for direction, tilt, wind in zip(directions, tilts, winds, strict=True):
        below, above = part(model, max(0.0, tilt - 0.02), direction), part(model, tilt + 0.02, direction)
        print(f'{math.degrees(direction):>26.0f} {tilt:>16.4f} {wind:>14.2f} {below + " / " + above:>30}')
    weakest = float(directions[int(np.argmin(winds))])
    print(f'weakest side {math.degrees(weakest):.0f} deg: {winds.min():.2f} N; strongest {winds.max():.2f} N')
    for wind in args.winds:
        tilt = ground.hover_tilt(model, wind)
        held = int(np.sum(winds >= wind))
        extension = extension_for(model, wind, weakest) if winds.min() < wind else 0.0
        print(f'{wind:.2f} N: hover tilt {tilt:.3f} rad; on its feet from {held} of the {len(directions)} directions '
              f'above; from every side with legs {100 * extension:.1f} cm longer')


if __name__ == '__main__':
    main()
