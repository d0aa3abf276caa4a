"""OctoMapper node: the LIDAR's scans integrated into an OctoMap in flight, its 2D projection on /map.

Subscribes /hummingbird/lidar (sensor_msgs/PointCloud2, x y z float32; its frame's pose in ``world`` from TF at
the scan's stamp); publishes /map (nav_msgs/OccupancyGrid, latched, frame world: 100 occupied, 0 free, -1
unknown, build_map's projection rules; after the first scan, then at ``~map_rate`` of simulated time) and
/octomapper/voxels (visualization_msgs/MarkerArray of the occupied voxels, at ``~voxel_rate``). The service
``~save`` (std_srvs/Trigger) writes ``<output_dir>/<basename>.bt`` and ``.yaml`` + ``.pgm``; so does the
shutdown when ``~output_dir`` is set. Parameters: :class:`quad_control.mapping.online.MapperConfig`; a bad or
unknown one ends the node with one FATAL line (exit status 1).

A scan is integrated in the subscriber's thread; a scan that arrives while the previous one is being
integrated replaces any other waiting (queue of one): the map lags, the simulation never waits for it. At most
``~integrate_rate`` scans per simulated second are integrated (the cost is per ray); the skipped scans are
counted in the log at shutdown.
"""
from __future__ import annotations

import argparse
import os
import threading
import time

import numpy as np
import rospy
import tf2_ros
from nav_msgs.msg import OccupancyGrid
from sensor_msgs.msg import PointCloud2
from std_srvs.srv import Trigger, TriggerResponse
from visualization_msgs.msg import MarkerArray

from quad_control.frames import quaternion_to_rotation
from quad_control.mapping.online import MapperConfig, OnlineMap
from quad_control.mapping.projection import OctreeLeaves, write_map
from quad_control.ros import topics
from quad_control.ros.map_msgs import occupancy_to_msg
from quad_control.ros.markers import octomap_markers
from quad_control.ros.node import NodeError
from quad_control.ros.params import ParameterError, load_config
from quad_control.ros.wire.clock import read_clock_in_batches

WORLD = 'world'


def cloud_points(msg: PointCloud2) -> np.ndarray:
    """(M, 3) float points of a PointCloud2 whose first three fields are x, y, z float32 (ValueError else)."""
    names = [f.name for f in msg.fields[:3]]
    if names != ['x', 'y', 'z'] or any(f.datatype != 7 for f in msg.fields[:3]) or msg.is_bigendian:
        raise ValueError(f'expected little-endian float32 fields x, y, z first, got {names}')
    count = msg.width * msg.height
    raw = np.frombuffer(msg.data, dtype=np.uint8)[:count * msg.point_step].reshape(count, msg.point_step)
    return raw[:, :12].copy().view(np.float32).astype(float).reshape(count, 3)


class OctoMapperNode:
    """Builds the map from the scans (see the module docstring)."""

    def __init__(self, options: argparse.Namespace | None = None) -> None:
        read_clock_in_batches()  # /clock in batches: its time comes with the scans' stamps
        try:
            self.config = load_config(MapperConfig)
        except ParameterError as err:
            raise NodeError(str(err)) from None
        cfg = self.config
        if cfg.output_dir:
            try:
                os.makedirs(cfg.output_dir, exist_ok=True)
            except OSError as err:
                raise NodeError(f'parameter ~output_dir {cfg.output_dir!r}: {err}') from None
        self.map = OnlineMap(cfg)
        self.lock = threading.Lock()
        self.tf = tf2_ros.Buffer(cache_time=rospy.Duration(30.0))
        self.tf_listener = tf2_ros.TransformListener(self.tf)
        self.map_pub = rospy.Publisher(topics.MAP, OccupancyGrid, queue_size=1, latch=True)
        self.voxel_pub = rospy.Publisher(topics.MAP_VOXELS, MarkerArray, queue_size=1, latch=True)
        self.last_map = self.last_voxels = -float('inf')
        self.received = self.skipped_pose = self.skipped_rate = 0
        self.last_integrated = -float('inf')
        self.integrate_time = self.project_time = 0.0
        self.maps = 0
        self.exit_status = 0
        self.saved = False
        rospy.Service('~save', Trigger, self.on_save)
        rospy.Subscriber(topics.LIDAR, PointCloud2, self.on_scan, queue_size=1, buff_size=1 << 23)
        rospy.loginfo('OctoMapper: %g m voxels, hit %g miss %g, rays up to %g m, every %d-th point; 2D map %d x %d '
                      'from (%g, %g), band [%g, %g] m', cfg.resolution, cfg.prob_hit, cfg.prob_miss, cfg.max_range,
                      cfg.decimation, cfg.width, cfg.height, cfg.origin_x, cfg.origin_y, cfg.min_z, cfg.max_z)

    def on_scan(self, msg: PointCloud2) -> None:
        self.received += 1
        stamp = msg.header.stamp.to_sec()
        # Stamps are multiples of the step: a scan due exactly one period later counts.
        if stamp - self.last_integrated < (1.0 - 1e-6) / self.config.integrate_rate:
            self.skipped_rate += 1
            return
        try:
            points = cloud_points(msg)
            tf = self.tf.lookup_transform(WORLD, msg.header.frame_id, msg.header.stamp,
                                          rospy.Duration(self.config.tf_timeout))
        except ValueError as err:
            rospy.logerr_throttle(5.0, f'OctoMapper: scan refused: {err}')
            return
        except (tf2_ros.LookupException, tf2_ros.ExtrapolationException, tf2_ros.ConnectivityException,
                tf2_ros.TimeoutException) as err:
            self.skipped_pose += 1
            rospy.logwarn_throttle(5.0, f'OctoMapper: no pose of {msg.header.frame_id} at '
                                        f'{msg.header.stamp.to_sec():.3f} s ({err}); scan skipped '
                                        f'({self.skipped_pose} so far)')
            return
        t, q = tf.transform.translation, tf.transform.rotation
        origin = np.array([t.x, t.y, t.z])
        rotation = quaternion_to_rotation((q.x, q.y, q.z, q.w))
        self.last_integrated = stamp
        with self.lock:
            start = time.perf_counter()
            self.map.insert(points @ rotation.T + origin, origin)
            self.integrate_time += time.perf_counter() - start
            if stamp - self.last_map >= 1.0 / self.config.map_rate:
                self.last_map = stamp
                self.publish_map(msg.header.stamp)
            if self.config.voxel_rate and stamp - self.last_voxels >= 1.0 / self.config.voxel_rate:
                self.last_voxels = stamp
                self.publish_voxels(msg.header.stamp)

    def publish_map(self, stamp: rospy.Time) -> None:
        start = time.perf_counter()
        occupancy = self.map.project()
        self.project_time += time.perf_counter() - start
        self.maps += 1
        self.map_pub.publish(occupancy_to_msg(occupancy, WORLD, stamp))

    def publish_voxels(self, stamp: rospy.Time) -> None:
        if not self.voxel_pub.get_num_connections():
            return
        centres, sizes = self.map.occupied_voxels()
        leaves = OctreeLeaves(centres, sizes, np.ones(len(sizes), dtype=bool), self.config.resolution)
        self.voxel_pub.publish(octomap_markers(leaves, stamp))

    def save(self) -> str:
        """Write the .bt and the 2D map into ``~output_dir``; returns what was written."""
        cfg = self.config
        if not cfg.output_dir:
            raise OSError('parameter ~output_dir is empty: nowhere to save')
        base = os.path.join(cfg.output_dir, cfg.basename)
        with self.lock:
            self.map.write_bt(base + '.bt')
            yaml_path = write_map(self.map.project(), base)
        return f'{base}.bt, {yaml_path}'

    def on_save(self, request) -> TriggerResponse:
        try:
            written = self.save()
        except (OSError, ValueError) as err:
            return TriggerResponse(success=False, message=f'not saved: {err}')
        rospy.loginfo('OctoMapper: saved %s', written)
        return TriggerResponse(success=True, message=written)

    def shutdown(self) -> None:
        if self.saved:
            return
        self.saved = True
        m = self.map
        rospy.loginfo('OctoMapper: %d scans received, %d integrated (%d rays), %d skipped by integrate_rate, %d '
                      'without a pose; %.1f ms per scan integrating, %.1f s projecting in all (%d maps)',
                      self.received, m.scans, m.rays, self.skipped_rate, self.skipped_pose,
                      1e3 * self.integrate_time / max(1, m.scans), self.project_time, self.maps)
        if self.config.output_dir:
            try:
                rospy.loginfo('OctoMapper: saved %s', self.save())
            except (OSError, ValueError) as err:
                rospy.logerr('OctoMapper: the map could not be saved: %s', err)
                self.exit_status = 1
