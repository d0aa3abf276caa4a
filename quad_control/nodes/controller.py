"""The Controller and PController nodes: a thin ROS adapter around :class:`~quad_control.control.tick.ControlTick`.

Lockstep with the simulator: every /hummingbird/odometryNED message is answered at once by one
/hummingbird/command/wrenchNED command, computed in the callback with the message's stamp as the time (sim time,
1 kHz). The flight phases (waiting, tracking, hovering, landing, motors_off) are published on
/hummingbird/controller_state (std_msgs/String, latched, on change); the desired point on /plotTrajectory and
/trajectoryPoint (quad_control/TrajectoryPoint, when ``plotTrajectory``) and /hummingbird/reference
(nav_msgs/Odometry as the simulator's odometry: desired position and level attitude with the desired yaw in
worldNED, twist.linear = the desired velocity in that desired body frame FRD, twist.angular = (0, 0, yaw
rate)). A wall-clock watchdog thread sends the failsafe command when odometry stops for ``odom_timeout``
seconds while flying. Topics and parameters: docs/ROS_API.md.

Parameters: the private parameters of table 3.1 and :class:`~quad_control.control.config.ControllerConfig`;
the hierarchical node reads ``~hierarchical/<name>`` in preference to ``~<name>`` (its gains are
accelerations per unit error, the passivity-based ones forces), so one YAML configures both.

The wire (quad_control.ros.wire): odometry decoded from its bytes, trajectories with one ``frombuffer``, the
1 kHz outputs published synchronously, no /clock subscription (rospy's time is set from the odometry's stamp
before logging). Shutdown: :meth:`ControllerNode.shutdown` (rospy's first shutdown hook) stops every output
before rospy closes the topics, so no callback publishes to a closed topic.
"""
from __future__ import annotations

import dataclasses
import math
import struct
import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import Wrench
from std_msgs.msg import String

from quad_control.control.config import ControllerConfig, controller_model
from quad_control.control.flight import Phase, TrajectoryError
from quad_control.control.hierarchical import Controller
from quad_control.control.passivity import PController
from quad_control.control.tick import ControlTick, Notice, TickOutput
from quad_control.msg import TrajectoryPoint
from quad_control.ros import topics
from quad_control.ros.node import NodeError
from quad_control.ros.odometry import BASE_NED_FRAME, WORLD_NED_FRAME, new_odometry
from quad_control.ros.params import ParameterError, explicitly_set, load_config
from quad_control.ros.wire.clock import drop_clock, set_time
from quad_control.ros.wire.fast_trajectory import FastTrajectory
from quad_control.ros.wire.publishers import synchronous_publisher
from quad_control.ros.wire.raw_odometry import RawOdometry, odometry_state

CONTROLLERS = {'hierarchical': Controller, 'passivity': PController}
WATCHDOG_PERIOD = 0.05
"""Wall-clock period [s] of the failsafe watchdog (and of the safe command while odometry is missing)."""


def read_config(kind: str):
    """ControllerConfig and the controller's model from the private parameters (see the module docstring)."""
    config = load_config(ControllerConfig, '~')
    explicit = explicitly_set('~')
    if kind == 'hierarchical' and rospy.has_param('~hierarchical'):
        overrides = load_config(ControllerConfig, '~hierarchical/')
        names = explicitly_set('~hierarchical')
        config = dataclasses.replace(config, **{n: getattr(overrides, n) for n in names
                                               if n in ControllerConfig.__dataclass_fields__})
        explicit |= names
    return config, controller_model(config, explicit)


def answer_odometry(tick: ControlTick, raw: bytes, wall: float) -> tuple[int, int, TickOutput]:
    """The node's whole work for one serialized odometry but the publishing: ``(secs, nsecs, output)``.

    Raises struct.error or ValueError for an odometry that cannot be used (the caller sends the safe command).
    """
    secs, nsecs, state = odometry_state(raw)
    return secs, nsecs, tick.step(state, secs + 1e-9 * nsecs, wall)


class ControllerNode:
    """Subscribes odometry and trajectories, answers each odometry with a wrench command.

    Parameters
    ----------
    kind : 'hierarchical' (script/Controller) or 'passivity' (script/PController).
    """

    def __init__(self, kind: str):
        # Its time is the stamp of the odometry it answers: /clock would only wake it a second time per step.
        drop_clock()
        try:
            self.config, model = read_config(kind)
            controller = CONTROLLERS[kind](self.config, model)
            self.tick = ControlTick(controller, self.config, model)  # refuses a vehicle without landing feet
        except (ParameterError, ValueError) as err:
            raise NodeError(f'bad configuration: {err}') from None
        self.lock = threading.Lock()
        self._closed = False
        self._stop = threading.Event()
        self._stamp = (0, 0)  # of the last odometry, for the stamps of the log
        self._wrench = Wrench()
        self._point = TrajectoryPoint()
        self._reference = new_odometry(WORLD_NED_FRAME, BASE_NED_FRAME)
        self.command_pub = synchronous_publisher(topics.WRENCH_NED, Wrench)
        self.state_pub = rospy.Publisher(topics.CONTROLLER_STATE, String, queue_size=1, latch=True)
        self.reference_pub = synchronous_publisher(topics.REFERENCE, type(self._reference))
        self.plot_pubs = [synchronous_publisher(name, TrajectoryPoint)
                          for name in (topics.PLOT_TRAJECTORY, topics.TRAJECTORY_POINT)] \
            if self.config.plotTrajectory else []
        self._publish_phase(self.tick.phase)
        self._subs = [rospy.Subscriber(topics.TRAJECTORY, FastTrajectory, self.on_trajectory, queue_size=1),
                      rospy.Subscriber(topics.ODOMETRY_NED, RawOdometry, self.on_odometry, queue_size=10,
                                       tcp_nodelay=True)]
        rospy.loginfo('%s: %s controller, model mass %.4f kg, inertia diag %s kg m^2, landing %s',
                      rospy.get_name(), kind, model.mass, np.round(np.diag(model.inertia), 6).tolist(),
                      self.config.landing)
        self._watchdog = threading.Thread(target=self._watch, name='odometry-watchdog', daemon=True)
        self._watchdog.start()

    def shutdown(self) -> None:
        """Stop every output (rospy's shutdown hook, before it closes the topics)."""
        self._stop.set()
        with self.lock:
            self._closed = True

    # ---- callbacks ---------------------------------------------------------------------------------------

    def _sync_time(self) -> None:
        """rospy's time := the last odometry's stamp (this node dropped /clock), before logging."""
        set_time(*self._stamp)

    def on_trajectory(self, msg: FastTrajectory) -> None:
        self._sync_time()
        trajectory = msg.arrays
        try:
            with self.lock:
                self.tick.set_trajectory(trajectory)
        except TrajectoryError as err:
            rospy.logerr('%s: %s; keeping the current one', rospy.get_name(), err)
            return
        rospy.loginfo('%s: trajectory of %d points over %.2f s received', rospy.get_name(), len(trajectory),
                      trajectory.duration)

    def on_odometry(self, msg: RawOdometry) -> None:
        wall = time.monotonic()
        with self.lock:
            if self._closed:
                return
            try:
                secs, nsecs, out = answer_odometry(self.tick, msg.raw, wall)
            except (ValueError, struct.error) as err:
                self._sync_time()
                rospy.logerr_throttle(1.0, f'{rospy.get_name()}: odometry refused: {err}')
                self._send(self.tick.safe_command())
                return
            self._stamp = (secs, nsecs)
            if out.notice is Notice.RESUMED:
                self._sync_time()
                rospy.loginfo('%s: odometry is back, control resumed', rospy.get_name())
            self._send(out)
            if out.reference is not None:
                self._publish_reference(rospy.Time(secs, nsecs), out)
            if out.phase_changed:
                self._publish_phase(out.phase)

    # ---- outputs -----------------------------------------------------------------------------------------

    def _send(self, out: TickOutput) -> None:
        w = self._wrench
        w.force.z = float(out.thrust)
        w.torque.x, w.torque.y, w.torque.z = (float(v) for v in out.torque)
        self.command_pub.publish(w)

    def _publish_reference(self, stamp: rospy.Time, out: TickOutput) -> None:
        ref = out.reference
        odom = self._reference
        odom.header.stamp = stamp
        pose = odom.pose.pose
        pose.position.x, pose.position.y, pose.position.z = (float(v) for v in ref.position)
        cy, sy = math.cos(ref.yaw), math.sin(ref.yaw)
        pose.orientation.z, pose.orientation.w = math.sin(0.5 * ref.yaw), math.cos(0.5 * ref.yaw)
        vx, vy, vz = (float(v) for v in ref.velocity)
        lin = odom.twist.twist.linear
        # nav_msgs/Odometry's twist is in the child frame: the level body frame with the desired heading.
        lin.x, lin.y, lin.z = cy * vx + sy * vy, -sy * vx + cy * vy, vz
        odom.twist.twist.angular.z = float(ref.yaw_rate)
        self.reference_pub.publish(odom)
        if any(pub.get_num_connections() for pub in self.plot_pubs):  # filled only for a listener
            p = self._point
            p.p.position.x, p.p.position.y, p.p.position.z = pose.position.x, pose.position.y, pose.position.z
            p.p.yaw = float(ref.yaw)
            p.v.linear.x, p.v.linear.y, p.v.linear.z = vx, vy, vz
            p.v.angular.z = float(ref.yaw_rate)
            p.a.linear.x, p.a.linear.y, p.a.linear.z = (float(v) for v in ref.acceleration)
            p.a.angular.z = float(ref.yaw_acceleration)
            p.t = float(out.dt)
            for pub in self.plot_pubs:
                pub.publish(p)

    def _publish_phase(self, phase: Phase) -> None:
        self._sync_time()
        self.state_pub.publish(String(data=phase.value))
        rospy.loginfo('%s: phase %s', rospy.get_name(), phase.value)
        if phase is Phase.MOTORS_OFF:
            rospy.loginfo('%s: landed, motors off', rospy.get_name())

    # ---- failsafe ----------------------------------------------------------------------------------------

    def _watch(self) -> None:
        while not self._stop.wait(WATCHDOG_PERIOD):
            with self.lock:
                if self._closed:
                    return
                out = self.tick.watch(time.monotonic())
                if out is None:
                    continue
                if out.notice is Notice.FAILSAFE:
                    self._sync_time()
                    rospy.logerr('%s: no odometry for %.2f s (wall time): failsafe, level attitude and a slow '
                                 'descent at %.0f%% of the hover thrust', rospy.get_name(),
                                 self.config.odom_timeout, 100.0 * self.config.failsafe_thrust_ratio)
                self._send(out)

