"""The controller node shuts down cleanly while it is answering a 1 kHz odometry stream in flight: ended as
roslaunch ends it (SIGINT) or by the loss of its master, it exits 0 without a traceback (rospy closes its topics
while callbacks still run: "publish() to a closed topic") and without a warning (rospy's SyntaxWarning about
queue_size). On a private master; needs the built workspace (run by script/run_tests.sh)."""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from quad_control.evaluation.runner import free_port

FEEDER = textwrap.dedent("""
    import time
    import numpy as np
    import rospy
    from nav_msgs.msg import Odometry
    from quad_control.control.waypoints import waypoint_trajectory
    from quad_control.msg import Trajectory
    from quad_control.ros import topics
    from quad_control.ros.odometry import state_to_odometry
    from quad_control.ros.trajectory_msgs import trajectory_to_msg
    from quad_control.state import RigidBodyState
    rospy.init_node('odometry_feeder')
    odom = rospy.Publisher(topics.ODOMETRY_NED, Odometry, queue_size=100, tcp_nodelay=True)
    plan = rospy.Publisher(topics.TRAJECTORY, Trajectory, queue_size=1, latch=True)
    ground = np.array([-9.0, 0.0, -0.03])
    plan.publish(trajectory_to_msg(waypoint_trajectory([(*ground, 0.0), (ground[0], ground[1], -1.0, 0.0)],
                                                       steady_times=[0.5, 1.0])))
    k = 0
    while not rospy.is_shutdown():
        k += 1
        odom.publish(state_to_odometry(RigidBodyState(position=ground.copy()), rospy.Time.from_sec(1e-3 * k)))
        time.sleep(5e-4)
""")

FAULTS = ('Traceback', 'Warning', 'closed topic')


@pytest.fixture()
def master():
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f'http://127.0.0.1:{port}')
    core = subprocess.Popen(['rosmaster', '--core', '-p', str(port)], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    time.sleep(1.0)
    feeder = subprocess.Popen([sys.executable, '-c', FEEDER], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    yield env, core
    for proc in (feeder, core):
        if proc.poll() is None:
            proc.terminate()
            proc.wait(10)


def flying_controller(env, log_path, timeout=60.0):
    """A PController node started on ``env``'s master, returned once it tracks the feeder's trajectory."""
    log = open(log_path, 'w')
    node = subprocess.Popen(['rosrun', 'quad_control', 'PController', '__name:=controller'], env=env,
                            stdout=log, stderr=subprocess.STDOUT, text=True)
    log.close()
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and node.poll() is None:
        with open(log_path) as stream:
            if 'phase tracking' in stream.read():
                time.sleep(0.5)  # half a second of answers in flight
                return node
        time.sleep(0.1)
    node.kill()
    with open(log_path) as stream:
        pytest.fail(f'the controller did not start tracking within {timeout} s:\n{stream.read()}')


def test_sigint_in_flight_ends_the_node_cleanly(master, tmp_path):
    env, _ = master
    # rospy closed the topics before the node's callbacks stopped in 3 of 4 such runs before the fix.
    for run in range(3):
        log_path = tmp_path / f'controller-{run}.log'
        node = flying_controller(env, log_path)
        node.send_signal(signal.SIGINT)  # as roslaunch ends a node
        assert node.wait(30) == 0
        output = log_path.read_text()
        assert 'phase tracking' in output
        assert not [fault for fault in FAULTS if fault in output], output


def test_the_loss_of_the_master_ends_the_node_cleanly(master, tmp_path):
    env, core = master
    log_path = tmp_path / 'controller.log'
    node = flying_controller(env, log_path)
    core.kill()  # kill -9 of roslaunch: the master is gone
    assert node.wait(30) == 0
    output = log_path.read_text()
    assert 'the ROS master is gone; shutting down' in output
    assert not [fault for fault in FAULTS if fault in output], output
