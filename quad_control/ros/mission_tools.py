"""The command-line tools over a recorded mission bag: ``evaluate_mission`` (figures, completed and reasons)
and ``plot_mission`` (the report's figures 2.1, 3.3-3.5, and with ``--video`` a chase-camera MP4 of the flight).
Neither needs a ROS master."""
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


def bag_poses(path: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The odometry of a bag as PyBullet's poses: stamps (N,) [s], world ENU positions (N, 3) [m] and body FLU ->
    world ENU quaternions (N, 4) (x, y, z, w); ValueError when the bag holds no odometry."""
    import rosbag

    from quad_control.ros import topics
    from quad_control.sim.render import ned_to_enu_poses

    rows = []
    with rosbag.Bag(path) as bag:
        for _, msg, _ in bag.read_messages(topics=[topics.ODOMETRY_NED]):
            p, q = msg.pose.pose.position, msg.pose.pose.orientation
            rows.append((msg.header.stamp.to_sec(), p.x, p.y, p.z, q.x, q.y, q.z, q.w))
    if not rows:
        raise ValueError(f'no {topics.ODOMETRY_NED} in the bag')
    data = np.array(rows, dtype=float)
    order = np.argsort(data[:, 0], kind='stable')
    position, quaternion = ned_to_enu_poses(data[order, 1:4], data[order, 4:8])
    return data[order, 0], position, quaternion


def _video_size(text: str) -> tuple[int, int]:
    try:
        width, height = (int(v) for v in text.lower().split('x'))
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected WIDTHxHEIGHT, e.g. 640x360, got {text!r}') from None
    if width < 16 or height < 16 or width % 2 or height % 2:
        raise argparse.ArgumentTypeError(f'the video size must be even numbers >= 16, got {text!r}')
    return width, height


def render_video(bag: str, video: str, world: str, size: tuple[int, int]) -> int:
    """The chase-camera video of a bag's flight (quad_control.sim.render); returns the frame count."""
    import time

    from quad_control.sim.render import VIDEO_FPS, render_flight
    from quad_control.vehicle import load_vehicle

    t, position, quaternion = bag_poses(bag)
    start = time.monotonic()
    count = render_flight(video, t, position, quaternion, world, load_vehicle().urdf_path, *size)
    print(f'{video}: {count} frames {size[0]}x{size[1]}, {VIDEO_FPS} per simulated second '
          f'({t[-1] - t[0]:.1f} s), rendered in {time.monotonic() - start:.1f} s')
    return count


def plot_main(argv: list[str] | None = None) -> int:
    """``plot_mission BAG [--out FOLDER] [--video PATH.mp4 [--world W] [--video-size WxH]]``: writes path.png,
    tracking.png and errors.png (default: next to the bag) and prints their names, and the chase-camera video of
    the flight; exit 1 when the bag cannot be read or the video cannot be made."""
    from quad_control.evaluation.plots import mission_figures
    from quad_control.ros.map_msgs import occupancy_from_msg
    from quad_control.ros.trajectory_msgs import trajectory_from_msg

    parser = argparse.ArgumentParser(prog='plot_mission', description='Turn a recorded mission bag into PNG '
                                     "figures like the report's (figs. 2.1, 3.3-3.5).")
    parser.add_argument('bag')
    parser.add_argument('--out', help='folder for the PNG files (default: next to the bag)')
    parser.add_argument('--video', metavar='PATH.mp4', help='also render the flight from a chase camera '
                        '(PyBullet TinyRenderer, 30 frames per simulated second) into this MP4')
    parser.add_argument('--world', default='arena', help="the world the bag was flown in (main.launch's "
                        'world_name; default arena)')
    parser.add_argument('--video-size', type=_video_size, default=(640, 360), metavar='WxH',
                        help='video frame size in pixels (default 640x360)')
    args = parser.parse_args(argv)
    read = _read('plot_mission', args.bag)
    if read is None:
        return 1
    log, extras, result = read
    occupancy = occupancy_from_msg(extras['map']) if 'map' in extras else None
    path = trajectory_from_msg(extras['trajectory']).position if 'trajectory' in extras else np.zeros((0, 3))
    folder = args.out or os.path.dirname(os.path.abspath(args.bag))
    for name in mission_figures(log, occupancy, path, result.takeoff_end, folder, end=result.evaluation_end,
                                thrust=extras.get('thrust')):
        print(name)
    if args.video:
        try:
            render_video(args.bag, args.video, args.world, args.video_size)
        except Exception as err:  # noqa: BLE001 - a world, a folder, ffmpeg: one clear message
            print(f'plot_mission: cannot render the video {args.video}: {err}', file=sys.stderr)
            return 1
    return 0
