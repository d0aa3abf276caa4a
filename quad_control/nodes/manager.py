"""Manager node: the mission's waypoints -> one latched /planRequest carrying the /map it waited for; then goals
(RViz's "2D Nav Goal" on /move_base_simple/goal, or /mission/goal from a script) -> a new /planRequest from the
controller's current desired point.

Waypoints: from the file ``~mission_file`` when it is set (the file replaces the waypoints: nothing else is read),
otherwise from the private parameters ~x<i>, ~y<i>, ~z<i> (world NED [m]), ~yaw<i> [rad], ~steadyTime<i> [s]
(:func:`quad_control.planning.mission.waypoints_from_params`); both at once is refused. ``~mapTimeout`` [s, wall]
(default 60): how long to wait for /map. The waypoints are checked against the map with the planner's own checks
(:meth:`quad_control.planning.planner.APPlanner2D.check`, configured from the planner node's parameters under
``~planner_node``, default ``/planner``) before they are sent: a malformed list, a waypoint off the map, inside
or too near an obstacle, a bad parameter, or no /map within mapTimeout is FATAL (exit 1).

Goals (geometry_msgs/PoseStamped in ``world`` ENU or ``worldNED``): accepted while the controller is tracking or
hovering (/hummingbird/controller_state); planned from the desired point the controller tracks (the next
/hummingbird/reference, subscribed for that message only) at its altitude, to the goal's (x, y) and yaw, then
with ``~goal_land`` (default true) down to ``~goal_land_height`` (0.05 m above the ground, as the mission's last
waypoint) for the controller's landing (:mod:`quad_control.planning.goal`), with ``~goal_steady_time`` (1 s) of
hover after each segment. A goal in an obstacle, off the map, too near an obstacle, unreachable, in another
frame, or while not flying is refused with the reason logged; each goal's outcome is published on
/mission/goal_status (std_msgs/String, latched): ``accepted: ...`` or ``refused: <reason>``.
"""
from __future__ import annotations

import argparse
import math
import threading
import time
from typing import Any

import numpy as np
import rospy
from geometry_msgs.msg import Point, PoseStamped
from nav_msgs.msg import OccupancyGrid
from std_msgs.msg import String

from quad_control.control.flight import Phase
from quad_control.frames import yaw_from_quaternion
from quad_control.msg import PlanRequest, UAVPose
from quad_control.planning.arrays import FloatArray
from quad_control.planning.config import ConfigError, PlannerConfig
from quad_control.planning3d.config import Planner3DConfig
from quad_control.planning.goal import GoalError, goal_ned, goal_request
from quad_control.planning.mission import MissionError, load_mission, waypoint_keys, waypoints_from_params
from quad_control.planning.planner import APPlanner2D, BadRequest
from quad_control.ros import topics
from quad_control.ros.map_msgs import MapMessageError, occupancy_from_msg
from quad_control.ros.node import NodeError
from quad_control.ros.params import load_config
from quad_control.ros.wire.clock import read_clock_in_batches
from quad_control.ros.wire.raw_odometry import RawOdometry, odometry_poses

MAP_TIMEOUT = 60.0
"""Default of ~mapTimeout [s, wall]: map_server answers within a second; a minute covers a loaded machine."""
WARN_PERIOD = 5.0
"""Wall seconds between two "still waiting for /map" warnings."""
REFERENCE_TIMEOUT = 2.0
"""Wall seconds a goal waits for the controller's desired point (it comes every step while flying)."""
GOAL_PHASES = (Phase.TRACKING.value, Phase.HOVERING.value)
"""Controller phases in which a goal is flown (landing, waiting and motors off have no altitude to keep)."""


def map_timeout(params: dict) -> float:
    """~mapTimeout from the private parameters (:class:`NodeError` when it is not a positive finite number)."""
    value = params.get('mapTimeout', MAP_TIMEOUT)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
        raise NodeError(f'parameter ~mapTimeout must be a positive number of seconds, got {value!r}')
    return float(value)


def mission_waypoints(params: dict[str, Any]) -> tuple[FloatArray, FloatArray, str]:
    """(waypoints (N, 4) NED, steady (N-1,), where they came from) from the private parameters.

    ``mission_file`` replaces the waypoint parameters; setting both is refused (one would silently win).
    """
    path = params.get('mission_file', '')
    if not isinstance(path, str):
        raise NodeError(f'parameter ~mission_file must be a file path, got {path!r}')
    try:
        if path:
            stray = waypoint_keys(params)
            if stray:
                raise NodeError(f'~mission_file {path} is set and so are the waypoint parameters '
                                f'~{", ~".join(stray[:4])}{"..." if len(stray) > 4 else ""}: set one or the other')
            waypoints, steady = load_mission(path)
            return waypoints, steady, path
        waypoints, steady = waypoints_from_params(params)
        return waypoints, steady, 'the private parameters'
    except MissionError as err:
        raise NodeError(str(err)) from None


def _flag(params: dict[str, Any], name: str, default: bool) -> bool:
    value = params.get(name, default)
    if not isinstance(value, bool):
        raise NodeError(f'parameter ~{name} must be true or false, got {value!r}')
    return value


def _seconds(params: dict[str, Any], name: str, default: float) -> float:
    """A number >= 0 (seconds, or metres for goal_land_height) from the private parameters."""
    value = params.get(name, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value >= 0):
        raise NodeError(f'parameter ~{name} must be a finite number >= 0, got {value!r}')
    return float(value)


class ManagerNode:
    """Sends the mission's waypoints with the map to the planner (latched), then serves goals."""

    def __init__(self, options: argparse.Namespace | None = None) -> None:
        read_clock_in_batches()  # this node needs no 1 kHz clock: see quad_control.ros.wire.clock
        prefix = rospy.get_name() + '/'
        params = {name[len(prefix):]: rospy.get_param(name) for name in rospy.get_param_names()
                  if name.startswith(prefix)}
        self.waypoints, self.steady, self.source = mission_waypoints(params)
        self.timeout = map_timeout(params)
        self.goal_land = _flag(params, 'goal_land', True)
        self.land_z = -_seconds(params, 'goal_land_height', 0.05)  # NED z above the goal where the flight ends
        self.goal_steady_time = _seconds(params, 'goal_steady_time', 1.0)
        planner_node = params.get('planner_node', '/planner')
        if not isinstance(planner_node, str) or not planner_node:
            raise NodeError(f'parameter ~planner_node must be a node name, got {planner_node!r}')
        try:
            # APPlanner3D's own parameters (octomap, 3D escape) are allowed there and do not matter to these checks.
            self.planner = APPlanner2D(load_config(PlannerConfig, planner_node.rstrip('/') + '/',
                                                   extra=[Planner3DConfig]))
        except ConfigError as err:
            raise NodeError(f'the planner parameters the Manager checks waypoints with: {err}') from None
        self.lock = threading.Lock()
        self.grid: OccupancyGrid | None = None
        self.phase = ''
        self.pub = rospy.Publisher(topics.PLAN_REQUEST, PlanRequest, queue_size=1, latch=True)
        self.goal_status_pub = rospy.Publisher(topics.GOAL_STATUS, String, queue_size=10, latch=True)

    # ---- the mission -------------------------------------------------------------------------------------

    def wait_for_map(self) -> OccupancyGrid | None:
        """The first /map within ``timeout`` wall seconds (None on shutdown); :class:`NodeError` after it."""
        rospy.loginfo('Manager: %d waypoints from %s; waiting for %s (at most %.0f s)', len(self.waypoints),
                      self.source, topics.MAP, self.timeout)
        deadline = time.monotonic() + self.timeout
        while not rospy.is_shutdown():
            left = deadline - time.monotonic()
            if left <= 0:
                raise NodeError(f'no {topics.MAP} within ~mapTimeout = {self.timeout} s: is map_server running?')
            try:
                return rospy.wait_for_message(topics.MAP, OccupancyGrid, timeout=min(left, WARN_PERIOD))
            except rospy.ROSInterruptException:
                return None
            except rospy.ROSException:
                if deadline - time.monotonic() > 0:
                    rospy.logwarn('Manager: still waiting for %s', topics.MAP)
        return None

    def spin(self) -> None:
        grid = self.wait_for_map()
        if grid is None:
            return
        try:
            occupancy = occupancy_from_msg(grid)
            if occupancy is None:
                raise NodeError(f'{topics.MAP} is empty (0 cells)')
            self.planner.check(self.waypoints, self.steady, occupancy)
        except (MapMessageError, BadRequest) as err:
            raise NodeError(f'mission from {self.source} refused before flying: {err}') from None
        self.grid = grid
        self.send(self.waypoints, self.steady)
        rospy.loginfo('Manager: plan request sent (%d poses)', len(self.waypoints))
        rospy.Subscriber(topics.CONTROLLER_STATE, String, self.on_state, queue_size=10)
        for topic in (topics.NAV_GOAL, topics.GOAL):
            rospy.Subscriber(topic, PoseStamped, self.on_goal, queue_size=10)
        rospy.loginfo('Manager: goals on %s and %s (frame world or worldNED)', topics.NAV_GOAL, topics.GOAL)
        rospy.spin()

    def send(self, waypoints: FloatArray, steady: FloatArray) -> None:
        request = PlanRequest(q=[UAVPose(position=Point(*p[:3]), yaw=p[3]) for p in waypoints.tolist()],
                              steadyTime=steady.tolist(), map=self.grid)
        self.pub.publish(request)

    # ---- goals -------------------------------------------------------------------------------------------

    def on_state(self, msg: String) -> None:
        self.phase = msg.data

    def current_pose(self) -> np.ndarray:
        """(x, y, z, yaw) world NED of the desired point the controller tracks (:class:`GoalError` when none)."""
        if self.phase not in GOAL_PHASES:
            raise GoalError(f'the UAV is not flying a trajectory (controller state '
                            f'{self.phase or "unknown"}; goals are flown while {" or ".join(GOAL_PHASES)})')
        # Subscribed only for the goal: a subscriber of this 1 kHz stream would cost the controller a write at
        # every step of the lockstep loop, for a pose needed once per goal.
        try:
            msg = rospy.wait_for_message(topics.REFERENCE, RawOdometry, timeout=REFERENCE_TIMEOUT)
        except rospy.ROSException:
            raise GoalError(f'no desired point on {topics.REFERENCE} within {REFERENCE_TIMEOUT} s') from None
        _, x, y, z, qx, qy, qz, qw = odometry_poses([msg.raw])[0]
        return np.array([x, y, z, yaw_from_quaternion(qx, qy, qz, qw)])

    def on_goal(self, msg: PoseStamped) -> None:
        p, q = msg.pose.position, msg.pose.orientation
        with self.lock:  # one goal at a time, in order
            try:
                goal = goal_ned(msg.header.frame_id, (p.x, p.y), (q.x, q.y, q.z, q.w))
                land_z = self.land_z if self.goal_land else None
                waypoints, steady = goal_request(self.current_pose(), goal, land_z, self.goal_steady_time)
                try:
                    self.planner.check(waypoints, steady)
                except BadRequest as err:
                    raise GoalError(str(err)) from None
            except GoalError as err:
                rospy.logwarn('Manager: goal refused: %s', err)
                self.goal_status_pub.publish(String(data=f'refused: {err}'))
                return
            self.waypoints, self.steady = waypoints, steady
            self.send(waypoints, steady)
            text = (f'accepted: goal NED ({goal[0]:.3f}, {goal[1]:.3f}) yaw {goal[2]:.3f} rad from NED '
                    f'({waypoints[0, 0]:.3f}, {waypoints[0, 1]:.3f}, {waypoints[0, 2]:.3f}); plan requested '
                    f'({len(waypoints)} poses)')
            rospy.loginfo('Manager: %s', text)
            self.goal_status_pub.publish(String(data=text))
