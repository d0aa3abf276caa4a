"""APPlanner2D node (chapter 2): /planRequest -> /trajectory (+ /debugPath, /debugPathPoints, /planStatus).

Private parameters: the fields of :class:`~quad_control.planning.config.PlannerConfig` (table 2.1 plus maxAcc,
minClearance, maxSteps, maxPlanTime, clearanceMargin, maxAltitude, maxPoints, unknownIsOccupied) and ``eta``
(sets etaObst and etaWall). A parameter of the wrong type, with a bad value, or with an unknown name ends the
node with one FATAL line naming it (exit status 1): a typo must not leave a default in force. The clearance
bound uses the vehicle's radius from the URDF (:attr:`quad_control.vehicle.VehicleModel.radius`).

Each request is planned in the subscriber callback as soon as it arrives; a refused or failed request is logged
with its reason and published on /planStatus ("refused: <status>: <reason>"), and the node keeps serving.
"""
from __future__ import annotations

import argparse
import threading
import time

import rospy
from std_msgs.msg import String

from quad_control.msg import Trajectory
from quad_control.planning.config import ConfigError, PlannerConfig
from quad_control.planning.planner import APPlanner2D
from quad_control.ros import topics
from quad_control.ros.wire.clock import read_clock_in_batches
from quad_control.ros.node import NodeError
from quad_control.ros.params import load_config
from quad_control.ros.plan_msgs import FastPlanRequest, PackedPath, PackedPoseArray, PackedTrajectory
from quad_control.vehicle import VehicleModelError, load_vehicle

FRAME = 'worldNED'


def planner_config() -> PlannerConfig:
    """The planner's configuration from its private parameters; :class:`NodeError` names a bad or unknown one
    (with the closest valid name), as quad_control.config does for every node."""
    try:
        return load_config(PlannerConfig, '~')
    except ConfigError as err:
        raise NodeError(str(err)) from None


class PlannerNode:
    """Serves /planRequest with an :class:`APPlanner2D` (one plan at a time, in arrival order).

    Planning happens in the request callback. The original polled at ``rate`` Hz; a simulated-time rospy.Rate
    would wake at every 1 kHz /clock tick for nothing, so the node just spins (``rate`` is kept, unused).
    """

    def _make_outputs(self) -> None:
        """The lock serialising the plans and the publishers of /trajectory, /planStatus and the debug paths."""
        self.lock = threading.Lock()
        self.trajectory_pub = rospy.Publisher(topics.TRAJECTORY, Trajectory, queue_size=1, latch=True)
        self.status_pub = rospy.Publisher(topics.PLAN_STATUS, String, queue_size=10, latch=True)
        self.path_pub = self.points_pub = None
        if self.config.showPath:
            from nav_msgs.msg import Path
            self.path_pub = rospy.Publisher(topics.DEBUG_PATH, Path, queue_size=1, latch=True)
        if self.config.showPathPoints:
            from geometry_msgs.msg import PoseArray
            self.points_pub = rospy.Publisher(topics.DEBUG_PATH_POINTS, PoseArray, queue_size=1, latch=True)

    def __init__(self, options: argparse.Namespace | None = None) -> None:
        read_clock_in_batches()  # this node needs no 1 kHz clock: see quad_control.ros.wire.clock
        self.config = planner_config()
        try:
            radius = load_vehicle().radius
        except VehicleModelError as err:
            raise NodeError(f'cannot read the vehicle radius: {err}') from None
        self.planner = APPlanner2D(self.config, vehicle_radius=radius)
        self._make_outputs()
        rospy.Subscriber(topics.PLAN_REQUEST, FastPlanRequest, self.on_request, queue_size=10)
        rospy.loginfo('APPlanner2D: clearance bound %.3f m (vehicle radius %.3f m + clearanceMargin %s m); '
                      'waiting for %s', self.planner.clearance_bound, radius, self.config.clearanceMargin,
                      topics.PLAN_REQUEST)

    def on_request(self, msg: FastPlanRequest) -> None:
        with self.lock:  # one plan at a time; requests queue in order
            if msg.error:
                self.report(f'refused: bad request: {msg.error}', error=True)
                return
            cpu = time.thread_time()
            try:
                result = self.planner.plan(msg.waypoints, msg.steady, msg.occupancy)
            except Exception as err:  # noqa: BLE001 - a planner bug must not take the node down
                self.report(f'refused: internal error while planning: {type(err).__name__}: {err}', error=True)
                return
            cpu = time.thread_time() - cpu
            if not result.ok:
                self.report(f'refused: {result.status.value}: {result.reason}', error=True)
                return
            stamp = rospy.Time.now()
            self.trajectory_pub.publish(PackedTrajectory(result.trajectory))
            if self.path_pub:
                self.path_pub.publish(PackedPath(result.trajectory, FRAME, stamp))
            if self.points_pub:
                self.points_pub.publish(PackedPoseArray(result.trajectory, FRAME, stamp))
            self.report(f'{result.status.value}: {result.reason}; planned in {1e3 * result.plan_time:.1f} ms '
                        f'({1e3 * cpu:.1f} ms CPU)')

    def report(self, text: str, error: bool = False) -> None:
        (rospy.logerr if error else rospy.loginfo)('APPlanner2D: %s', text)
        self.status_pub.publish(String(data=text))
