"""APPlanner3D node: /planRequest -> /trajectory (+ /debugPath, /debugPathPoints, /planStatus), planning on the
world's octomap in 3D (:class:`~quad_control.planning3d.planner.APPlanner3D`).

Private parameters: those of APPlanner2D (:class:`~quad_control.planning.config.PlannerConfig`) plus the 3D
ones of :class:`~quad_control.planning3d.config.Planner3DConfig` (world, octomap_file, navResolution3D,
minAltitude, etaFloor, etaCeiling, showOctomap); a bad or unknown one, or an unreadable .bt, is FATAL (exit 1).
The octomap is loaded and analysed once at start (the load, labelling and distance-field times and the number
of 3D obstacles are logged); requests are served as by APPlanner2D (the request's 2D map is not used), each
plan's reason naming its escapes (where, how long) and its planning time. With showOctomap the occupied
surface voxels are published once, latched, as a MarkerArray on /octomapVoxels (frame worldNED, coloured by
height).
"""
from __future__ import annotations

import argparse

import rospy
from std_msgs.msg import String

from quad_control.mapping.projection import OctreeReadError
from quad_control.nodes.planner import FRAME, PlannerNode
from quad_control.planning.planner import BadRequest
from quad_control.planning3d.config import ConfigError, Planner3DConfig
from quad_control.planning3d.markers import height_colours, surface_voxels
from quad_control.planning3d.planner import APPlanner3D
from quad_control.ros import topics
from quad_control.ros.wire.clock import read_clock_in_batches
from quad_control.ros.node import NodeError
from quad_control.ros.params import load_config
from quad_control.ros.plan_msgs import FastPlanRequest
from quad_control.vehicle import VehicleModelError, load_vehicle

NAME = 'APPlanner3D'


class Planner3DNode(PlannerNode):
    """Serves /planRequest with an :class:`APPlanner3D` over the world's octomap (PlannerNode's serving)."""

    def __init__(self, options: argparse.Namespace | None = None) -> None:
        read_clock_in_batches()
        try:
            self.config = load_config(Planner3DConfig, '~')
        except ConfigError as err:
            raise NodeError(str(err)) from None
        try:
            radius = load_vehicle().radius
        except VehicleModelError as err:
            raise NodeError(f'cannot read the vehicle radius: {err}') from None
        self.planner = APPlanner3D(self.config, vehicle_radius=radius)
        try:
            vmap = self.planner.load_octomap()
        except (OctreeReadError, BadRequest) as err:
            raise NodeError(f'cannot use the octomap {self.config.octomap_path}: {err}') from None
        t = self.planner.timings
        rospy.loginfo('%s: %s: %d x %d x %d voxels of %.3f m, %d 3D obstacle(s) (%s); read %.0f ms, obstacles '
                      '%.0f ms, distance fields %.0f ms', NAME, self.config.octomap_path, *vmap.shape,
                      vmap.resolution, len(vmap.obstacles),
                      ', '.join(f'{o.label}{" wall" if o.is_wall else ""}: {o.voxels} voxels' for o in vmap.obstacles),
                      1e3 * t.read, 1e3 * t.label, 1e3 * t.fields)
        self._make_outputs()
        if self.config.showOctomap:
            self.publish_voxels()
        rospy.Subscriber(topics.PLAN_REQUEST, FastPlanRequest, self.on_request, queue_size=10)
        rospy.loginfo('%s: clearance bound %.3f m (vehicle radius %.3f m + clearanceMargin %s m); waiting for %s',
                      NAME, self.planner.clearance_bound, radius, self.config.clearanceMargin, topics.PLAN_REQUEST)

    def publish_voxels(self) -> None:
        """The occupied surface voxels as one CUBE_LIST marker coloured by height, latched."""
        try:
            from geometry_msgs.msg import Point
            from std_msgs.msg import ColorRGBA
            from visualization_msgs.msg import Marker, MarkerArray
        except ImportError as err:
            raise NodeError(f'showOctomap needs visualization_msgs: {err}') from None
        vmap = self.planner.vmap
        assert vmap is not None
        centres = surface_voxels(vmap, self.config.maxAltitude)
        colours = height_colours(-centres[:, 2], self.config.minAltitude, min(self.config.maxAltitude,
                                                                               float(vmap.upper[2])))
        marker = Marker()
        marker.header.frame_id = FRAME
        marker.header.stamp = rospy.Time.now()
        marker.ns, marker.id, marker.type, marker.action = 'octomap', 0, Marker.CUBE_LIST, Marker.ADD
        marker.pose.orientation.w = 1.0
        marker.scale.x = marker.scale.y = marker.scale.z = vmap.resolution
        marker.points = [Point(x=p[0], y=p[1], z=p[2]) for p in centres.tolist()]
        marker.colors = [ColorRGBA(r=c[0], g=c[1], b=c[2], a=c[3]) for c in colours.tolist()]
        self.voxel_pub = rospy.Publisher(topics.OCTOMAP_VOXELS, MarkerArray, queue_size=1, latch=True)
        self.voxel_pub.publish(MarkerArray(markers=[marker]))
        rospy.loginfo('%s: %d surface voxels on %s', NAME, len(centres), topics.OCTOMAP_VOXELS)

    def report(self, text: str, error: bool = False) -> None:
        (rospy.logerr if error else rospy.loginfo)('%s: %s', NAME, text)
        self.status_pub.publish(String(data=text))
