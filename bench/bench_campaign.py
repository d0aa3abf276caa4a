#!/usr/bin/env python3
"""Benchmark of campaigns: flights per hour, in-process, on a Dask LocalCluster, for the report's mission.

    python3 bench/bench_campaign.py [--flights 4] [--workers 2] [--mission config/mission.yaml] [--serial]
    python3 bench/bench_campaign.py --cpu [--spec config/campaigns/smoke.yaml] [--repeat 3]
    python3 bench/bench_campaign.py --steps [--mission config/mission.yaml] [--profile FILE]

Flies ``--flights`` flights of the mission (PController, the mission's wind and model error, the arena) on a
LocalCluster of ``--workers`` processes through quad_control.campaign.runner (the campaign tool's path), and
prints flights per hour, the real-time factor per worker (simulated / worker wall time) and the projected
wall time of the 200-flight robustness campaign. ``--serial`` also flies one flight in this process first
(no Dask) and prints its phases: planning, flight, evaluation. Target: >= 10x real time per core.

``--cpu`` measures on CPU time instead of wall time (what a loaded, shared machine cannot falsify): the hop mission
(test/integration/hop.yaml, PController, 0.8 N of wind, model 10% over; best of ``--repeat``) and then every
flight of ``--spec`` flown in this process one after the other; prints control steps per CPU second and the
real-time factor per core (simulated time / CPU time) per flight and in total.

``--steps`` flies the report's mission once in this process (PController, 1 N of wind, model 10% under: the
figures of bench/README.md) and prints its CPU time and real time per core, then flies it again with each part
of a step timed on the thread's CPU clock: the control tick (its flight phases with the trajectory sampler, and
the law with the estimator and the LP2 filters), the odometry decode (the state the tick reads), the simulator's
step (PyBullet's stepSimulation apart), the contact query, and the rest (the collision monitor, the closed-loop
log, the loop itself), per step, with the timer's clock reads subtracted (not the wrappers' calls: an outer
figure holds about 0.5 us per nested call, so the split sums to more than the untimed flight's step).
``--profile FILE`` writes a cProfile of the untimed flight to FILE (``python3 -m pstats FILE``).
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


def report_params(mission):
    """The report's mission as the benchmarks fly it: PController, 1 N of wind, the model 10% under."""
    spec = parse_spec({'flights': 1, 'seed': 0, 'mission': os.path.abspath(mission), 'model_scale': 0.9,
                       'wind': {'speed': 1.0}, 'controller': 'PController'})
    return sample(spec, 0)


def _timer_cost(clock, n=100_000):
    """CPU time [ns] of one ``clock()`` call, to subtract per timed section."""
    start = clock()
    for _ in range(n):
        clock()
    return (clock() - start) / n


def step_figures(mission, profile):
    """CPU time of one in-process flight of the report's mission, then the per-step split of a second one."""
    from quad_control.campaign import flight as campaign_flight
    from quad_control.control import tick as control_tick
    from quad_control.sim import simulator as sim_module
    params = report_params(mission)
    with tempfile.TemporaryDirectory() as out:
        campaign_flight.preflight(params, out)  # the world's map built and cached before any timing
        if profile:
            import cProfile
            profiler = cProfile.Profile()
            start = time.process_time()
            profiler.enable()
            flown = campaign_flight.fly_mission(params, out)
            profiler.disable()
            cpu = time.process_time() - start
            profiler.dump_stats(profile)
        else:
            start = time.process_time()
            flown = campaign_flight.fly_mission(params, out)
            cpu = time.process_time() - start
        steps, sim = len(flown.log.time), float(flown.log.time[-1])
        e = flown.evaluation
        print(f'report mission: {steps} steps, {sim:.2f} s simulated in {cpu:.2f} s CPU (planning and evaluation '
              f'included{", under cProfile" if profile else ""}): {sim / cpu:.2f}x real time per core; completed '
              f'{e.completed}, max error {100 * e.max_position_error:.2f} cm, landing {100 * e.landing_error:.2f} cm')

        clock = time.thread_time_ns
        totals: dict[str, int] = {}
        counts: dict[str, int] = {}

        def timed(name, function):
            totals[name] = counts[name] = 0

            def wrapper(*args, **kwargs):
                begin = clock()
                try:
                    return function(*args, **kwargs)
                finally:
                    totals[name] += clock() - begin
                    counts[name] += 1
            return wrapper

        from quad_control.control.estimator import MomentumObserver
        from quad_control.control.flight import FlightManager
        from quad_control.control.hierarchical import Controller
        from quad_control.control.lp2filter import LP2Filter
        from quad_control.control.reference import TrajectorySampler
        # (label, class or module, attribute); a label's time includes the labels nested in it.
        parts = [('tick', control_tick.ControlTick, 'step'), ('phases', FlightManager, 'step'),
                 ('sampler', TrajectorySampler, 'sample'), ('law', Controller, 'compute'),
                 ('estimator', MomentumObserver, 'update_floats'), ('filters', LP2Filter, 'update_floats'),
                 ('decode', campaign_flight._Watched, 'state'), ('sim step', sim_module.QuadSimulator, 'step'),
                 ('stepSimulation', sim_module.pybullet, 'stepSimulation'),
                 ('contacts', sim_module.QuadSimulator, 'contacts')]
        saved = [(owner, name, getattr(owner, name)) for _, owner, name in parts]
        fly = campaign_flight.fly
        loop = {'ns': 0}

        def timed_fly(*args, **kwargs):
            begin = clock()
            try:
                return fly(*args, **kwargs)
            finally:
                loop['ns'] += clock() - begin

        try:
            for label, owner, name in parts:
                setattr(owner, name, timed(label, getattr(owner, name)))
            campaign_flight.fly = timed_fly
            cost = _timer_cost(clock)
            campaign_flight.fly_mission(params, out)
        finally:
            campaign_flight.fly = fly
            for owner, name, original in saved:
                setattr(owner, name, original)
    n = counts['tick']
    nested = {'tick': ('phases', 'law'), 'phases': ('sampler',), 'law': ('estimator', 'filters'),
              'sim step': ('stepSimulation',)}
    # Each timed call costs two clock reads; a label's own figure also holds its nested calls' reads.
    gross = {k: totals[k] - 2 * cost * counts[k] for k in totals}
    per = {k: (gross[k] - sum(2 * cost * counts[c] for c in nested.get(k, ()))) / n / 1e3 for k in totals}
    top = ('tick', 'decode', 'sim step', 'contacts')
    rest = (loop['ns'] - sum(totals[k] for k in top) - 2 * cost * sum(counts.values())) / n / 1e3
    split = {k: per[k] - (sum(per[c] for c in nested['sim step']) if k == 'sim step' else 0.0) for k in per}
    print(f'per step of the flight ({n} ticks, thread CPU time, the timer\'s {cost:.0f} ns per call subtracted): '
          f'tick {per["tick"]:.1f} us (flight phases {per["phases"]:.1f}, of which the trajectory sampler '
          f'{per["sampler"]:.1f}; the law {per["law"]:.1f}, of which the estimator {per["estimator"]:.1f} and the '
          f'LP2 filters {per["filters"]:.1f}), decode {per["decode"]:.1f} us, simulator step '
          f'{split["sim step"]:.1f} us + stepSimulation {per["stepSimulation"]:.1f} us, contacts '
          f'{per["contacts"]:.1f} us, the log and the loop {rest:.1f} us; {loop["ns"] / n / 1e3:.1f} us per step '
          f'timed; load average {os.getloadavg()[0]:.1f}')


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--flights', type=int, default=4)
    parser.add_argument('--workers', type=int, default=2)
    parser.add_argument('--mission', default=os.path.join(ROOT, 'config', 'mission.yaml'))
    parser.add_argument('--serial', action='store_true')
    parser.add_argument('--cpu', action='store_true', help='CPU-time figures (no Dask): hop mission and --spec')
    parser.add_argument('--spec', default=os.path.join(ROOT, 'config', 'campaigns', 'smoke.yaml'))
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--steps', action='store_true', help='CPU time and per-step split of the report mission')
    parser.add_argument('--profile', help='with --steps: write a cProfile of the flight to this file')
    args = parser.parse_args()
    if args.steps:
        step_figures(args.mission, args.profile)
        return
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
