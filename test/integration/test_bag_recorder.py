"""bag_recorder on a private master: every message of a fast stream lands in the bag, stamped messages at their
header stamps (/clock ticks at their time), latched ones marked so; the bag appears under its name only once
closed; a path it cannot write is refused with a clear message. Needs the built workspace (run by
script/run_tests.sh)."""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest
import rosbag

from quad_control.evaluation.runner import free_port, loopback_env

STEPS = 3000

PUBLISHER = textwrap.dedent(f"""
    import time
    import rospy
    from geometry_msgs.msg import Wrench
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import String
    rospy.init_node('bag_source')
    odom = rospy.Publisher('/odom', Odometry, queue_size=None, tcp_nodelay=True)
    wrench = rospy.Publisher('/wrench', Wrench, queue_size=None, tcp_nodelay=True)
    latched = rospy.Publisher('/state', String, queue_size=1, latch=True)
    clock = rospy.Publisher('/clock', Clock, queue_size=None, tcp_nodelay=True)
    latched.publish(String(data='ready'))
    while min(p.get_num_connections() for p in (odom, wrench, clock)) == 0:
        time.sleep(0.01)
    time.sleep(0.5)
    msg, command = Odometry(), Wrench()
    for k in range(1, {STEPS} + 1):
        msg.header.stamp = rospy.Time(0, 1000000 * k)
        command.force.z = float(k)
        odom.publish(msg)
        wrench.publish(command)
        clock.publish(Clock(clock=msg.header.stamp))
        time.sleep(1e-4)  # a few kHz, as the mission's streams at 3x real time
    time.sleep(0.5)
    print('published', flush=True)
""")


@pytest.fixture()
def master():
    port = free_port()
    env = loopback_env(port)
    core = subprocess.Popen(['rosmaster', '--core', '-p', str(port)], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    time.sleep(1.0)
    yield env
    core.terminate()
    core.wait(10)


def test_every_message_is_recorded_at_its_stamp(master, tmp_path):
    bag = str(tmp_path / 'streams.bag')
    recorder = subprocess.Popen(['rosrun', 'quad_control', 'bag_recorder', '-O', bag, '/odom', '/wrench', '/state',
                                 '/clock'], env=master, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    time.sleep(2.0)
    source = subprocess.run([sys.executable, '-c', PUBLISHER], env=master, capture_output=True, text=True,
                            timeout=120)
    assert 'published' in source.stdout, source.stderr
    assert os.path.exists(bag + '.active') and not os.path.exists(bag)  # still being written
    recorder.send_signal(signal.SIGINT)  # as roslaunch ends a node
    out, _ = recorder.communicate(timeout=30)
    assert recorder.returncode == 0, out
    assert os.path.isfile(bag) and not os.path.exists(bag + '.active')
    with rosbag.Bag(bag) as reader:
        info = reader.get_type_and_topic_info().topics
        assert info['/odom'].msg_type == 'nav_msgs/Odometry' and info['/odom'].message_count == STEPS
        assert info['/wrench'].message_count == STEPS and info['/state'].message_count == 1
        stamps = [(msg.header.stamp, t) for _, msg, t in reader.read_messages(topics=['/odom'])]
        assert all(stamp == t for stamp, t in stamps)  # stored at the header stamp
        assert [s.to_nsec() for s, _ in stamps] == [1000000 * k for k in range(1, STEPS + 1)]
        ticks = [(msg.clock, t) for _, msg, t in reader.read_messages(topics=['/clock'])]
        assert len(ticks) == STEPS and all(tick == t for tick, t in ticks)  # a tick is stored at its time
        forces = [msg.force.z for _, msg, _ in reader.read_messages(topics=['/wrench'])]
        assert forces == [float(k) for k in range(1, STEPS + 1)]  # none lost, in order
        headers = {c.topic: c.header for c in reader._connections.values()}
        assert headers['/state'].get('latching') == b'1' and headers['/odom'].get('latching') == b'0'


def test_a_path_it_cannot_write_is_refused(master, tmp_path):
    blocker = tmp_path / 'file'
    blocker.write_text('not a folder')
    result = subprocess.run(['rosrun', 'quad_control', 'bag_recorder', '-O', str(blocker / 'x.bag'), '/odom'],
                            env=master, capture_output=True, text=True, timeout=60)
    assert result.returncode == 1
    assert 'cannot record to' in result.stdout + result.stderr
