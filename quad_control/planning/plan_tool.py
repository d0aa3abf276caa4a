"""``plan_mission``: plan the mission from the config files, without ROS, and print its summary.

    plan_mission [--map worlds/maps/arena.yaml] [--planner config/planner.yaml] [--mission config/mission.yaml]
                 [--repeat 5]

Exit status 0 when the plan reaches every waypoint, 1 when it fails, 2 on bad input files.
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

import yaml

from quad_control import PACKAGE_DIR
from quad_control.mapping.occupancy import MapFormatError, load_map
from quad_control.planning.config import ConfigError, PlannerConfig
from quad_control.planning.mission import MissionError, load_mission
from quad_control.planning.planner import APPlanner2D
from quad_control.planning.summary import format_summary, plan_summary
from quad_control.vehicle import VehicleModelError


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog='plan_mission', description=__doc__.split('\n')[0])
    parser.add_argument('--map', default=os.path.join(PACKAGE_DIR, 'worlds/maps/arena.yaml'))
    parser.add_argument('--planner', default=os.path.join(PACKAGE_DIR, 'config/planner.yaml'))
    parser.add_argument('--mission', default=os.path.join(PACKAGE_DIR, 'config/mission.yaml'))
    parser.add_argument('--repeat', type=int, default=5, help='plans to time (the first includes the map)')
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    """Plan, print the summary; returns the exit status."""
    args = parse_args(argv)
    try:
        occupancy = load_map(args.map)
        with open(args.planner) as stream:
            config = PlannerConfig.from_dict(yaml.safe_load(stream) or {})
        waypoints, steady = load_mission(args.mission)
        planner = APPlanner2D(config)
    except (MapFormatError, ConfigError, MissionError, VehicleModelError, OSError, yaml.YAMLError,
            TypeError) as err:
        print(f'plan_mission: {err}', file=sys.stderr)
        return 2
    times = []
    for _ in range(max(args.repeat, 1)):
        start = time.perf_counter()
        result = planner.plan(waypoints, steady, occupancy)
        times.append(time.perf_counter() - start)
    print(f'plan: {result.status.value}: {result.reason}')
    if not result.ok:
        return 1
    summary = plan_summary(result.trajectory, occupancy, waypoints, result.escapes)
    for line in format_summary(summary):
        print(line)
    for esc in result.escapes:
        print(f'escape in segment {esc.segment}: from NED ({esc.start[0]:.2f}, {esc.start[1]:.2f}) '
              f'to ({esc.end[0]:.2f}, {esc.end[1]:.2f})')
    print(f'planning time: first {1e3 * times[0]:.1f} ms (with map analysis), '
          f'median {1e3 * statistics.median(times[1:] or times):.1f} ms over {len(times[1:]) or 1} re-plan(s)')
    return 0
