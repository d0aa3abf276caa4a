"""mission_monitor: watches the mission live and evaluates it (quad_control.evaluation.mission) once the UAV is
at rest after its motors went off, or after a fault.

Publishes the result on /mission/result (std_msgs/String, JSON, latched) and writes it to
``~output_dir``/evaluation.json: the figures, ``completed`` and the ``reasons`` it is not. With ``~exit_on_done``
it then ends the launch: a completed mission asks roslaunch to shut down (SIGINT, as Ctrl-C; no node reports
a death), any other ends this node with exit status :data:`EXIT_NOT_COMPLETED` (required in main.launch, so the
launch ends, and ``script/launch_checked`` exits with that status).

Parameters: ``~exit_on_done`` (false), ``~output_dir`` (''), ``~max_sim_time`` (900 s of simulated time from the
first desired point, then the mission counts as not landed), and the criteria of
:class:`quad_control.evaluation.mission.MissionCriteria` under their names: ``~waypoint_tolerance`` (0.1 m),
``~landing_tolerance`` (0.05 m), ``~rest_speed`` (0.02 m/s), ``~rest_duration`` (0.5 s), ``~rest_timeout``
(15 s after motors off or a fault; a fault also bounds the wait by as many wall seconds, in case the
simulation stopped; a fault the flight goes on after, :data:`FLIGHT_GOES_ON`, waits for the motors off),
``~contact_height`` (0.04 m), ``~contact_window``, ``~arrival_tolerance``.

Progress: every 10 s of simulated time one INFO line ``t=..s phase=.. error=..cm (max ..cm) rtf=..``
(:mod:`quad_control.evaluation.progress`), and a warning when ``~rtf`` (the simulator's asked real-time factor,
main.launch passes it; 0 = as fast as possible, never warned) is not held: below 90 % of it over those 10 s.

Goals during the flight: every /planRequest replaces the waypoints the flight is evaluated against (a goal from
the Manager starts at the desired point and ends at the goal, so "every waypoint reached in order" and the
landing error refer to the latest plan; the errors and collisions cover the whole flight).
"""
from __future__ import annotations

import argparse
import json
import os
import threading
import time
from dataclasses import dataclass

import numpy as np
import rospy
from std_msgs.msg import String

from quad_control.config import Config, param
from quad_control.control.flight import Phase
from quad_control.evaluation.progress import ProgressTracker
from quad_control.evaluation.mission import (FlightLog, MissionCriteria, Reason, evaluate, failed_result,
                                             rest_time)
from quad_control.frames import yaw_from_quaternion
from quad_control.msg import PlanRequest
from quad_control.ros import topics
from quad_control.ros.wire.batching import DEFAULT_BUFF_SIZE, Batched
from quad_control.ros.wire.clock import read_clock_in_batches
from quad_control.ros.node import NodeError, request_launch_shutdown
from quad_control.ros.params import ParameterError, load_config
from quad_control.ros.wire.raw_odometry import RawOdometry, odometry_poses, odometry_values

EXIT_NOT_COMPLETED = 3
"""Exit status of the monitor (and of script/launch_checked) with exit_on_done when the mission failed."""

_POLL = 0.05  # s, wall: this node has no 1 kHz clock

FLIGHT_GOES_ON = ('lidar_failed',)
"""Fault keywords after which the controller still flies (docs/ROS_API.md, Simulator LIDAR)."""


def _poses(raws: list) -> np.ndarray:
    """(N, 5) stamp, x, y, z, yaw of serialized odometry messages (world NED)."""
    rows = odometry_poses(raws)
    yaw = yaw_from_quaternion(rows[:, 4], rows[:, 5], rows[:, 6], rows[:, 7])
    return np.column_stack([rows[:, :4], yaw])


@dataclass(frozen=True)
class MonitorOptions(Config):
    """The monitor's private parameters besides the :class:`MissionCriteria`."""

    exit_on_done: bool = param(False, doc='End the launch once the mission is evaluated (roslaunch shuts down '
                                          'as on Ctrl-C when completed; exit status 3 otherwise).')
    output_dir: str = param('', doc='Folder where evaluation.json is written; empty = none.')
    max_sim_time: float = param(900.0, gt=0, unit='s', doc='Longest mission evaluated (simulated time).')
    rtf: float = param(0.0, ge=0, doc='The real-time factor asked of the simulator (0: as fast as possible); '
                                      'the progress line warns when an asked rtf is not held.')


class MissionMonitorNode:
    """Collects the flight, decides when it has ended, evaluates it and publishes the result."""

    def __init__(self, options: argparse.Namespace | None = None):
        read_clock_in_batches()  # this node needs no 1 kHz clock: see quad_control.ros.wire.clock
        try:
            self.criteria = load_config(MissionCriteria, extra=[MonitorOptions])
            options_ = load_config(MonitorOptions, extra=[MissionCriteria])
        except ParameterError as err:
            raise NodeError(str(err)) from None
        self.exit_on_done = options_.exit_on_done
        self.output_dir = options_.output_dir
        self.max_sim_time = options_.max_sim_time
        try:
            self.progress = ProgressTracker(options_.rtf)
        except ValueError as err:
            raise NodeError(f'parameter ~rtf: {err}') from None
        self._progress_seen = (0, 0)  # odometry and references handed to the tracker
        self.phase = ''
        if self.output_dir and not os.path.isdir(self.output_dir):
            try:
                os.makedirs(self.output_dir, exist_ok=True)
            except OSError as err:
                raise NodeError(f'~output_dir {self.output_dir}: {err}') from None
        self.exit_status = 0
        self.lock = threading.Lock()
        self.odom, self.reference, self.collisions, self.faults = [], [], [], []
        self.waypoints = None
        self.wall_start = None
        self.last_reference_wall = -float('inf')
        self.sim_start = 0.0
        self.motors_off_wall = None  # wall time the controller said motors off (None: flying or not yet)
        self.fault_wall = None
        self.fault_since = float('nan')
        self.result = None
        self.result_pub = rospy.Publisher(topics.MISSION_RESULT, String, queue_size=1, latch=True)
        # 1 kHz streams: keep the bytes, decode once at the end (the lockstep loop shares these 2 cores).
        rospy.Subscriber(topics.REFERENCE, RawOdometry, Batched(self.on_reference), queue_size=None,
                         buff_size=DEFAULT_BUFF_SIZE)
        rospy.Subscriber(topics.COLLISION, String, self.on_collision, queue_size=100)
        rospy.Subscriber(topics.FAULT, String, self.on_fault, queue_size=100)
        rospy.Subscriber(topics.PLAN_REQUEST, PlanRequest, self.on_request, queue_size=1)
        rospy.Subscriber(topics.CONTROLLER_STATE, String, self.on_state, queue_size=10)
        # The odometry last: the simulator holds t = 0 until this node is connected on every topic it subscribes
        # to, and takes the odometry subscription as the sign that the others exist (quad_control.ros.graph).
        rospy.Subscriber(topics.ODOMETRY_NED, RawOdometry, Batched(self.on_odom), queue_size=None,
                         buff_size=DEFAULT_BUFF_SIZE)

    # ---- inputs ------------------------------------------------------------------------------------------

    def on_odom(self, msg):
        self.odom.append(msg.raw)

    def on_reference(self, msg):
        now = time.monotonic()
        if self.wall_start is None:
            self.wall_start = now
            self.sim_start = self.sim_time()
        self.reference.append(msg.raw)
        self.last_reference_wall = now

    def on_collision(self, msg):
        self.collisions.append((self.sim_time(), msg.data))
        rospy.logwarn('mission: collision with %s', msg.data)

    def on_fault(self, msg):
        self.faults.append((self.sim_time(), msg.data))
        rospy.logerr('mission: fault: %s', msg.data)
        # A fault the flight goes on after (the controller still flies, e.g. a lost LIDAR: the Explorer lands in
        # place) fails the mission but ends it as usual, at rest after the motors went off.
        if self.fault_wall is None and not msg.data.startswith(FLIGHT_GOES_ON):
            self.fault_wall = time.monotonic()
            self.fault_since = self.faults[-1][0]

    def on_request(self, msg):
        self.waypoints = np.array([(q.position.x, q.position.y, q.position.z, q.yaw) for q in msg.q])

    def on_state(self, msg):
        self.phase = msg.data
        if msg.data == Phase.MOTORS_OFF.value:
            if self.reference and self.motors_off_wall is None:
                self.motors_off_wall = time.monotonic()
        else:
            self.motors_off_wall = None  # flying again (a new trajectory)

    # ---- time --------------------------------------------------------------------------------------------

    def sim_time(self) -> float:
        """Stamp of the last odometry [s]: this node runs without a 1 kHz /clock (see main.launch)."""
        if not self.odom:
            return 0.0
        secs, nsecs, _, _ = odometry_values(self.odom[-1])
        return secs + 1e-9 * nsecs

    def _last_reference_time(self) -> float:
        secs, nsecs, _, _ = odometry_values(self.reference[-1])
        return secs + 1e-9 * nsecs

    def _references_settled(self, quiet=0.3, least=0.5) -> bool:
        """The phase comes on its own connection and the references are read in batches: they count as all in
        once none came for ``quiet`` s, at least ``least`` s after motors off (wall), so that every run
        evaluates the same samples however loaded the machine is."""
        now = time.monotonic()
        return now - self.motors_off_wall >= least and now - self.last_reference_wall >= quiet

    def _at_rest_since(self, since: float) -> bool:
        """Whether the odometry shows the vehicle at rest (MissionCriteria) since sim time ``since``."""
        c = self.criteria
        raws = self.odom[-int(1000 * (c.rest_duration + 0.2)) - 2:]  # 1 kHz: the last rest_duration is enough
        if len(raws) < 2:
            return False
        poses = _poses(raws)
        return np.isfinite(rest_time(poses[:, 0], poses[:, 1:4], since, c.rest_speed, c.rest_duration))

    def _ended(self) -> tuple[bool, float]:
        """(the flight is over, the simulated time it ended: motors off or the first fault; NaN if neither)."""
        c = self.criteria
        now = self.sim_time()
        if self.motors_off_wall is not None and self.fault_wall is None:
            if not self._references_settled():
                return False, float('nan')
            off = self._last_reference_time()
            return self._at_rest_since(off) or now >= off + c.rest_timeout, off
        if self.fault_wall is not None:
            since = self.fault_since
            off = self._last_reference_time() if self.motors_off_wall is not None else float('nan')
            wall_bound = time.monotonic() - self.fault_wall >= c.rest_timeout
            return self._at_rest_since(since) or now >= since + c.rest_timeout or wall_bound, off
        return False, float('nan')

    # ---- the end -----------------------------------------------------------------------------------------

    def spin(self):
        while not rospy.is_shutdown() and self.result is None:
            ended, motors_off = self._ended()
            if ended:
                self.finish(motors_off=motors_off)
            elif self.reference and self.sim_time() - self.sim_start > self.max_sim_time:
                rospy.logerr('mission: not landed after %.0f s of simulated time', self.max_sim_time)
                self.finish(time_limit=self.max_sim_time)
            else:
                self.report_progress()
            time.sleep(_POLL)
        if self.result is not None and self.exit_on_done:
            self.end_launch()
            return
        rospy.spin()

    def report_progress(self) -> None:
        """The progress line (and the rtf warning) when 10 s of simulated time passed since the last one."""
        if not self.odom:
            return
        seen_odom, seen_ref = self._progress_seen
        odom, ref = self.odom[seen_odom:], self.reference[seen_ref:]  # the lists only grow
        self._progress_seen = (seen_odom + len(odom), seen_ref + len(ref))
        self.progress.add(_poses(odom)[:, :4] if odom else np.empty((0, 4)),
                          _poses(ref)[:, :4] if ref else np.empty((0, 4)))
        line = self.progress.due(self.sim_time(), time.monotonic(), self.phase or 'waiting')
        if line is None:
            return
        rospy.loginfo('mission: %s', line.text())
        if line.slow:
            rospy.logwarn('mission: %s', line.warning())

    def finish(self, motors_off=float('nan'), time_limit=float('nan')):
        wall = time.monotonic() - self.wall_start if self.wall_start else float('nan')
        try:
            # Snapshots: the subscriber threads keep appending while this runs.
            odom, ref = _poses(list(self.odom)), _poses(list(self.reference))
            log = FlightLog(odom_t=odom[:, 0], odom_position=odom[:, 1:4], odom_yaw=odom[:, 4],
                            desired_t=ref[:, 0], desired_position=ref[:, 1:4], desired_yaw=ref[:, 4],
                            waypoints=self.waypoints if self.waypoints is not None else ref[[0, -1], 1:5],
                            collision_t=np.array([c[0] for c in self.collisions]),
                            collision_bodies=tuple(c[1] for c in self.collisions), wall_duration=wall,
                            motors_off_t=motors_off, faults=tuple(self.faults), time_limit=time_limit)
            evaluation = evaluate(log, self.criteria)
            result = evaluation.as_dict()
            summary = evaluation.table()
        except (ValueError, IndexError) as err:
            result = failed_result(Reason.EVALUATION_FAILED, str(err))
            result['faults'] = [text for _, text in self.faults]
            result['reasons'] = [*result['faults'], *result['reasons']]
            summary = '\n'.join(result['reasons'])
        if np.isfinite(time_limit):
            result['time_limit'] = time_limit
        (rospy.loginfo if result['completed'] else rospy.logerr)(
            'mission %s:\n%s', 'completed' if result['completed'] else 'NOT completed', summary)
        self.result_pub.publish(String(data=json.dumps(result)))
        if self.output_dir:
            path = os.path.join(self.output_dir, 'evaluation.json')
            with open(path + '.tmp', 'w') as stream:
                json.dump(result, stream, indent=2)
            os.replace(path + '.tmp', path)
        self.result = result

    def end_launch(self):
        """exit_on_done: end the launch, cleanly when completed, with a non-zero status otherwise."""
        # Give the recorder a moment to store the latched result before the launch is torn down.
        time.sleep(1.0)
        if self.result['completed']:
            if request_launch_shutdown():
                rospy.loginfo('mission: done; asking roslaunch to shut down')
                rospy.spin()  # roslaunch stops this node too, after the others
                return
            rospy.signal_shutdown('mission done')
            return
        self.exit_status = EXIT_NOT_COMPLETED
        rospy.logerr('mission: not completed (%s); ending the launch with exit status %d',
                     '; '.join(self.result['reasons']), EXIT_NOT_COMPLETED)
        rospy.signal_shutdown('mission not completed')
