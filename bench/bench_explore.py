#!/usr/bin/env python3
"""Benchmark of the exploration pieces: prints LIDAR cast time, map update time, replan latency, mission RTF.

1. LIDAR: 16 beams at 10 Hz, explore.launch's 0.8 deg step (72 rays per step; 0.4 deg: 144) on the arena
   (QuadSimulator core, sensor 1 m up along the report's route): wall time per physics step of the cast
   sector against the step itself, and per whole scan.
2. Map update: one scan integrated into the OctoMap (OnlineMap.insert, the OctoMapper's defaults) and the 2D
   projection, averaged over scans taken along the report's route.
3. Replan latency: APPlanner2D.plan on the map built along that route, from mid-route to the goal.
4. Mission: the real-time factor and the replans of explore.launch runs, read from their output folders
   (``--missions DIR ...``: each holds the monitor's evaluation.json and roslaunch.log).

Usage (inside the environment: ``source script/env.sh``):
    python3 bench/bench_explore.py [--scans 20] [--horizontal-step 0.8] [--decimation 2]
                                   [--missions /tmp/explore-arena ...]
"""
import argparse
import json
import os
import re
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from quad_control.mapping.online import MapperConfig, OnlineMap  # noqa: E402
from quad_control.planning.config import PlannerConfig  # noqa: E402
from quad_control.planning.planner import APPlanner2D  # noqa: E402
from quad_control.sim.lidar import LidarSpec, SlicedLidar, cast_revolution, pybullet_caster  # noqa: E402
from quad_control.sim.simulator import QuadSimulator  # noqa: E402
from quad_control.vehicle import GRAVITY, load_vehicle  # noqa: E402


def route(n):
    """n sensor positions (ENU) along the report's route at 1 m: (0, -9) -> (-0.8, -5) -> (0, 6)."""
    t = np.linspace(0, 1, n)
    x = np.interp(t, [0, 0.4, 1], [0.0, -0.9, 0.0])
    y = np.interp(t, [0, 0.4, 1], [-9.0, -5.0, 6.0])
    return np.stack([x, y, np.full(n, 1.0)], axis=1)


def bench_lidar(scans, step):
    vehicle = load_vehicle()
    spec = LidarSpec(horizontal_step=step)
    with QuadSimulator(vehicle, world='arena', spawn_enu=(0.0, -9.0, 1.0)) as sim:
        lidar = SlicedLidar(spec, 100, pybullet_caster(sim._client), rng=np.random.default_rng(0),
                            offset=(0.0, 0.0, 0.05))
        hover = vehicle.mass * GRAVITY
        steps = 100 * scans
        start = time.perf_counter()
        for _ in range(steps):
            sim.step(hover, (0.0, 0.0, 0.0))
            sim.reset(spawn_enu=(0.0, -9.0, 1.0))
        step_cost = (time.perf_counter() - start) / steps
        clouds = []
        per_step = []
        for position in route(scans):
            rotation = np.eye(3)
            for _ in range(100):
                t0 = time.perf_counter()
                scan = lidar.step(position, rotation)
                per_step.append(time.perf_counter() - t0)
            clouds.append((scan.points + scan.position, scan.position))
        # As the Simulator casts it (quad_control/sim/lidar_worker.py): a revolution at once, from its poses.
        cast, batched = pybullet_caster(sim._client), []
        for position in route(scans):
            t0 = time.perf_counter()
            cast_revolution(spec, 100, cast, np.tile(position, (100, 1)), np.tile(np.eye(3), (100, 1, 1)),
                            np.random.default_rng(0), (0.0, 0.0, 0.05))
            batched.append(time.perf_counter() - t0)
    per_step = np.array(per_step)
    print(f'== LIDAR ({spec.beams} x {spec.columns} rays at {spec.rate:g} Hz, {lidar.max_rays_per_step} rays per '
          f'step), arena, {scans} scans')
    print(f'  a revolution cast at once (the LIDAR process of the Simulator): {1e3 * np.median(batched):.1f} ms '
          f'median, {1e3 * max(batched):.1f} ms max')
    print(f'  cast per step: {1e3 * per_step.mean():.3f} ms mean, {1e3 * np.percentile(per_step, 99):.3f} ms '
          f'99th percentile, {1e3 * per_step.max():.3f} ms max')
    returns = np.mean([len(c[0]) for c in clouds])
    print(f'  per scan: {1e3 * per_step.sum() / scans:.1f} ms; {returns:.0f} returns per scan')
    print(f'  the physics step itself (with a reset): {1e3 * step_cost:.3f} ms')
    return clouds


def bench_mapping(clouds, decimation, band):
    config = MapperConfig(decimation=decimation, min_z=band[0], max_z=band[1])
    online = OnlineMap(config)
    inserts, projections = [], []
    for points, origin in clouds:
        t0 = time.perf_counter()
        online.insert(points, origin)
        inserts.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        occupancy = online.project()
        projections.append(time.perf_counter() - t0)
    print(f'== map update (decimation {config.decimation}, rays up to {config.max_range:g} m, '
          f'{config.resolution:g} m voxels, band [{config.min_z:g}, {config.max_z:g}] m)')
    print(f'  insert per scan: {1e3 * np.median(inserts):.0f} ms median, {1e3 * max(inserts):.0f} ms max')
    print(f'  2D projection: {1e3 * np.median(projections):.0f} ms median, {1e3 * max(projections):.0f} ms max '
          f'({online.tree.getNumLeafNodes()} leaves at the end)')
    print(f'  final map: {int((occupancy.data == 100).sum())} occupied, {int((occupancy.data == 0).sum())} free, '
          f'{int((occupancy.data == -1).sum())} unknown cells')
    return occupancy


def bench_replan(occupancy):
    import yaml
    with open(os.path.join(ROOT, 'config', 'planner.yaml')) as stream:
        params = yaml.safe_load(stream)
    params['unknownIsOccupied'] = False
    planner = APPlanner2D(PlannerConfig.from_dict(params), vehicle_radius=load_vehicle().radius)
    waypoints = np.array([[-3.0, -0.5, -1.0, 0.0], [6.0, 0.0, -1.0, 0.0], [6.0, 0.0, -0.05, 0.0]])
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        result = planner.plan(waypoints, np.ones(2), occupancy)
        times.append(time.perf_counter() - t0)
    print(f'== replan (APPlanner2D.plan on the explored map, NED (-3, -0.5) -> goal): {result.status.value}; '
          f'{1e3 * times[0]:.0f} ms first (map analysis), {1e3 * min(times[1:]):.0f} ms again')


def report_missions(folders):
    print('== missions')
    for folder in folders:
        try:
            with open(os.path.join(folder, 'evaluation.json')) as stream:
                evaluation = json.load(stream)
        except (OSError, ValueError) as err:
            print(f'  {folder}: no evaluation ({err})')
            continue
        log = ''
        log_path = os.path.join(folder, 'roslaunch.log')
        if os.path.exists(log_path):
            with open(log_path, errors='replace') as stream:
                log = stream.read()
        replans = len(re.findall(r'Explorer: replan \d+', log))
        scan = re.findall(r'LIDAR: .*', log)
        print(f'  {folder}: completed {evaluation.get("completed")}, collisions {evaluation.get("collisions")}, '
              f'{evaluation.get("sim_duration", float("nan")):.1f} s simulated, real-time factor '
              f'{evaluation.get("real_time_factor", float("nan")):.2f}, {replans} replans')
        for line in scan:
            print(f'    {line.strip()}')


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--scans', type=int, default=20)
    parser.add_argument('--missions', nargs='*', default=[])
    parser.add_argument('--horizontal-step', type=float, default=0.8, help='LIDAR azimuth step [deg] (0.8: '
                        'explore.launch; 0.4: the unit\'s default)')
    parser.add_argument('--decimation', type=int, default=2, help='mapper decimation (2: explore.launch)')
    parser.add_argument('--band', type=float, nargs=2, default=(0.5, 1.5), help='projected band [m] (explore.launch '
                        'at 1 m: 0.5 1.5; build_map: 0.1 4.9)')
    args = parser.parse_args()
    clouds = bench_lidar(args.scans, args.horizontal_step)
    occupancy = bench_mapping(clouds, args.decimation, args.band)
    bench_replan(occupancy)
    if args.missions:
        report_missions(args.missions)


if __name__ == '__main__':
    main()
