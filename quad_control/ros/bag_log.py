"""Reading a recorded mission bag into the arrays the evaluation and the plots use."""
import json

import numpy as np
import rosbag

from quad_control.evaluation.mission import FlightLog
from quad_control.frames import quaternion_to_rotation, rotation_to_euler
from quad_control.ros import topics

ODOMETRY = topics.ODOMETRY_NED
DESIRED = topics.PLOT_TRAJECTORY
REFERENCE = topics.REFERENCE
COLLISION = topics.COLLISION
FAULT = topics.FAULT
PLAN_REQUEST = topics.PLAN_REQUEST
TRAJECTORY = topics.TRAJECTORY
MAP = topics.MAP
RESULT = topics.MISSION_RESULT
CONTROLLER_STATE = topics.CONTROLLER_STATE
MOTORS_OFF = 'motors_off'
"""The controller's phase once landed (quad_control.control.flight.Phase.MOTORS_OFF's value)."""
MISSION_TOPICS = (ODOMETRY, DESIRED, REFERENCE, COLLISION, FAULT, PLAN_REQUEST, TRAJECTORY, MAP, RESULT,
                  topics.WRENCH_NED, topics.ODOMETRY_ENU, topics.DEBUG_PATH, topics.DEBUG_PATH_POINTS,
                  CONTROLLER_STATE)
"""The topics read from a bag (main.launch records all but /plotTrajectory and the ground truth)."""


def _stamp(msg, bag_time):
    header = getattr(msg, 'header', None)
    return header.stamp.to_sec() if header is not None and not header.stamp.is_zero() else bag_time.to_sec()


def _pose(msg):
    """(x, y, z, yaw) of a nav_msgs/Odometry's pose."""
    pose = msg.pose.pose
    q = pose.orientation
    yaw = rotation_to_euler(quaternion_to_rotation((q.x, q.y, q.z, q.w)))[2]
    return pose.position.x, pose.position.y, pose.position.z, yaw


class _BagReader:
    """Accumulates the series of a mission bag, one handler per topic."""

    def __init__(self):
        self.odom, self.desired, self.reference = [], [], []  # rows (t, x, y, z, yaw)
        self.collisions, self.faults = [], []  # (t, text)
        self.waypoints = np.zeros((0, 4))
        self.motors_off = float('nan')
        self.extras = {}
        self.handlers = {ODOMETRY: self.on_odometry, REFERENCE: self.on_reference, DESIRED: self.on_desired,
                         COLLISION: self.on_collision, FAULT: self.on_fault, CONTROLLER_STATE: self.on_state,
                         PLAN_REQUEST: self.on_request, TRAJECTORY: self.keep('trajectory'),
                         MAP: self.keep('map'), RESULT: self.on_result, topics.WRENCH_NED: self.on_wrench}
        self.thrust = []  # (bag time, thrust [N]): the command has no stamp

    def on_odometry(self, msg, t):
        self.odom.append((_stamp(msg, t), *_pose(msg)))

    def on_reference(self, msg, t):
        self.reference.append((msg.header.stamp.to_sec(), *_pose(msg)))

    def on_desired(self, msg, t):
        self.desired.append((t.to_sec(), msg.p.position.x, msg.p.position.y, msg.p.position.z, msg.p.yaw))

    def on_collision(self, msg, t):
        self.collisions.append((t.to_sec(), msg.data))

    def on_fault(self, msg, t):
        self.faults.append((t.to_sec(), msg.data))

    def on_state(self, msg, t):
        # The phase has no stamp: its bag time is the recorder's newest simulated time (<= 10 ms late).
        if msg.data != MOTORS_OFF:
            self.motors_off = float('nan')  # flying (again)
        elif not np.isfinite(self.motors_off):
            self.motors_off = t.to_sec()

    def on_request(self, msg, t):
        self.waypoints = np.array([(q.position.x, q.position.y, q.position.z, q.yaw) for q in msg.q])

    def on_wrench(self, msg, t):
        self.thrust.append((t.to_sec(), msg.force.z))

    def on_result(self, msg, t):
        self.extras['result'] = json.loads(msg.data)

    def keep(self, name):
        def store(msg, t):
            self.extras[name] = msg
        return store

    def log(self):
        motors_off = self.motors_off
        if np.isfinite(motors_off) and self.reference:
            # The controller's last desired point is its last controlled step: a stamp, where the phase's bag
            # time is up to a batch late.
            motors_off = max(row[0] for row in self.reference)
        # The stamped reference pairs each desired point with the odometry it answered (exact, deterministic);
        # /plotTrajectory only has the bag's receive time.
        desired = np.array(self.reference or self.desired, dtype=float).reshape(-1, 5)
        odom = np.array(self.odom, dtype=float).reshape(-1, 5)
        result = self.extras.get('result', {})
        return FlightLog(
            odom_t=odom[:, 0], odom_position=odom[:, 1:4], odom_yaw=odom[:, 4], desired_t=desired[:, 0],
            desired_position=desired[:, 1:4], desired_yaw=desired[:, 4], waypoints=self.waypoints,
            collision_t=np.array([c[0] for c in self.collisions]),
            collision_bodies=tuple(c[1] for c in self.collisions),
            wall_duration=float(result.get('wall_duration', float('nan'))), motors_off_t=motors_off,
            faults=tuple(self.faults), time_limit=float(result.get('time_limit', float('nan'))))


def read_bag(path):
    """(FlightLog, extras) from a bag; extras holds 'trajectory', 'map', 'result' messages and the 'thrust'
    commands when present."""
    reader = _BagReader()
    with rosbag.Bag(path) as bag:
        for topic, msg, t in bag.read_messages(topics=list(MISSION_TOPICS)):
            handler = reader.handlers.get(topic)
            if handler is not None:
                handler(msg, t)
    if reader.thrust:
        # 'thrust': (bag times (K,) [s], thrust commands (K,) [N]); unstamped, a command's bag time is the
        # recorder's newest simulated time when its batch was read (at most a batch period late).
        thrust = np.array(reader.thrust, dtype=float)
        reader.extras['thrust'] = (thrust[:, 0], thrust[:, 1])
    return reader.log(), reader.extras


def topic_counts(path):
    """{topic: message count} of a bag."""
    with rosbag.Bag(path) as bag:
        info = bag.get_type_and_topic_info()
    return {name: topic.message_count for name, topic in info.topics.items()}
