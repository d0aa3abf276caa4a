"""map_server: publishes a map_server-format map (YAML + PGM) as latched /map and /map_metadata.

    rosrun quad_control map_server MAP.yaml [--max-cells N]     (or the private parameter ~map_file)

Without a map file, ``~world`` (a name in worlds/ or a path to an SDF file) selects the map: the package's
``worlds/maps/<name>.yaml`` for a world of worlds/ that has one, otherwise the world-building pipeline's map of
that world, built once (progress in the log, a few seconds) and cached by the world file's SHA-256 under
``~cache_dir`` (default ``$ROS_HOME/quad_control/maps``; :mod:`quad_control.mapping.world_map`). A world that
cannot be read or built ends the node with one FATAL line.

``~frame_id`` (default "world"); ``~max_cells`` / ``--max-cells``: the largest image accepted [cells] (default
:data:`quad_control.mapping.occupancy.DEFAULT_MAX_CELLS`), refused from its header before any allocation. A map
given as argument is read before the node contacts the master, so a bad file fails at once, even without ROS: a
missing or malformed file ends the node with one FATAL line naming the file and the field, and exit status 1.
"""
from __future__ import annotations

import argparse
import sys

import rospy
from nav_msgs.msg import MapMetaData, OccupancyGrid

from quad_control.mapping.occupancy import DEFAULT_MAX_CELLS, MapFormatError, OccupancyMap, load_map
from quad_control.mapping.world_map import default_cache_root, world_map
from quad_control.ros import topics
from quad_control.ros.wire.clock import read_clock_in_batches
from quad_control.ros.map_msgs import metadata_msg, occupancy_to_msg
from quad_control.ros.node import NodeError


def configure(parser: argparse.ArgumentParser) -> None:
    """Command line of map_server; the map argument is loaded as the line is parsed (before any master)."""
    parser.add_argument('map', nargs='?', help='map_server YAML file (default: the parameter ~map_file)')
    parser.add_argument('--max-cells', type=int, default=None,
                        help=f'largest image accepted [cells] (default ~max_cells or {DEFAULT_MAX_CELLS})')
    parse = parser.parse_args

    def parse_and_load(args=None, namespace=None):
        options = parse(args, namespace)
        options.occupancy = None
        if options.map:
            try:
                options.occupancy = load_map(options.map, options.max_cells or DEFAULT_MAX_CELLS)
            except MapFormatError as err:
                # No node yet (and maybe no master): the FATAL line goes to stderr directly.
                sys.stderr.write(f'[FATAL] map_server: {err}\n')
                raise SystemExit(1) from None
        return options

    parser.parse_args = parse_and_load


class MapServerNode:
    """Loads the map (from the command line or ``~map_file``) and publishes it, latched, once."""

    def __init__(self, options: argparse.Namespace):
        read_clock_in_batches()  # this node needs no 1 kHz clock: see quad_control.ros.wire.clock
        occupancy: OccupancyMap | None = options.occupancy
        path = options.map
        if occupancy is None:
            path = rospy.get_param('~map_file', '')
            if not path:
                path = self.map_of_world()
            max_cells = options.max_cells or rospy.get_param('~max_cells', DEFAULT_MAX_CELLS)
            if isinstance(max_cells, bool) or not isinstance(max_cells, int) or max_cells <= 0:
                raise NodeError(f'parameter ~max_cells must be a positive integer, got {max_cells!r}')
            try:
                occupancy = load_map(path, max_cells)
            except MapFormatError as err:
                raise NodeError(str(err)) from None
        frame_id = rospy.get_param('~frame_id', 'world')
        stamp = rospy.Time.now()
        self.meta_pub = rospy.Publisher(topics.MAP_METADATA, MapMetaData, queue_size=1, latch=True)
        self.map_pub = rospy.Publisher(topics.MAP, OccupancyGrid, queue_size=1, latch=True)
        self.meta_pub.publish(metadata_msg(occupancy, stamp))
        self.map_pub.publish(occupancy_to_msg(occupancy, frame_id, stamp))
        rospy.loginfo('map_server: %s: %d x %d cells at %.3f m/cell', path, occupancy.width, occupancy.height,
                      occupancy.resolution)

    @staticmethod
    def map_of_world() -> str:
        """The map of ``~world`` (package, cache or just built); NodeError when there is neither it nor a file."""
        world = rospy.get_param('~world', '')
        if not isinstance(world, str) or not world:
            raise NodeError('no map given: usage: map_server MAP.yaml (or set ~map_file, or ~world)')
        cache = rospy.get_param('~cache_dir', '') or default_cache_root()
        try:
            path, built = world_map(world, str(cache), log=lambda text: rospy.loginfo('map_server: %s', text))
        except (OSError, ValueError) as err:
            raise NodeError(f'~world {world!r}: {err}') from None
        if built:
            rospy.loginfo('map_server: map of %s built: %s', world, path)
        return path
