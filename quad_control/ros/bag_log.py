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


def read_bag(path):
    """(FlightLog, extras) from a bag; extras holds 'trajectory', 'map', 'result' messages when present."""
    odom_t, odom_p, odom_yaw = [], [], []
    des_t, des_p, des_yaw = [], [], []
    ref_t, ref_p, ref_yaw = [], [], []
    col_t, col_bodies, faults = [], [], []
    motors_off = float('nan')
    waypoints = np.zeros((0, 4))
    extras = {}
    with rosbag.Bag(path) as bag:
        for topic, msg, t in bag.read_messages(topics=list(MISSION_TOPICS)):
            if topic == ODOMETRY:
                pose = msg.pose.pose
                odom_t.append(_stamp(msg, t))
                odom_p.append((pose.position.x, pose.position.y, pose.position.z))
                q = pose.orientation
                odom_yaw.append(rotation_to_euler(quaternion_to_rotation((q.x, q.y, q.z, q.w)))[2])
            elif topic == REFERENCE:
                pose = msg.pose.pose
                ref_t.append(msg.header.stamp.to_sec())
                ref_p.append((pose.position.x, pose.position.y, pose.position.z))
                q = pose.orientation
                ref_yaw.append(rotation_to_euler(quaternion_to_rotation((q.x, q.y, q.z, q.w)))[2])
            elif topic == DESIRED:
                des_t.append(t.to_sec())
                des_p.append((msg.p.position.x, msg.p.position.y, msg.p.position.z))
                des_yaw.append(msg.p.yaw)
            elif topic == COLLISION:
                col_t.append(t.to_sec())
                col_bodies.append(msg.data)
            elif topic == FAULT:
                faults.append((t.to_sec(), msg.data))
            elif topic == CONTROLLER_STATE:
                # The phase has no stamp: its bag time is the recorder's newest simulated time (<= 10 ms late).
                if msg.data == MOTORS_OFF and not np.isfinite(motors_off):
                    motors_off = t.to_sec()
                elif msg.data != MOTORS_OFF:
                    motors_off = float('nan')  # took off again
            elif topic == PLAN_REQUEST:
                waypoints = np.array([(q.position.x, q.position.y, q.position.z, q.yaw) for q in msg.q])
            elif topic == TRAJECTORY:
                extras['trajectory'] = msg
            elif topic == MAP:
                extras['map'] = msg
            elif topic == RESULT:
                extras['result'] = json.loads(msg.data)
    if np.isfinite(motors_off) and ref_t:
        # The controller's last desired point is its last controlled step: a stamp, where the phase's bag time
        # is up to a batch late.
        motors_off = max(ref_t)
    if ref_t:
        # The stamped reference pairs each desired point with the odometry it answered (exact, deterministic);
        # /plotTrajectory only has the bag's receive time.
        des_t, des_p, des_yaw = ref_t, ref_p, ref_yaw
    wall = float(extras.get('result', {}).get('wall_duration', float('nan')))
    log = FlightLog(
        odom_t=np.array(odom_t), odom_position=np.array(odom_p).reshape(-1, 3), odom_yaw=np.array(odom_yaw),
        desired_t=np.array(des_t), desired_position=np.array(des_p).reshape(-1, 3), desired_yaw=np.array(des_yaw),
        waypoints=waypoints, collision_t=np.array(col_t), collision_bodies=tuple(col_bodies),
        wall_duration=wall, motors_off_t=motors_off, faults=tuple(faults),
        time_limit=float(extras.get('result', {}).get('time_limit', float('nan'))))
    return log, extras


def topic_counts(path):
    """{topic: message count} of a bag."""
    with rosbag.Bag(path) as bag:
        info = bag.get_type_and_topic_info()
    return {name: topic.message_count for name, topic in info.topics.items()}
