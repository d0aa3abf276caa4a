"""The command-line tools over a recorded mission bag: ``evaluate_mission`` (figures, completed and reasons)
and ``plot_mission`` (the report's figures 2.1, 3.3-3.5). Neither needs a ROS master."""
from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

from quad_control.evaluation.mission import evaluate
from quad_control.ros.bag_log import read_bag


def _read(prog: str, path: str):
    try:
        log, extras = read_bag(path)
        return log, extras, evaluate(log)
    except Exception as err:  # noqa: BLE001 - any unreadable bag ends in one clear message
        print(f'{prog}: cannot evaluate {path}: {err}', file=sys.stderr)
        return None


def evaluate_main(argv: list[str] | None = None) -> int:
    """``evaluate_mission BAG [--json OUT.json]``: prints the evaluation; exit 0 when the mission is completed,
    2 when it is not (the reasons are printed), 1 when the bag cannot be evaluated."""
    parser = argparse.ArgumentParser(prog='evaluate_mission', description='Evaluate a recorded mission bag: '
                                     'tracking errors, landing at rest, collisions, faults, durations.')
    parser.add_argument('bag')
    parser.add_argument('--json', help='also write the figures to this JSON file')
    args = parser.parse_args(argv)
    read = _read('evaluate_mission', args.bag)
    if read is None:
        return 1
    result = read[2]
    print(result.table())
    if args.json:
        with open(args.json, 'w') as stream:
            json.dump(result.as_dict(), stream, indent=2)
    return 0 if result.completed else 2


def plot_main(argv: list[str] | None = None) -> int:
    """``plot_mission BAG [--out FOLDER]``: writes path.png, tracking.png and errors.png (default: next to the
    bag) and prints their names; exit 1 when the bag cannot be read."""
    from quad_control.evaluation.plots import mission_figures
    from quad_control.ros.map_msgs import occupancy_from_msg
    from quad_control.ros.trajectory_msgs import trajectory_from_msg

    parser = argparse.ArgumentParser(prog='plot_mission', description='Turn a recorded mission bag into PNG '
                                     "figures like the report's (figs. 2.1, 3.3-3.5).")
    parser.add_argument('bag')
    parser.add_argument('--out', help='folder for the PNG files (default: next to the bag)')
    args = parser.parse_args(argv)
    read = _read('plot_mission', args.bag)
    if read is None:
        return 1
    log, extras, result = read
    occupancy = occupancy_from_msg(extras['map']) if 'map' in extras else None
    path = trajectory_from_msg(extras['trajectory']).position if 'trajectory' in extras else np.zeros((0, 3))
    folder = args.out or os.path.dirname(os.path.abspath(args.bag))
    for name in mission_figures(log, occupancy, path, result.takeoff_end, folder, end=result.evaluation_end):
        print(name)
    return 0
