"""Benchmark: real-time factor of the whole mission graph (simulator, planner, controller, manager, monitor)
with bag recording on, run as fast as possible. Prints simulated and wall durations and the RTF.

Usage (inside `source script/env.sh`): python3 bench/bench_mission.py [--controller PController] [--runs 1]
"""
import argparse
import tempfile

from quad_control.evaluation.runner import fly_mission


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--controller', default='PController')
    parser.add_argument('--runs', type=int, default=1)
    args = parser.parse_args()
    for run in range(args.runs):
        with tempfile.TemporaryDirectory() as folder:
            result, _, wall = fly_mission(folder, f'controller:={args.controller}')
        print(f'run {run + 1}: completed={result["completed"]} simulated {result["sim_duration"]:.1f} s, '
              f'flight wall {result["wall_duration"]:.1f} s -> real-time factor {result["real_time_factor"]:.2f} '
              f'(whole launch incl. start-up and shutdown: {wall:.1f} s wall)')


if __name__ == '__main__':
    main()
