"""The Controller and PController nodes (SPEC section 8): a thin ROS adapter around quad_control.control.

Lockstep with the simulator: every /hummingbird/odometryNED message is answered at once by one
/hummingbird/command/wrenchNED command computed in the callback with the message's stamp as the time (sim
time, 1 kHz). The flight phases (waiting, tracking, hovering, landing, motors off) are published on
/hummingbird/controller_state (std_msgs/String, latched, on change); the desired point on /plotTrajectory and
/trajectoryPoint (quad_control/TrajectoryPoint, when ``plotTrajectory``) and /hummingbird/reference
(nav_msgs/Odometry as the simulator's odometry: desired position and level attitude with the desired yaw in
worldNED, twist.linear = the desired velocity in that desired body frame FRD, twist.angular = (0, 0, yaw
rate)). A wall-clock watchdog thread sends the failsafe command when odometry stops for ``odom_timeout``
seconds while flying.

Parameters: the private parameters of table 3.1 and :class:`~quad_control.control.config.ControllerConfig`;
the hierarchical node reads ``~hierarchical/<name>`` in preference to ``~<name>`` (its gains are
accelerations per unit error, the passivity-based ones forces), so one YAML configures both.
"""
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
from quad_control.control.flight import FLYING, FlightManager, Phase, TrajectoryError
from quad_control.control.hierarchical import Controller
from quad_control.control.passivity import PController
from quad_control.control.reference import elapsed
from quad_control.msg import TrajectoryPoint
from quad_control.ros.odometry import BASE_NED_FRAME, WORLD_NED_FRAME, new_odometry, state_from_pose_twist
from quad_control.ros.params import ParameterError, explicitly_set, load_config
from quad_control.ros.plan_msgs import FastTrajectory
from quad_control.ros.raw_msgs import RawOdometry, odometry_values
from quad_control.ros.batching import drop_clock, set_time

CONTROLLERS = {'hierarchical': Controller, 'passivity': PController}
WATCHDOG_PERIOD = 0.05
"""Wall-clock period [s] of the failsafe watchdog (and of the safe command while odometry is missing)."""


def read_config(kind):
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


class ControllerNode:
    """Subscribes odometry and trajectories, answers each odometry with a wrench command."""

    def __init__(self, kind):
        self.config, model = read_config(kind)
        self.controller = CONTROLLERS[kind](self.config, model)
        self.flight = FlightManager(self.config)
        self.lock = threading.Lock()
        self.last_time = None
        self.failsafe_active = False
        self.published_phase = None
        self._stamp = (0, 0)  # of the last odometry, for the stamps of the log
        self._wrench = Wrench()
        self._point = TrajectoryPoint()
        self._reference = new_odometry(WORLD_NED_FRAME, BASE_NED_FRAME)
        # The 1 kHz outputs are written synchronously from the odometry callback (queue_size=None): a queued
        # publisher hands each message to a writer thread, and that GIL hand-over is most of a step's cost.
        self.command_pub = rospy.Publisher('/hummingbird/command/wrenchNED', Wrench, queue_size=None,
                                           tcp_nodelay=True)
        self.state_pub = rospy.Publisher('/hummingbird/controller_state', String, queue_size=1, latch=True)
        self.reference_pub = rospy.Publisher('/hummingbird/reference', type(self._reference), queue_size=None,
                                             tcp_nodelay=True)
        if self.config.plotTrajectory:
            self.plot_pubs = [rospy.Publisher(name, TrajectoryPoint, queue_size=None, tcp_nodelay=True)
                              for name in ('/plotTrajectory', '/trajectoryPoint')]
        else:
            self.plot_pubs = []
        self._publish_phase()
        # Both decoded without genpy objects: a 21k-point trajectory in about 1 ms instead of a few hundred
        # (the lockstep simulator waits meanwhile), and each odometry in a few microseconds.
        rospy.Subscriber('/trajectory', FastTrajectory, self.on_trajectory, queue_size=1)
        rospy.Subscriber('/hummingbird/odometryNED', RawOdometry, self.on_odometry, queue_size=10,
                         tcp_nodelay=True)
        rospy.loginfo('%s: %s controller, model mass %.4f kg, inertia diag %s kg m^2, landing %s',
                      rospy.get_name(), kind, model.mass, np.round(np.diag(model.inertia), 6).tolist(),
                      self.config.landing)
        self._watchdog = threading.Thread(target=self._watch, daemon=True)
        self._watchdog.start()

    # ---- callbacks ---------------------------------------------------------------------------------------

    def _sync_time(self):
        """rospy's time := the last odometry's stamp (this node dropped /clock), before logging."""
        set_time(*self._stamp)

    def on_trajectory(self, msg):
        self._sync_time()
        try:
            trajectory = msg.arrays
            with self.lock:
                self.flight.set_trajectory(trajectory)
        except TrajectoryError as err:
            rospy.logerr('%s: %s; keeping the current one', rospy.get_name(), err)
            return
        rospy.loginfo('%s: trajectory of %d points over %.2f s received', rospy.get_name(), len(trajectory),
                      trajectory.duration)

    def on_odometry(self, msg):
        wall = time.monotonic()
        try:
            secs, nsecs, pose, twist = odometry_values(msg.raw)
            state = state_from_pose_twist(pose, twist)
        except (ValueError, struct.error) as err:
            self._sync_time()
            rospy.logerr_throttle(1.0, f'{rospy.get_name()}: odometry refused: {err}')
            with self.lock:
                self._send_safe_command()
            return
        t = secs + 1e-9 * nsecs
        self._stamp = (secs, nsecs)
        with self.lock:
            self.flight.note_odometry(wall)
            if self.failsafe_active:
                self.failsafe_active = False
                self._sync_time()
                rospy.loginfo('%s: odometry is back, control resumed', rospy.get_name())
            dt = elapsed(t, self.last_time) if self.last_time is not None else 0.0
            if not 0.0 < dt <= 0.1:
                dt = self.config.period  # first message, a repeated stamp or a clock reset
            self.last_time = t
            ref = self.flight.step(state, t)
            if self.flight.restarted:
                self.controller.reset()
            if ref is None:
                self._send(0.0, (0.0, 0.0, 0.0))
            else:
                thrust, torque = self.controller.compute(state, ref, dt, grounded=self.flight.grounded(state))
                self._send(thrust, torque)
                self._publish_reference(rospy.Time(secs, nsecs), ref, dt)
            self._publish_phase()

    # ---- outputs -----------------------------------------------------------------------------------------

    def _send(self, thrust, torque):
        w = self._wrench
        w.force.z = float(thrust)
        w.torque.x, w.torque.y, w.torque.z = (float(v) for v in torque)
        self.command_pub.publish(w)

    def _send_safe_command(self):
        """Failsafe: level attitude demand without feedback (zero torque), thrust for a slow descent."""
        if self.flight.phase in FLYING:
            self._send(self.config.failsafe_thrust_ratio * self.controller.hover_thrust(), (0.0, 0.0, 0.0))
        else:
            self._send(0.0, (0.0, 0.0, 0.0))

    def _publish_reference(self, stamp, ref, dt):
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
            p.t = float(dt)
            for pub in self.plot_pubs:
                pub.publish(p)

    def _publish_phase(self):
        phase = self.flight.phase
        if phase is not self.published_phase:
            self.published_phase = phase
            self._sync_time()
            self.state_pub.publish(String(data=phase.value))
            rospy.loginfo('%s: phase %s', rospy.get_name(), phase.value)
            if phase is Phase.MOTORS_OFF:
                rospy.loginfo('%s: landed, motors off', rospy.get_name())

    # ---- failsafe ----------------------------------------------------------------------------------------

    def _watch(self):
        while not rospy.is_shutdown():
            time.sleep(WATCHDOG_PERIOD)
            with self.lock:
                if not self.flight.odometry_lost(time.monotonic()):
                    continue
                if not self.failsafe_active:
                    self.failsafe_active = True
                    self._sync_time()
                    rospy.logerr('%s: no odometry for %.2f s (wall time): failsafe, level attitude and a slow '
                                 'descent at %.0f%% of the hover thrust', rospy.get_name(),
                                 self.config.odom_timeout, 100.0 * self.config.failsafe_thrust_ratio)
                self._send_safe_command()


def main(kind):
    """Entry point of script/Controller ('hierarchical') and script/PController ('passivity')."""
    rospy.init_node('PController' if kind == 'passivity' else 'Controller')
    # Its time is the stamp of the odometry it answers: /clock would only wake it a second time per step.
    drop_clock()
    try:
        ControllerNode(kind)
    except (ParameterError, ValueError) as err:
        rospy.logfatal('%s: bad configuration: %s', rospy.get_name(), err)
        raise SystemExit(1) from None
    rospy.spin()
