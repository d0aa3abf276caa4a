"""How main.launch ends, with real nodes over a private master (loopback): a completed hop ends cleanly with
status 0; a fault, an unknown world, an unknown controller type or a bag path that cannot be written end the
launch at once with a non-zero status and one clear line; kill -9 of roslaunch or of the master leaves no
recorder behind and its bag closed. Every recorded bag is checked closed and readable. Needs the built
workspace (run by script/run_tests.sh --integration)."""
import os
import signal
import subprocess
import threading
import time
import xmlrpc.client

import pytest
import rosbag
import rosgraph

from quad_control.evaluation.mission import evaluate
from quad_control.evaluation.runner import free_port, launch_mission, loopback_env
from quad_control.nodes.mission_monitor import EXIT_NOT_COMPLETED
from quad_control.ros.bag_log import read_bag, topic_counts

HERE = os.path.dirname(os.path.abspath(__file__))
HOP = f'mission:={os.path.join(HERE, "hop.yaml")}'


def assert_bag_closed(path, *topics):
    """The bag has its final name (no .active), opens without reindexing and holds ``topics``."""
    assert os.path.isfile(path) and not os.path.exists(path + '.active'), os.listdir(os.path.dirname(path))
    with rosbag.Bag(path) as bag:  # raises on an unindexed bag
        counts = {name: info.message_count for name, info in bag.get_type_and_topic_info().topics.items()}
    for topic in topics:
        assert counts.get(topic, 0) >= 1, (topic, counts)
    return counts


def test_a_completed_hop_ends_cleanly_with_status_0(tmp_path):
    run = launch_mission(str(tmp_path), HOP, timeout=300)
    log = run.log_text()
    assert run.status == 0, log[-3000:]
    assert run.result['completed'] and run.result['reasons'] == [], run.result
    assert run.result['landing_error'] <= 0.05 and run.result['waypoints_reached'] == 3
    assert run.result['rest_time'] > run.result['motors_off_time']  # evaluated at rest, after motors off
    assert 0.0 < run.result['touchdown_speed'] < 0.2
    # No banner of a died required node; no traceback from the nodes of quad_control/nodes at shutdown (the
    # controller's publish() to a closed topic is another module's).
    assert 'REQUIRED process' not in log and 'has died' not in log, log[-3000:]
    assert 'quad_control/nodes/' not in log, log[-3000:]
    assert_bag_closed(run.bag, '/mission/result', '/hummingbird/odometryNED', '/hummingbird/controller_state')
    bag_log, extras = read_bag(run.bag)
    offline = evaluate(bag_log)
    assert offline.completed and extras['result']['completed']
    assert offline.landing_error == pytest.approx(run.result['landing_error'], abs=1e-4)
    tool = subprocess.run(['rosrun', 'quad_control', 'evaluate_mission', run.bag], capture_output=True, text=True,
                          timeout=120)
    assert tool.returncode == 0 and 'landing error at rest' in tool.stdout, tool.stderr


def test_a_fault_fails_the_mission_and_the_launch(tmp_path):
    port = free_port()
    env = loopback_env(port)
    runs = []
    flight = threading.Thread(target=lambda: runs.append(launch_mission(str(tmp_path), HOP, timeout=300,
                                                                        port=port)))
    flight.start()
    deadline = time.monotonic() + 60
    while not rosgraph.is_master_online(env['ROS_MASTER_URI']) and time.monotonic() < deadline:
        time.sleep(0.2)
    # As the simulator reports a lost controller: 0.5 s into the flight.
    injector = subprocess.Popen(['rosrun', 'quad_control', 'fault_injector', '_delay:=0.5'], env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    try:
        flight.join(300)
    finally:
        injector.send_signal(signal.SIGINT)
        injector.wait(30)
    run = runs[0]
    assert run.status == EXIT_NOT_COMPLETED, run.log_text()[-3000:]
    assert run.result is not None and not run.result['completed']
    assert run.result['reasons'][0] == 'controller_lost: injected by the test', run.result['reasons']
    assert run.result['faults'] == ['controller_lost: injected by the test']
    assert_bag_closed(run.bag, '/hummingbird/fault', '/mission/result')
    bag_log, _ = read_bag(run.bag)
    assert not evaluate(bag_log).completed
    tool = subprocess.run(['rosrun', 'quad_control', 'evaluate_mission', run.bag], capture_output=True, text=True,
                          timeout=120)
    assert tool.returncode == 2 and 'controller_lost: injected by the test' in tool.stdout, tool.stdout


def test_an_unknown_world_ends_the_launch_with_the_world_named(tmp_path):
    start = time.monotonic()
    run = launch_mission(str(tmp_path), 'world_name:=atlantis', timeout=120, record=False)
    log = run.log_text()
    assert run.status == 1, log[-3000:]
    assert time.monotonic() - start < 60
    assert run.result is None
    # map_server looks the world up (~world) to find or build its map: one FATAL line naming it.
    fatal = [line for line in log.splitlines() if line.startswith('[FATAL]') and '/map_server: ' in line]
    assert len(fatal) == 1 and "unknown world 'atlantis'" in fatal[0], log[-3000:]


def test_an_unknown_controller_type_fails_at_once(tmp_path):
    start = time.monotonic()
    run = launch_mission(str(tmp_path), 'controller:=Foo', timeout=60, record=False)
    assert run.status == 1 and time.monotonic() - start < 30
    assert 'controller:=Foo is unknown (PController, Controller or none)' in run.log_text()
    assert run.result is None


def test_a_bag_path_that_cannot_be_written_ends_the_launch(tmp_path):
    missing = tmp_path / 'nonexistent' / 'x.bag'
    start = time.monotonic()
    run = launch_mission(str(tmp_path), f'record:={missing}', timeout=120, record=False)
    log = run.log_text()
    assert run.status == 1, log[-3000:]
    assert time.monotonic() - start < 60 and run.result is None
    assert f'cannot record to {missing}: folder {missing.parent} does not exist' in log
    assert not missing.parent.exists()


def _pid_of_node(master_uri, name):
    master = xmlrpc.client.ServerProxy(master_uri)
    code, _, uri = master.lookupNode('/test', name)
    assert code == 1, name
    return xmlrpc.client.ServerProxy(uri).getPid('/test')[2]


def _wait_gone(pid, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.1)
    return False


def test_kill_9_of_roslaunch_leaves_no_node_and_closes_the_bag(tmp_path):
    port = free_port()
    env = loopback_env(port)
    bag = str(tmp_path / 'killed.bag')
    launch = subprocess.Popen(['roslaunch', '-p', str(port), os.path.join(HERE, 'recorder_only.launch'),
                               f'record:={bag}'], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    master_uri = env['ROS_MASTER_URI']
    orphans = []
    try:
        deadline = time.monotonic() + 60
        while not os.path.exists(bag + '.active') and time.monotonic() < deadline:
            time.sleep(0.2)
        time.sleep(2.0)  # the latched /map reaches the recorder
        nodes = [_pid_of_node(master_uri, n) for n in ('/recorder', '/map_server')]
        orphans = [xmlrpc.client.ServerProxy(master_uri).getPid('/test')[2], _pid_of_node(master_uri, '/rosout')]
        launch.send_signal(signal.SIGKILL)
        launch.wait(10)
        assert all(_wait_gone(pid, 15) for pid in nodes), 'a node outlived its roslaunch'
        assert_bag_closed(bag, '/map', '/map_metadata')
    finally:
        for pid in orphans:  # roslaunch's own master and rosout (not ours) outlive a kill -9 of it
            try:
                os.kill(pid, signal.SIGTERM)
            except ProcessLookupError:
                pass


def test_kill_9_of_the_master_stops_the_recorder_with_its_bag_closed(tmp_path):
    port = free_port()
    env = loopback_env(port)
    master = subprocess.Popen(['rosmaster', '--core', '-p', str(port)], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    bag = str(tmp_path / 'orphan.bag')
    recorder = subprocess.Popen(['rosrun', 'quad_control', 'bag_recorder', '-O', bag, '/state'], env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    publisher = None
    try:
        deadline = time.monotonic() + 60
        while not os.path.exists(bag + '.active') and time.monotonic() < deadline:
            time.sleep(0.2)
        publisher = subprocess.Popen(['rostopic', 'pub', '-l', '/state', 'std_msgs/String', 'data: ready'],
                                     env=env, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        time.sleep(4.0)
        master.send_signal(signal.SIGKILL)
        master.wait(10)
        out, _ = recorder.communicate(timeout=30)  # the watchdog: about 3 s
        assert recorder.returncode == 0, out
        assert 'the ROS master is gone' in out
        assert topic_counts(bag) == assert_bag_closed(bag, '/state') == {'/state': 1}
    finally:
        for process in (publisher, recorder, master):
            if process is not None and process.poll() is None:
                process.kill()


def _listen_addresses(port):
    """IPv4 addresses listening on TCP ``port`` (from /proc/net/tcp)."""
    found = set()
    with open('/proc/net/tcp') as stream:
        for line in stream.readlines()[1:]:
            local, state = line.split()[1], line.split()[3]
            address, hex_port = local.split(':')
            if state == '0A' and int(hex_port, 16) == port:
                found.add('.'.join(str(int(address[i:i + 2], 16)) for i in (6, 4, 2, 0)))
    return found


def test_env_and_private_masters_stay_on_the_loopback(tmp_path):
    root = os.path.dirname(os.path.dirname(HERE))
    shown = subprocess.run(['bash', '-c', f'unset ROS_IP ROS_HOSTNAME ROS_MASTER_URI; source {root}/script/env.sh '
                            '>/dev/null 2>&1; echo "$ROS_IP $ROS_MASTER_URI"'], capture_output=True, text=True,
                           timeout=300)
    assert shown.stdout.split() == ['127.0.0.1', 'http://127.0.0.1:11311']
    kept = subprocess.run(['bash', '-c', 'unset ROS_IP; export ROS_HOSTNAME=uav.local '
                           f'ROS_MASTER_URI=http://uav.local:1; source {root}/script/env.sh >/dev/null 2>&1; '
                           'echo "${ROS_IP:-none} $ROS_MASTER_URI"'],
                          capture_output=True, text=True, timeout=300)
    assert kept.stdout.split() == ['none', 'http://uav.local:1']  # the user's choice is kept
    port = free_port()
    env = loopback_env(port, base={**os.environ, 'ROS_IP': '0.0.0.0'})
    master = subprocess.Popen(['rosmaster', '--core', '-p', str(port)], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    recorder = None
    try:
        deadline = time.monotonic() + 30
        while not rosgraph.is_master_online(env['ROS_MASTER_URI']) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert _listen_addresses(port) == {'127.0.0.1'}
        recorder = subprocess.Popen(['rosrun', 'quad_control', 'bag_recorder', '-O', str(tmp_path / 'x.bag'),
                                     '/state'], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        while not os.path.exists(tmp_path / 'x.bag.active') and time.monotonic() < deadline:
            time.sleep(0.2)
        names = rosgraph.Master('/test', master_uri=env['ROS_MASTER_URI']).getSystemState()[1]
        node = next(n for _, ns in names for n in ns if n.startswith('/bag_recorder'))
        uri = rosgraph.Master('/test', master_uri=env['ROS_MASTER_URI']).lookupNode(node)
        assert uri.startswith('http://127.0.0.1:')
        assert _listen_addresses(int(uri.rstrip('/').rsplit(':', 1)[1])) == {'127.0.0.1'}
    finally:
        if recorder is not None:
            recorder.send_signal(signal.SIGINT)  # as roslaunch ends a node
            recorder.wait(30)
        # SIGTERM, as the other tests stop their master: once, under the suite's load, SIGINT left Debian's
        # rosmaster running for more than 30 s (the assertions above had passed).
        master.terminate()
        master.wait(30)
