"""Explorer node: fly to a goal in a world mapped in flight, replanning as the map grows.

Subscribes /map (the OctoMapper's), /hummingbird/odometryNED (in batches), /trajectory, /planStatus and
/hummingbird/controller_state; publishes /planRequest (latched) and /explorer/status (latched, one line per
event). Parameters: :class:`quad_control.planning.exploration.ExplorerConfig`.

Policy (docs/ROS_API.md, Explorer): the planner plans over the current map with unknown cells as free
(``unknownIsOccupied`` false in its parameters: the route may cross unexplored space); at every map update the
trajectory's remaining samples are checked (:func:`quad_control.planning.validity.check_remaining`): clearance
from occupied cells everywhere, and unknown counts as occupied within ``near_distance`` ahead of the UAV. An
unsafe remainder gets a new plan from the UAV's current pose through the waypoints not reached yet; the
controller takes the new trajectory over without a jump (its blend). A refused plan is retried at the next map
update. Bounded: at most ``replan_budget`` replans and ``plan_retries`` refusals in a row; beyond, the
exploration fails: the status says why, the UAV is sent down where it is, and the node's exit status is 3.
The same failure ends a flight whose map stops growing: a ``lidar_failed`` fault on /hummingbird/fault, or no
/map for ``map_stale_time`` of simulated time once airborne (the LIDAR or the OctoMapper stopped), since the
remaining trajectory can no longer be checked against what lies ahead.
"""
from __future__ import annotations

import argparse
import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import Point
from nav_msgs.msg import OccupancyGrid
from std_msgs.msg import String

from quad_control.frames import yaw_from_quaternion
from quad_control.mapping.occupancy import OccupancyMap
from quad_control.msg import PlanRequest, UAVPose
from quad_control.planning.exploration import (ExplorerConfig, ReplanBudget, landing_in_place, mission_waypoints,
                                               passed, replan_request)
from quad_control.planning.validity import ClearanceField, check_remaining, progress_index
from quad_control.ros import topics
from quad_control.ros.map_msgs import occupancy_from_msg, occupancy_to_msg
from quad_control.ros.node import NodeError
from quad_control.ros.params import ParameterError, load_config
from quad_control.ros.wire.batching import DEFAULT_BUFF_SIZE, Batched
from quad_control.ros.wire.clock import read_clock_in_batches
from quad_control.ros.wire.fast_trajectory import FastTrajectory
from quad_control.ros.wire.raw_odometry import RawOdometry, odometry_values

FAILED_EXIT = 3


class ExplorerNode:
    """The replanning loop of the module docstring."""

    def __init__(self, options: argparse.Namespace | None = None) -> None:
        read_clock_in_batches()
        try:
            self.config = load_config(ExplorerConfig)
        except ParameterError as err:
            raise NodeError(str(err)) from None
        cfg = self.config
        self.lock = threading.Lock()
        self.budget = ReplanBudget(cfg.replan_budget, cfg.plan_retries)
        self.exit_status = 0
        self.waypoints: np.ndarray | None = None  # (3, 4) NED after the start
        self.next_wp = 0
        self.pose: np.ndarray | None = None  # (x, y, z, yaw) NED, the newest odometry
        self.stamp = 0.0  # [s] simulated, of that odometry
        self.grid: OccupancyMap | None = None
        self.positions: np.ndarray | None = None  # the trajectory being flown
        self.cumulative: np.ndarray | None = None
        self.started = 0.0  # [s] simulated, when it arrived
        self.pending = False  # a request awaits its answer
        self.retry = False  # the last request was refused: send again at the next map update
        self.done = False
        self.requests = 0
        self.request_wall = 0.0
        self.latencies: list[float] = []
        self.flying = False
        self.map_stamp = 0.0  # [s] simulated, the odometry's time when the newest /map arrived
        self.request_pub = rospy.Publisher(topics.PLAN_REQUEST, PlanRequest, queue_size=1, latch=True)
        self.status_pub = rospy.Publisher(topics.EXPLORER_STATUS, String, queue_size=10, latch=True)
        rospy.Subscriber(topics.MAP, OccupancyGrid, self.on_map, queue_size=1, buff_size=DEFAULT_BUFF_SIZE)
        rospy.Subscriber(topics.TRAJECTORY, FastTrajectory, self.on_trajectory, queue_size=1,
                         buff_size=DEFAULT_BUFF_SIZE)
        rospy.Subscriber(topics.PLAN_STATUS, String, self.on_status, queue_size=10)
        rospy.Subscriber(topics.CONTROLLER_STATE, String, self.on_state, queue_size=10)
        rospy.Subscriber(topics.FAULT, String, self.on_fault, queue_size=10)
        rospy.Subscriber(topics.ODOMETRY_NED, RawOdometry, Batched(self.on_odom), queue_size=None,
                         buff_size=DEFAULT_BUFF_SIZE)
        self.report(f'exploring to NED ({cfg.goal_x}, {cfg.goal_y}, {cfg.goal_z}), yaw {cfg.goal_yaw}; '
                    f'waiting for {topics.MAP} and odometry')

    # ----------------------------------------------------------------- inputs
    def on_odom(self, msg: RawOdometry) -> None:
        secs, nsecs, pose, _ = odometry_values(msg.raw)
        x, y, z, qx, qy, qz, qw = pose
        with self.lock:
            self.pose = np.array([x, y, z, yaw_from_quaternion(qx, qy, qz, qw)])
            self.stamp = secs + 1e-9 * nsecs
            if self.waypoints is not None:
                self.next_wp = passed(self.waypoints, self.next_wp, self.pose[:3], self.config.reached_tolerance)
            stale = self.stamp - self.map_stamp
            if self.flying and not self.done and stale > self.config.map_stale_time:
                self.fail(f'no {topics.MAP} for {stale:.1f} s of simulated time (map_stale_time '
                          f'{self.config.map_stale_time:g} s): the LIDAR or the OctoMapper stopped')

    def on_map(self, msg: OccupancyGrid) -> None:
        grid = occupancy_from_msg(msg)
        if grid is None:
            return
        with self.lock:
            self.grid = grid
            self.map_stamp = self.stamp
            if self.done or self.pose is None:
                return
            if self.waypoints is None:
                self.waypoints = mission_waypoints(self.config, self.pose)
                self.send(*replan_request(self.waypoints, 0, self.pose, self.config.steady_time), 'first plan')
            elif self.retry and not self.pending:
                self.replan('retry after a refused plan')
            elif self.positions is not None and not self.pending:
                self.check()

    def on_trajectory(self, msg: FastTrajectory) -> None:
        arrays = msg.arrays
        with self.lock:
            self.positions = np.asarray(arrays.position, dtype=float)
            self.cumulative = np.cumsum(arrays.dt)
            self.started = self.stamp
            if self.pending:
                self.latencies.append(time.monotonic() - self.request_wall)
            self.pending = False
            self.retry = False
            self.budget.accepted()

    def on_status(self, msg: String) -> None:
        with self.lock:
            if not self.pending:
                return
            if msg.data.startswith('refused'):
                self.pending = False
                self.budget.refused()
                self.report(f'plan refused: {msg.data}')
                if not self.fail_if_exhausted():
                    self.retry = True

    def on_fault(self, msg: String) -> None:
        if msg.data.startswith('lidar_failed'):
            with self.lock:
                if not self.done and self.pose is not None:
                    self.fail(f'the map cannot grow any more ({msg.data})')

    def on_state(self, msg: String) -> None:
        with self.lock:
            if msg.data in ('tracking', 'landing'):
                self.flying = True
            elif msg.data == 'motors_off' and self.flying and not self.done:
                self.done = True
                goal = np.array([self.config.goal_x, self.config.goal_y])
                off = float(np.linalg.norm(self.pose[:2] - goal)) if self.pose is not None else float('nan')
                self.report(f'landed {off:.3f} m from the goal after {self.budget.used} replans; plan latency '
                            f'{self.latency_text()}')

    # ----------------------------------------------------------------- decisions (under the lock)
    def check(self) -> None:
        index = progress_index(self.cumulative, self.stamp - self.started)
        verdict = check_remaining(self.positions, index, ClearanceField(self.grid), self.config.clearance,
                                  self.config.near_distance, uav=self.pose[:3])
        if not verdict.safe:
            self.replan(f'remaining trajectory unsafe: {verdict.describe(self.positions)}')

    def replan(self, why: str) -> None:
        self.budget.replan()
        if self.fail_if_exhausted():
            return
        poses, steady = replan_request(self.waypoints, self.next_wp, self.pose, self.config.steady_time)
        self.send(poses, steady, f'replan {self.budget.used} ({why})')

    def fail_if_exhausted(self) -> bool:
        reason = self.budget.exhausted()
        if reason is None:
            return False
        self.fail(reason)
        return True

    def fail(self, reason: str) -> None:
        self.done = True
        self.exit_status = FAILED_EXIT
        self.report(f'failed: {reason}; landing where the UAV is, NED {np.round(self.pose[:3], 2).tolist()}',
                    error=True)
        if self.grid is not None:
            self.send(*landing_in_place(self.pose, self.config.landing_z), 'landing in place')

    def send(self, poses: np.ndarray, steady: np.ndarray, why: str) -> None:
        # The current map travels with the request.
        request = PlanRequest(q=[UAVPose(position=Point(*p[:3]), yaw=p[3]) for p in poses.tolist()],
                              steadyTime=steady.tolist(), map=occupancy_to_msg(self.grid, 'world'))
        self.pending = not self.done
        self.retry = False
        self.requests += 1
        self.request_wall = time.monotonic()
        self.request_pub.publish(request)
        self.report(f'{why}: {len(poses)} poses from NED {np.round(poses[0, :3], 2).tolist()}')

    def latency_text(self) -> str:
        if not self.latencies:
            return 'none measured'
        return (f'{1e3 * float(np.median(self.latencies)):.0f} ms median, {1e3 * max(self.latencies):.0f} ms max '
                f'over {len(self.latencies)} plans')

    def report(self, text: str, error: bool = False) -> None:
        (rospy.logerr if error else rospy.loginfo)('Explorer: %s', text)
        self.status_pub.publish(String(data=text))

    def spin(self) -> None:
        deadline = time.monotonic() + self.config.map_timeout
        while not rospy.is_shutdown():
            with self.lock:
                started = self.waypoints is not None
            if not started and time.monotonic() > deadline:
                raise NodeError(f'no {topics.MAP} with odometry within ~map_timeout = {self.config.map_timeout} s: '
                                f'is the OctoMapper running, and the LIDAR on?')
            time.sleep(0.1)
