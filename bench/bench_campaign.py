#!/usr/bin/env python3
"""Benchmark of campaigns: flights per hour, in-process, on a Dask LocalCluster, for the report's mission.

    python3 bench/bench_campaign.py [--flights 4] [--workers 2] [--mission config/mission.yaml] [--serial]
    python3 bench/bench_campaign.py --cpu [--spec config/campaigns/smoke.yaml] [--repeat 3]

Flies ``--flights`` flights of the mission (PController, the mission's wind and model error, the arena) on a
LocalCluster of ``--workers`` processes through quad_control.campaign.runner (the campaign tool's path), and
prints flights per hour, the real-time factor per worker (simulated / worker wall time) and the projected
wall time of the 200-flight robustness campaign. ``--serial`` also flies one flight in this process first
(no Dask) and prints its phases: planning, flight, evaluation. Target: >= 10x real time per core.

``--cpu`` measures on CPU time instead of wall time (what a loaded, shared machine cannot falsify): the hop mission
(test/integration/hop.yaml, PController, 0.8 N of wind, model 10% over; best of ``--repeat``) and then every
flight of ``--spec`` flown in this process one after the other; prints control steps per CPU second and the
real-time factor per core (simulated time / CPU time) per flight and in total.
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


def cpu_figures(spec_path, repeat):
    """Steps per CPU second and real time per core of the hop mission and of each flight of ``spec_path``."""
    from quad_control.campaign.flight import fly_mission
    from quad_control.campaign.spec import load_spec
    hop = parse_spec({'flights': 1, 'seed': 0, 'mission': os.path.join(ROOT, 'test', 'integration', 'hop.yaml'),
                      'model_scale': 1.1, 'wind': {'speed': 0.8, 'direction_deg': 120.0}})
    with tempfile.TemporaryDirectory() as out:
        best = float('inf')
        for _ in range(repeat):
            start = time.process_time()
            flown = fly_mission(sample(hop, 0), out)
            best = min(best, time.process_time() - start)
        steps, sim = len(flown.log.time), float(flown.log.time[-1])
        print(f'hop mission: {steps} steps, {sim:.2f} s simulated in {best:.2f} s CPU (best of {repeat}): '
              f'{steps / best:.0f} steps/s, {sim / best:.2f}x real time per core')
        spec = load_spec(spec_path)
        total_steps = total_sim = total_cpu = 0.0
        for k in range(spec.flights):
            start = time.process_time()
            row = run_flight(sample(spec, k), out)
            cpu = time.process_time() - start
            steps = round(row['sim_duration'] / 1e-3) if row['sim_duration'] == row['sim_duration'] else 0
            total_steps, total_sim, total_cpu = total_steps + steps, total_sim + (steps * 1e-3), total_cpu + cpu
            print(f'  flight {k}: {row["controller"]:11s} {row["world"]:7s} {steps * 1e-3:5.1f} s simulated in '
                  f'{cpu:5.2f} s CPU: {steps / cpu:5.0f} steps/s, {steps * 1e-3 / cpu:5.2f}x per core, '
                  f'completed {row["completed"]}')
        print(f'{os.path.basename(spec_path)}: {spec.flights} flights, {total_sim:.0f} s simulated in '
              f'{total_cpu:.1f} s CPU (planning and evaluation included): {total_steps / total_cpu:.0f} steps/s, '
              f'{total_sim / total_cpu:.2f}x real time per core; load average {os.getloadavg()[0]:.1f}')


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--flights', type=int, default=4)
    parser.add_argument('--workers', type=int, default=2)
    parser.add_argument('--mission', default=os.path.join(ROOT, 'config', 'mission.yaml'))
    parser.add_argument('--serial', action='store_true')
    parser.add_argument('--cpu', action='store_true', help='CPU-time figures (no Dask): hop mission and --spec')
    parser.add_argument('--spec', default=os.path.join(ROOT, 'config', 'campaigns', 'smoke.yaml'))
    parser.add_argument('--repeat', type=int, default=3)
    args = parser.parse_args()
    if args.cpu:
        cpu_figures(args.spec, args.repeat)
        return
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
