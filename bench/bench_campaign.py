#!/usr/bin/env python3
"""Benchmark of campaigns: flights per hour, in-process, on a Dask LocalCluster, for the report's mission.

    python3 bench/bench_campaign.py [--flights 4] [--workers 2] [--mission config/mission.yaml] [--serial]

Flies ``--flights`` flights of the mission (PController, the mission's wind and model error, the arena) on a
LocalCluster of ``--workers`` processes through quad_control.campaign.runner (the campaign tool's path), and
prints flights per hour, the real-time factor per worker (simulated / worker wall time) and the projected
wall time of the 200-flight robustness campaign. ``--serial`` also flies one flight in this process first
(no Dask) and prints its phases: planning, flight, evaluation. Target: >= 10x real time per core.
"""
import argparse
import os
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.realpath(__file__)), '..'))
sys.path.insert(0, ROOT)

from quad_control.campaign.flight import run_flight  # noqa: E402
from quad_control.campaign.runner import run_campaign  # noqa: E402
from quad_control.campaign.spec import parse_spec, sample  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--flights', type=int, default=4)
    parser.add_argument('--workers', type=int, default=2)
    parser.add_argument('--mission', default=os.path.join(ROOT, 'config', 'mission.yaml'))
    parser.add_argument('--serial', action='store_true')
    args = parser.parse_args()
    spec = parse_spec({'flights': args.flights, 'seed': 0, 'mission': os.path.abspath(args.mission),
                       'model_scale': 0.9, 'wind': {'speed': 1.0}, 'controller': 'PController'})
    with tempfile.TemporaryDirectory() as out:
        if args.serial:
            start = time.monotonic()
            row = run_flight(sample(spec, 0), out)
            wall = time.monotonic() - start
            print(f'serial: one flight {row["sim_duration"]:.1f} s simulated in {wall:.1f} s wall '
                  f'({row["sim_duration"] / wall:.2f}x real time; the closed loop alone '
                  f'{row["real_time_factor"]:.2f}x), completed {row["completed"]}')
        start = time.monotonic()
        rows = run_campaign(spec, os.path.join(out, 'cluster'), workers=args.workers)
        wall = time.monotonic() - start
    sim = sum(r['sim_duration'] for r in rows)
    worker = sum(r['wall_s'] for r in rows)
    per_hour = 3600.0 * len(rows) / wall
    print(f'cluster: {len(rows)} flights on {args.workers} workers in {wall:.0f} s (cluster start included): '
          f'{per_hour:.1f} flights/h; {sim / worker:.2f}x real time per worker ({sim:.0f} s simulated in '
          f'{worker:.0f} s of worker time); 200 flights would take {200 / per_hour * 60:.0f} min; '
          f'load average {os.getloadavg()[0]:.1f}')


if __name__ == '__main__':
    main()
