"""World-building nodes (report section 1.3.1): ``build_octo`` (buildOcto.launch) writes the OctoMap of an SDF
world, ``build_map`` (buildMap.launch) projects it to a map_server map. Each does its job and exits: 0 when its
file is written, 1 with one FATAL line (nothing written) on bad input.

build_octo: loads ``~world`` (a name in worlds/ or a path) in a headless PyBullet, samples the bounding box
``~center_*``, ``~size_*`` [m, world ENU] at leaf ``~leaf_size`` [m] with batched ray casts and writes
``~output`` (default worlds/octo/<world>.bt).

build_map: reads ``~octomap`` (default worlds/octo/<~world>.bt), projects its leaves with heights in
[``~occupancy_min_z``, ``~occupancy_max_z``] m onto the ground and writes ``~output`` (default
worlds/maps/<~world>) .pgm + .yaml. The map's ``~resolution``, ``~width``, ``~height`` (0 = from the octree)
and ``~origin_x``/``~origin_y`` (both or neither; unset = from the octree) default to the octree's box.
"""
from __future__ import annotations

import argparse
import time

import rospy

from quad_control.mapping.octomap_builder import OctomapBuildConfig, build_octomap
from quad_control.mapping.projection import ProjectionConfig, build_map
from quad_control.ros.node import NodeError
from quad_control.ros.params import ParameterError, explicitly_set, load_config


class BuildOctoNode:
    """Builds the OctoMap in ``spin()`` (WorldError, OctomapBuildError and ParameterError are ValueErrors)."""

    def __init__(self, options: argparse.Namespace | None = None):
        self.options = options

    def spin(self) -> None:
        start = time.monotonic()
        try:
            config = load_config(OctomapBuildConfig)
            path, grid = build_octomap(config, log=rospy.loginfo)
        except ValueError as err:
            raise NodeError(f'{err}; nothing written') from None
        rospy.loginfo('build_octo: %s done in %.2f s (%d x %d x %d leaves of %.3f m)', path,
                      time.monotonic() - start, *grid.occupied.shape, grid.leaf)


class BuildMapNode:
    """Projects the OctoMap in ``spin()`` (OctreeReadError, MapFormatError, ParameterError are ValueErrors)."""

    def __init__(self, options: argparse.Namespace | None = None):
        self.options = options

    def spin(self) -> None:
        start = time.monotonic()
        try:
            config = load_config(ProjectionConfig)
            given = {'origin_x', 'origin_y'} & explicitly_set()
            if len(given) == 1:
                raise ParameterError(f'set both ~origin_x and ~origin_y or neither (only ~{given.pop()} is set)')
            path, _ = build_map(config, use_origin=bool(given), log=rospy.loginfo)
        except ValueError as err:
            raise NodeError(f'{err}; nothing written') from None
        rospy.loginfo('build_map: %s done in %.2f s', path, time.monotonic() - start)
