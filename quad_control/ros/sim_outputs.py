"""What the Simulator node publishes after each step (docs/ROS_API.md lists the topics).

At every step /hummingbird/odometryNED (worldNED, twist in hummingbird/base_linkNED FRD) and /clock at
``clock_rate``; while the controller computes its answer, /hummingbird/ground_truth/odometry (world ENU, twist
in hummingbird/base_link FLU) and /hummingbird/motor_speed (front, left, back, right [rad/s]) when someone
listens, the dynamic TF at ``tf_rate``; /hummingbird/saturation (latched, on change), /hummingbird/collision (on
contact onset) and /hummingbird/fault (latched, ``<keyword>: <detail>``); the static world -> worldNED once.
"""
import time
import warnings

import rospy
import tf2_ros
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Bool, Float64MultiArray, MultiArrayDimension, String

from quad_control.ros import odometry as conv
from quad_control.ros import topics
from quad_control.ros.wire.clock import set_time


def fast_publisher(topic, msg_type, latch=False):
    """A synchronous publisher (queue_size=None) with TCP_NODELAY: written from the stepping thread without a
    hand-over to a queue thread, the lowest latency in lockstep. rospy warns about it on purpose; here it is
    the intent."""
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        return rospy.Publisher(topic, msg_type, queue_size=None, tcp_nodelay=True, latch=latch)


class SimulatorOutputs:
    """The Simulator's publishers and preallocated messages.

    Parameters
    ----------
    step_ns : physics step [ns]; tf_period, clock_period : publish TF / /clock every this many steps.
    drive_rostime : give rospy the simulated time before logging (this node took over the clock).
    """

    def __init__(self, step_ns, tf_period, clock_period, drive_rostime):
        self.step_ns, self.tf_period, self.clock_period = step_ns, tf_period, clock_period
        self._drive_rostime = drive_rostime
        self._last_warning = {}
        self._saturated = None
        self.clock_pub = fast_publisher(topics.CLOCK, Clock)
        self.odom_ned_pub = fast_publisher(topics.ODOMETRY_NED, conv.Odometry)
        self.odom_enu_pub = fast_publisher(topics.ODOMETRY_ENU, conv.Odometry)
        self.motor_pub = fast_publisher(topics.MOTOR_SPEED, Float64MultiArray)
        self.collision_pub = rospy.Publisher(topics.COLLISION, String, queue_size=10)
        self.saturation_pub = rospy.Publisher(topics.SATURATION, Bool, queue_size=1, latch=True)
        self.fault_pub = rospy.Publisher(topics.FAULT, String, queue_size=10, latch=True)
        self.tf = tf2_ros.TransformBroadcaster()
        self.static_tf = tf2_ros.StaticTransformBroadcaster()
        self.static_tf.sendTransform([conv.world_to_ned_transform(rospy.Time(0))])
        self.stamp = rospy.Time(0)
        self.clock_msg = Clock(clock=self.stamp)
        self.odom_ned = conv.new_odometry(conv.WORLD_NED_FRAME, conv.BASE_NED_FRAME)
        self.odom_enu = conv.new_odometry(conv.WORLD_FRAME, conv.BASE_FRAME)
        self.motor_msg = Float64MultiArray()
        self.motor_msg.layout.dim = [MultiArrayDimension(label='rotor', size=4, stride=4)]
        identity = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
        self.tf_enu = conv.transform(rospy.Time(0), conv.WORLD_FRAME, conv.BASE_FRAME, *identity)
        self.tf_ned = conv.transform(rospy.Time(0), conv.WORLD_NED_FRAME, conv.BASE_NED_FRAME, *identity)

    def odometry_readers(self):
        """Caller ids of the nodes connected to the NED odometry (a controller is one of them)."""
        return {c.endpoint_id for c in self.odom_ned_pub.impl.connections}

    def served(self):
        """{topic: caller ids connected} of the publishers that write at every step (see quad_control.ros.graph:
        a subscriber's side of a connection is up before this side writes to it)."""
        return {pub.resolved_name: {c.endpoint_id for c in pub.impl.connections}
                for pub in (self.odom_ned_pub, self.clock_pub)}

    def sync_rostime(self):
        """Give rospy the simulated time (for the stamps of the log), when this node took over the clock."""
        if self._drive_rostime:
            set_time(self.stamp.secs, self.stamp.nsecs)

    def warn(self, key, period, text, *args):
        """A warning at most once per ``period`` wall seconds per ``key``."""
        now = time.monotonic()
        if now - self._last_warning.get(key, -float('inf')) >= period:
            self._last_warning[key] = now
            self.sync_rostime()
            rospy.logwarn(text, *args)

    def publish(self, sim, collisions):
        """Everything after a step of ``sim`` (a QuadSimulator); ``collisions`` is its CollisionMonitor."""
        self._publish_state(sim)
        # The rest overlaps with the controller's computation of its answer.
        self._publish_extras(sim)
        self._report(sim, collisions)

    def _publish_state(self, sim):
        """The NED odometry the controller answers (the critical path of the lockstep), then /clock: the
        controller's time is the odometry's stamp, so /clock going second costs it nothing."""
        steps = sim.steps
        # One stamp object shared by every message, updated in place (publishing serialises at once).
        stamp = self.stamp
        stamp.secs, stamp.nsecs = divmod(steps * self.step_ns, 1_000_000_000)
        conv.fill_odometry_ned(self.odom_ned, stamp, *sim.raw_enu())
        self.odom_ned_pub.publish(self.odom_ned)
        if steps % self.clock_period == 0:
            self.clock_pub.publish(self.clock_msg)

    def _publish_extras(self, sim):
        """ENU odometry, rotor speeds and TF."""
        stamp, raw = self.stamp, sim.raw_enu()
        if self.odom_enu_pub.get_num_connections():
            conv.fill_odometry_enu(self.odom_enu, stamp, *raw)
            self.odom_enu_pub.publish(self.odom_enu)
        if self.motor_pub.get_num_connections():
            self.motor_msg.data = sim.motors.speed_list
            self.motor_pub.publish(self.motor_msg)
        if sim.steps % self.tf_period == 0:
            pose_ned = self.odom_ned.pose.pose
            conv.transform(stamp, conv.WORLD_FRAME, conv.BASE_FRAME, raw[0], raw[1], self.tf_enu)
            conv.transform(stamp, conv.WORLD_NED_FRAME, conv.BASE_NED_FRAME,
                           (pose_ned.position.x, pose_ned.position.y, pose_ned.position.z),
                           (pose_ned.orientation.x, pose_ned.orientation.y, pose_ned.orientation.z,
                            pose_ned.orientation.w), self.tf_ned)
            self.tf.sendTransform([self.tf_enu, self.tf_ned])

    def _report(self, sim, collisions):
        if sim.saturated != self._saturated:
            self._saturated = sim.saturated
            self.saturation_pub.publish(Bool(data=sim.saturated))
        if sim.saturated:
            self.warn('saturation', 1.0, 'Simulator: wrench command saturates the rotors (thrust clipped or '
                      'torques scaled) at t = %.3f s', sim.time)
        for name in collisions.update(sim.time, sim.contacts(), sim.speed):
            self.sync_rostime()
            self.collision_pub.publish(String(data=name))
            rospy.logwarn('Simulator: collision of the UAV with %s at t = %.3f s', name, sim.time)

    def publish_fault(self, text):
        """Log the fault and publish it (latched) on /hummingbird/fault."""
        self.sync_rostime()
        rospy.logerr('Simulator: %s', text)
        self.fault_pub.publish(String(data=text))
