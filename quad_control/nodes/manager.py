"""Manager node: waypoints from private parameters -> one latched /planRequest carrying the /map it waited for.

Parameters ~x<i>, ~y<i>, ~z<i> (world NED [m], i = 0, 1, ... until x<i> is missing), ~yaw<i> [rad] (defaults to
the previous yaw, 0 for the first), ~steadyTime<i> [s] (hover after segment i, default 0)
(:func:`quad_control.planning.mission.waypoints_from_params`), and ~mapTimeout [s, wall] (default 60): how long
to wait for /map. A malformed waypoint list, a bad mapTimeout, or no /map within mapTimeout is FATAL (exit 1).
"""
from __future__ import annotations

import argparse
import math
import time

import rospy
from geometry_msgs.msg import Point
from nav_msgs.msg import OccupancyGrid

from quad_control.msg import PlanRequest, UAVPose
from quad_control.planning.mission import MissionError, waypoints_from_params
from quad_control.ros import topics
from quad_control.ros.wire.clock import read_clock_in_batches
from quad_control.ros.node import NodeError

MAP_TIMEOUT = 60.0
"""Default of ~mapTimeout [s, wall]: map_server answers within a second; a minute covers a loaded machine."""
WARN_PERIOD = 5.0
"""Wall seconds between two "still waiting for /map" warnings."""


def map_timeout(params: dict) -> float:
    """~mapTimeout from the private parameters (:class:`NodeError` when it is not a positive finite number)."""
    value = params.get('mapTimeout', MAP_TIMEOUT)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
        raise NodeError(f'parameter ~mapTimeout must be a positive number of seconds, got {value!r}')
    return float(value)


class ManagerNode:
    """Sends the mission's waypoints with the map to the planner, once (latched), then idles."""

    def __init__(self, options: argparse.Namespace | None = None) -> None:
        read_clock_in_batches()  # this node needs no 1 kHz clock: see quad_control.ros.wire.clock
        prefix = rospy.get_name() + '/'
        params = {name[len(prefix):]: rospy.get_param(name) for name in rospy.get_param_names()
                  if name.startswith(prefix)}
        try:
            self.waypoints, self.steady = waypoints_from_params(params)
        except MissionError as err:
            raise NodeError(str(err)) from None
        self.timeout = map_timeout(params)
        self.pub = rospy.Publisher(topics.PLAN_REQUEST, PlanRequest, queue_size=1, latch=True)

    def wait_for_map(self) -> OccupancyGrid | None:
        """The first /map within ``timeout`` wall seconds (None on shutdown); :class:`NodeError` after it."""
        rospy.loginfo('Manager: %d waypoints; waiting for %s (at most %.0f s)', len(self.waypoints), topics.MAP,
                      self.timeout)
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
        request = PlanRequest(q=[UAVPose(position=Point(*p[:3]), yaw=p[3]) for p in self.waypoints.tolist()],
                              steadyTime=self.steady.tolist(), map=grid)
        self.pub.publish(request)
        rospy.loginfo('Manager: plan request sent (%d poses)', len(self.waypoints))
        rospy.spin()
