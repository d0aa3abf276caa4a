"""map_saver: writes the next /map as map_server YAML + PGM (trinary), then exits.

    rosrun quad_control map_saver [-f basename] [--occ 65] [--free 25] [--timeout 0]

Writes basename.pgm and basename.yaml (default basename "map"); exits 1 with one FATAL line on a malformed map,
an unwritable file or a timeout (0 = wait forever).
"""
from __future__ import annotations

import argparse
import threading
import time

import rospy
from nav_msgs.msg import OccupancyGrid

from quad_control.mapping.occupancy import save_map
from quad_control.ros import topics
from quad_control.ros.map_msgs import MapMessageError, occupancy_from_msg
from quad_control.ros.node import NodeError


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('-f', dest='basename', default='map', help='output basename (default: map)')
    parser.add_argument('--occ', type=int, default=65, help='occupied threshold [%%] (default 65)')
    parser.add_argument('--free', type=int, default=25, help='free threshold [%%] (default 25)')
    parser.add_argument('--timeout', type=float, default=0.0, help='seconds to wait for /map (0: forever)')


class MapSaverNode:
    """Saves the first /map it receives; ``spin()`` returns once it is written, raises NodeError otherwise."""

    def __init__(self, options: argparse.Namespace):
        if not 0 <= options.free <= options.occ <= 100:
            raise NodeError(f'need 0 <= --free <= --occ <= 100, got {options.free} and {options.occ}')
        self.options = options
        self.done = threading.Event()
        self.error: str | None = None
        self.sub = rospy.Subscriber(topics.MAP, OccupancyGrid, self.on_map, queue_size=1)

    def on_map(self, msg: OccupancyGrid) -> None:
        if self.done.is_set():
            return
        basename = self.options.basename
        try:
            occupancy = occupancy_from_msg(msg)
            if occupancy is None:
                raise MapMessageError('received an empty map (width or height 0)')
            path = save_map(occupancy, basename, self.options.occ, self.options.free)
            rospy.loginfo('map_saver: wrote %s and %s.pgm', path, basename)
        except (MapMessageError, OSError) as err:
            self.error = f'{basename}: {err}'
        self.done.set()

    def spin(self) -> None:
        timeout = self.options.timeout
        start = time.monotonic()
        while not self.done.wait(0.1):
            if rospy.is_shutdown():
                raise NodeError('shut down before a /map arrived')
            if timeout > 0 and time.monotonic() - start > timeout:
                raise NodeError(f'no {topics.MAP} within {timeout:.1f} s')
        self.sub.unregister()
        if self.error:
            raise NodeError(self.error)
