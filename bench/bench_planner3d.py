"""Benchmark of APPlanner3D: octomap load + distance fields (the first plan) and re-plan latency, per world.

For worlds/obstacles3d (config/mission3d.yaml) and the arena (config/mission.yaml), with config/planner3d.yaml,
it prints the wall and CPU (process) time of each phase of the first plan (reading the .bt into voxels,
labelling the 3D obstacles, the per-obstacle distance fields, planning), and the median, least and largest of
the re-plans (same map: the fields are reused; each re-plan starts with an empty per-cell cache, as the node's
first request does). Targets (issue 14): first plan <= 1 s, re-plan <= 150 ms at 0.1 m on one core. It also
prints APPlanner2D's duration on the projected map for comparison.

Usage (inside `source script/env.sh`): python3 bench/bench_planner3d.py [--replans 5] [--worlds obstacles3d arena]
"""
import argparse
import os
import statistics
import sys
import time

import yaml

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..'))
sys.path.insert(0, ROOT)

from quad_control.mapping.occupancy import load_map  # noqa: E402
from quad_control.planning.config import PlannerConfig  # noqa: E402
from quad_control.planning.mission import waypoints_from_params  # noqa: E402
from quad_control.planning.planner import APPlanner2D  # noqa: E402
from quad_control.planning3d.config import Planner3DConfig  # noqa: E402
from quad_control.planning3d.lookup import FieldLookup3D  # noqa: E402
from quad_control.planning3d.octree import read_voxels  # noqa: E402
from quad_control.planning3d.planner import APPlanner3D  # noqa: E402

MISSIONS = {'obstacles3d': 'mission3d', 'arena': 'mission'}


def timed(fn, *args):
    wall, cpu = time.perf_counter(), time.process_time()
    value = fn(*args)
    return value, time.perf_counter() - wall, time.process_time() - cpu


def bench(world, replans):
    params = yaml.safe_load(open(os.path.join(ROOT, 'config', 'planner3d.yaml')))
    cfg = Planner3DConfig.from_dict({**params, 'world': world})
    with open(os.path.join(ROOT, 'config', MISSIONS[world] + '.yaml')) as stream:
        q, steady = waypoints_from_params(yaml.safe_load(stream))
    planner = APPlanner3D(cfg)
    voxels, read_w, read_c = timed(read_voxels, cfg.octomap_path)
    vmap, set_w, set_c = timed(planner.set_voxels, voxels)
    result, plan_w, plan_c = timed(planner.plan, q, steady)
    t = planner.timings
    print(f'{world}: {vmap.shape[0]} x {vmap.shape[1]} x {vmap.shape[2]} voxels of {vmap.resolution} m, '
          f'{len(vmap.obstacles)} obstacles, {int(vmap.occupied.sum())} occupied voxels')
    print(f'  first plan: read .bt {1e3 * read_w:.0f} ms, obstacles {1e3 * t.label:.0f} ms, distance fields '
          f'{1e3 * t.fields:.0f} ms, plan {1e3 * plan_w:.0f} ms; total {1e3 * (read_w + set_w + plan_w):.0f} ms '
          f'wall, {1e3 * (read_c + set_c + plan_c):.0f} ms CPU')
    print(f'  plan: {result.status.value}: {result.reason}')
    walls, cpus = [], []
    for _ in range(replans):
        planner.lookup3d = FieldLookup3D(planner.fields3d, cfg.kr, cfg.gamma)  # cold per-cell cache
        _, w, c = timed(planner.plan, q, steady)
        walls.append(w)
        cpus.append(c)
    print(f'  re-plan ({replans}): median {1e3 * statistics.median(walls):.0f} ms wall, '
          f'{1e3 * statistics.median(cpus):.0f} ms CPU (least {1e3 * min(cpus):.0f}, largest {1e3 * max(cpus):.0f} '
          'ms CPU)')
    # APPlanner2D at its default maxAcc (2.0): at config/planner.yaml's 0.4 it cannot plan obstacles3d's projected
    # map (its potentials pass 0.28 m from the projected box after an escape: COLLISION).
    flat = APPlanner2D(PlannerConfig.from_dict({**{k: v for k, v in params.items() if k in PlannerConfig.names()},
                                                'maxAcc': 2.0}))
    flat_result = flat.plan(q, steady, load_map(os.path.join(ROOT, 'worlds', 'maps', world + '.yaml')))
    if result.ok and flat_result.ok:
        d3, d2 = result.trajectory.duration, flat_result.trajectory.duration
        print(f'  duration: 3D {d3:.2f} s, APPlanner2D on the projected map {d2:.2f} s ({100 * (1 - d3 / d2):+.1f} % '
              'shorter in 3D)')
    elif not flat_result.ok:
        print(f'  APPlanner2D on the projected map: {flat_result.status.value}: {flat_result.reason}')


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--replans', type=int, default=5)
    parser.add_argument('--worlds', nargs='+', default=list(MISSIONS), choices=list(MISSIONS))
    args = parser.parse_args()
    print(f'load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores')
    for world in args.worlds:
        bench(world, args.replans)


if __name__ == '__main__':
    main()
