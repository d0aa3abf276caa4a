#!/usr/bin/env python3
"""Benchmark of the world-building pipeline (issue 6) on a world (default: the arena).

Prints the wall time of each stage (world parsing, PyBullet ray casting, .bt writing, .bt reading, projection,
map writing, fixMap) against the issue's target (whole pipeline <= 10 s), the sizes involved, and the map's
agreement with the world's exact geometry in both directions (largest distance from an occupied cell to a
body, largest distance from a cell a body overlaps to an occupied cell).

With ``--launch`` it also times what a user runs: ``roslaunch quad_control buildOcto.launch``, ``buildMap.launch``
(each starting its own master on a free port) and ``fixMap.py``.

Usage (inside ``source script/env.sh``): ``python3 bench/bench_world_building.py [world] [--repeat N] [--launch]``.
Writes only to a temporary folder.
"""
import argparse
import os
import socket
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..'))
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.join(ROOT, 'test', 'unit'))

from test_world_building_helpers import map_errors, upright_shapes  # noqa: E402

from quad_control.mapping.fixmap import fix_map  # noqa: E402
from quad_control.mapping.occupancy import load_map  # noqa: E402
from quad_control.mapping.octomap_builder import OctomapBuildConfig, write_octree  # noqa: E402
from quad_control.mapping.projection import octree_leaves, project_leaves, read_octree, write_map  # noqa: E402
from quad_control.mapping.voxelize import voxelize_world  # noqa: E402
from quad_control.world import parse_sdf, resolve_world  # noqa: E402

TARGET_S = 10.0


def run_once(world, folder):
    """One pipeline run; returns ({stage: seconds}, facts)."""
    config = OctomapBuildConfig(world=world)
    times, clock = {}, time.perf_counter
    start = clock()
    models = parse_sdf(resolve_world(world))
    times['parse SDF'] = clock() - start
    start = clock()
    grid, n_rays = voxelize_world(models, config.box, config.leaf_size)
    times['ray casting (PyBullet)'] = clock() - start
    start = clock()
    octo = os.path.join(folder, 'w.bt')
    tree = write_octree(grid, octo)
    times['octree insert + write .bt'] = clock() - start
    start = clock()
    leaves = octree_leaves(read_octree(octo))
    times['read .bt + list leaves'] = clock() - start
    start = clock()
    occupancy = project_leaves(leaves, 0.1, 4.9)
    times['projection'] = clock() - start
    start = clock()
    path = write_map(occupancy, os.path.join(folder, 'w'))
    times['write map'] = clock() - start
    start = clock()
    fix_map(path)
    times['fixMap'] = clock() - start
    facts = dict(rays=n_rays, leaves_box=grid.occupied.size, leaves_occupied=int(grid.occupied.sum()),
                 tree_leaves=tree.getNumLeafNodes(), bt_bytes=os.path.getsize(octo), map_path=path)
    return times, facts


def time_launches(world, folder):
    """Wall times [s] of the user's commands: buildOcto.launch, buildMap.launch, fixMap.py (fresh masters)."""
    with socket.socket() as probe:
        probe.bind(('localhost', 0))
        port = probe.getsockname()[1]
    env = dict(os.environ, ROS_MASTER_URI=f'http://localhost:{port}')
    octo, basename = os.path.join(folder, 'launch.bt'), os.path.join(folder, 'launch')
    commands = {
        'roslaunch buildOcto.launch': ['roslaunch', 'quad_control', 'buildOcto.launch', f'world_name:={world}',
                                       f'octo_file:={octo}'],
        'roslaunch buildMap.launch': ['roslaunch', 'quad_control', 'buildMap.launch', f'world_name:={world}',
                                      f'octo_file:={octo}', f'map_file:={basename}'],
        'fixMap.py': [sys.executable, os.path.join(ROOT, 'script', 'fixMap.py'), f'{basename}.yaml'],
    }
    times = {}
    for name, command in commands.items():
        start = time.perf_counter()
        subprocess.run(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True,
                       timeout=120)
        times[name] = time.perf_counter() - start
    return times


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('world', nargs='?', default='arena')
    parser.add_argument('--repeat', type=int, default=3, help='runs; the figures are the medians')
    parser.add_argument('--launch', action='store_true', help='also time the launch files and fixMap.py')
    args = parser.parse_args()
    runs = []
    with tempfile.TemporaryDirectory() as folder:
        for _ in range(args.repeat):
            times, facts = run_once(args.world, folder)
            runs.append(times)
        occupancy = load_map(facts['map_path'])
        invented, missing = map_errors(occupancy, upright_shapes(resolve_world(args.world)))
        launches = time_launches(args.world, folder) if args.launch else {}
    print(f'world building benchmark: {args.world}, median of {args.repeat} runs')
    for stage in runs[0]:
        print(f'  {stage:28s} {np.median([r[stage] for r in runs]):7.3f} s')
    total = np.median([sum(r.values()) for r in runs])
    print(f'  {"whole pipeline":28s} {total:7.3f} s   (target <= {TARGET_S:.0f} s: '
          f'{"met" if total <= TARGET_S else "MISSED"})')
    print(f'  rays cast {facts["rays"]}, box leaves {facts["leaves_box"]}, occupied {facts["leaves_occupied"]}, '
          f'tree leaves after pruning {facts["tree_leaves"]}, .bt {facts["bt_bytes"]} bytes')
    print(f'  map {occupancy.width} x {occupancy.height} cells of {occupancy.resolution} m, origin '
          f'{occupancy.origin}, {int(occupancy.occupied().sum())} occupied')
    print(f'  largest distance occupied cell -> body:         {invented:.4f} m (limit 0.1)')
    print(f'  largest distance covered cell -> occupied cell: {missing:.4f} m (limit 0.1)')
    if launches:
        print('  as a user runs it (one run, each roslaunch starting its own master):')
        for name, seconds in launches.items():
            print(f'    {name:28s} {seconds:7.3f} s')
        print(f'    {"total":28s} {sum(launches.values()):7.3f} s')


if __name__ == '__main__':
    main()
