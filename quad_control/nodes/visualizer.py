"""mission_visualizer: what RViz draws of a mission besides the map and the plan (config/mission.rviz).

Subscribes ``/hummingbird/odometryNED`` and ``/hummingbird/reference`` (1 kHz, read in batches and kept as
bytes: a subscriber woken per message would slow the lockstep loop), ``/planRequest``; publishes, at ``~rate``
(wall) and only what changed:

- ``/visualization/trail`` (nav_msgs/Path, frame ``world``): the flown path, decimated to ``~trail_spacing``;
- ``/visualization/desired`` (MarkerArray): the desired point and heading the controller tracks;
- ``/visualization/waypoints`` (MarkerArray, latched): the plan request's waypoints with text labels;
- ``/visualization/octomap`` (MarkerArray, latched, once): the world's OctoMap as cubes coloured by height:
  ``~octomap``, or the octree the map server's map of ``~world`` comes from
  (:func:`quad_control.mapping.world_map.world_files`: ``worlds/octo/<name>.bt`` for a world of the package
  with a map, else the one built into the cache ``~cache_dir``, which the visualizer waits for while the map
  server builds it, up to ``~octomap_wait``).

With ``~publish_tf`` (replay.launch: a bag holds no /tf) it also rebuilds the UAV's transform
``world -> hummingbird/base_link`` from the recorded odometry, one every ``~tf_period`` of simulated time.
"""
from __future__ import annotations

import dataclasses
import math
import os
import threading
import time
from typing import ClassVar

import numpy as np
import rospy
import tf2_ros
from nav_msgs.msg import Path
from visualization_msgs.msg import MarkerArray

from quad_control.mapping.world_map import default_cache_root, world_files
from quad_control.mapping.projection import OctreeReadError, octree_leaves, read_octree
from quad_control.ros import markers, topics
from quad_control.ros.wire.batching import DEFAULT_BUFF_SIZE, Batched
from quad_control.ros.wire.clock import read_clock_in_batches
from quad_control.ros.node import NodeError
from quad_control.ros.odometry import BASE_FRAME, WORLD_FRAME, quaternion_enu_to_ned, transform
from quad_control.ros.params import ParameterError, load_config
from quad_control.config import Config, param
from quad_control.ros.plan_msgs import FastPlanRequest
from quad_control.ros.wire.raw_odometry import RawOdometry, odometry_poses, odometry_values


NAP_MAX = 0.05
"""Longest nap [s, wall] of the 1 kHz subscribers (quad_control.ros.wire.batching.Batched)."""


@dataclasses.dataclass(frozen=True)
class VisualizerConfig(Config):
    """Private parameters of mission_visualizer (``~name``)."""

    PREFIX: ClassVar[str] = '~'

    world: str = param('arena', doc="World name (or path): its octree as the map server resolves the world's map "
                                    '(worlds/octo/<name>.bt, or the cache\'s) when octomap is empty.')
    octomap: str = param('', doc='Path of the .bt drawn as voxels; empty = the octree of world.')
    cache_dir: str = param('', doc="The map server's cache root (its ~cache_dir); empty = "
                                   '$ROS_HOME/quad_control/maps.')
    octomap_wait: float = param(120.0, gt=0, unit='s, wall', doc='How long to wait for the octree of a world the '
                                                                 'map server is still building.')
    show_octomap: bool = param(True, doc='Publish the OctoMap voxels (false: no octree is read).')
    octomap_alpha: float = param(1.0, gt=0, le=1, doc='Opacity of the voxels.')
    rate: float = param(10.0, gt=0, unit='Hz, wall', doc='Publishing rate of the trail and the desired point.')
    trail_spacing: float = param(0.05, gt=0, unit='m', doc='Path length between trail points.')
    trail_max_points: int = param(5000, ge=2, doc='Bound on the trail\'s points (beyond it the spacing doubles).')
    publish_tf: bool = param(False, doc='Rebuild world -> hummingbird/base_link from the odometry (replay of a '
                                        'bag without /tf).')
    tf_period: float = param(0.01, gt=0, unit='s', doc="Simulated time between two rebuilt transforms (the "
                                                       "simulator's ~tf_rate is 100 Hz).")

    def octomap_source(self) -> tuple[str, bool]:
        """(path of the .bt to draw, whether the map server builds it: it may not exist yet).

        Raises :class:`quad_control.world.WorldError` for a world that cannot be found or read.
        """
        if self.octomap:
            return self.octomap, False
        files = world_files(self.world, self.cache_dir or default_cache_root())
        return files.octree, not files.packaged


def _odometry_tf(raw: bytes) -> tuple[object, tuple, tuple]:
    """(stamp, ENU position, FLU -> ENU quaternion) of a serialized NED/FRD odometry message."""
    secs, nsecs, pose, _ = odometry_values(raw)
    x, y, z, qx, qy, qz, qw = pose
    # The map of quaternion_enu_to_ned (E q F, both half turns) is its own inverse.
    return rospy.Time(secs, nsecs), (y, x, -z), quaternion_enu_to_ned((qx, qy, qz, qw))


class VisualizerNode:
    """The node (see the module docstring); ``spin()`` publishes at ``~rate`` until shutdown."""

    def __init__(self, options=None):
        read_clock_in_batches()  # its time only stamps the markers: see quad_control.ros.wire.clock
        try:
            self.config = load_config(VisualizerConfig).validate()
        except ParameterError as err:
            raise NodeError(str(err)) from None
        cfg = self.config
        self.lock = threading.Lock()
        self.trail = markers.TrailDecimator(cfg.trail_spacing, cfg.trail_max_points)
        self._odometry: list[bytes] = []
        self._reference: bytes | None = None
        self._trail_changed = False
        self._last_tf_ns = None
        self.trail_pub = rospy.Publisher(topics.VIZ_TRAIL, Path, queue_size=1, latch=True)
        self.desired_pub = rospy.Publisher(topics.VIZ_DESIRED, MarkerArray, queue_size=1, latch=True)
        self.waypoints_pub = rospy.Publisher(topics.VIZ_WAYPOINTS, MarkerArray, queue_size=1, latch=True)
        self.octomap_pub = rospy.Publisher(topics.VIZ_OCTOMAP, MarkerArray, queue_size=1, latch=True)
        self.tf = tf2_ros.TransformBroadcaster() if cfg.publish_tf else None
        # The octree still to draw and the wall time [s, monotonic] beyond which its absence is fatal.
        self._octomap: str | None = None
        self._octomap_deadline = math.inf
        if cfg.show_octomap:
            try:
                self._octomap, built = cfg.octomap_source()
            except ValueError as err:  # WorldError
                raise NodeError(f'~world {cfg.world!r}: {err}') from None
            if not os.path.isfile(self._octomap):
                if not built:
                    raise NodeError(f'octomap {self._octomap} (parameter ~octomap, or ~world {cfg.world!r}) does '
                                    'not exist; build it with buildOcto.launch or set ~show_octomap false')
                # map_server is building the world's map (octree first, atomically): drawn once it is there.
                self._octomap_deadline = time.monotonic() + cfg.octomap_wait
                rospy.loginfo('visualizer: waiting up to %.0f s for the octree of %s (map_server builds it): %s',
                              cfg.octomap_wait, cfg.world, self._octomap)
        # Subscribed before the octree is read (a few tenths of a second): a replay may have begun.
        rospy.Subscriber(topics.PLAN_REQUEST, FastPlanRequest, self.on_request, queue_size=1)
        # Naps of up to NAP_MAX (not the default 10 ms): nothing is drawn between two publications, and each 1 kHz
        # stream wakes this node 20 times a second instead of 100 (at rtf 3.3, 50 ms pile up 165 odometry
        # messages, 120 kB: within the kernel's default socket buffer, so the simulator's writes never block).
        nap = min(1.0 / cfg.rate, NAP_MAX)
        rospy.Subscriber(topics.REFERENCE, RawOdometry, Batched(self.on_reference, nap), queue_size=None,
                         buff_size=DEFAULT_BUFF_SIZE)
        rospy.Subscriber(topics.ODOMETRY_NED, RawOdometry, Batched(self.on_odometry, nap), queue_size=None,
                         buff_size=DEFAULT_BUFF_SIZE)
        self._publish_octomap_when_built()

    def _publish_octomap_when_built(self) -> None:
        """Publish the octree once it exists; NodeError when it is still missing after ``~octomap_wait``."""
        if self._octomap is None:
            return
        if os.path.isfile(self._octomap):
            path, self._octomap = self._octomap, None
            self._publish_octomap(path)
        elif time.monotonic() > self._octomap_deadline:
            raise NodeError(f'octomap {self._octomap} of ~world {self.config.world!r} did not appear within '
                            f'~octomap_wait = {self.config.octomap_wait:g} s: did map_server (same ~cache_dir) '
                            'build it?')

    def _publish_octomap(self, path: str) -> None:
        try:
            leaves = octree_leaves(read_octree(path))
        except OctreeReadError as err:
            raise NodeError(str(err)) from None
        array = markers.octomap_markers(leaves, rospy.Time(0), self.config.octomap_alpha)
        self.octomap_pub.publish(array)
        count = sum(len(m.points) for m in array.markers)
        rospy.loginfo('visualizer: %d occupied voxels of %s on %s', count, path, topics.VIZ_OCTOMAP)

    def on_odometry(self, msg: RawOdometry) -> None:
        with self.lock:
            self._odometry.append(msg.raw)
        if self.tf is not None:
            self._rebuild_tf(msg.raw)

    def _rebuild_tf(self, raw: bytes) -> None:
        stamp, position, quaternion = _odometry_tf(raw)
        ns = stamp.to_nsec()
        if self._last_tf_ns is not None and 0 <= ns - self._last_tf_ns < self.config.tf_period * 1e9:
            return
        if self._last_tf_ns is not None and ns < self._last_tf_ns:
            rospy.logwarn('visualizer: odometry went back in time (%.3f s -> %.3f s): a new flight or a looped '
                          'bag; the trail restarts', self._last_tf_ns * 1e-9, ns * 1e-9)
            with self.lock:
                self.trail.clear()
                self._trail_changed = True
        self._last_tf_ns = ns
        self.tf.sendTransform(transform(stamp, WORLD_FRAME, BASE_FRAME, position, quaternion))

    def on_reference(self, msg: RawOdometry) -> None:
        self._reference = msg.raw  # only the newest is drawn

    def on_request(self, msg: FastPlanRequest) -> None:
        if msg.error is not None:
            rospy.logerr('visualizer: %s: no waypoint markers', msg.error)
            return
        self.waypoints_pub.publish(markers.waypoint_markers(msg.waypoints, msg.steady, rospy.Time(0)))
        rospy.loginfo('visualizer: %d waypoints on %s', len(msg.waypoints), topics.VIZ_WAYPOINTS)

    def publish(self) -> None:
        """One update: the trail with the odometry received since the last one, and the newest desired point."""
        with self.lock:
            batch, self._odometry = self._odometry, []
        stamp = rospy.Time(0)
        if batch:  # the trail ends at the newest sample: it changed
            with self.lock:
                self.trail.extend(odometry_poses(batch)[:, 1:4])
            self._trail_changed = True
        if self._trail_changed:
            self._trail_changed = False
            with self.lock:
                points = self.trail.points()
            self.trail_pub.publish(markers.trail_path(points, stamp))
        reference, self._reference = self._reference, None
        if reference is not None:
            _, _, pose, _ = odometry_values(reference)
            yaw = markers.yaw_of_quaternion(pose[3:])
            if all(math.isfinite(v) for v in pose[:3]):
                self.desired_pub.publish(markers.desired_markers(np.array(pose[:3]), yaw, stamp))

    def spin(self) -> None:
        period = 1.0 / self.config.rate
        stop = threading.Event()
        rospy.on_shutdown(stop.set)
        # Wall time: under use_sim_time a replay that pauses (or a mission not yet started) still updates.
        while not stop.wait(period):
            self._publish_octomap_when_built()
            self.publish()

