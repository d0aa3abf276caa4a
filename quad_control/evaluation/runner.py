"""Running the whole mission (main.launch) as a subprocess on its own ROS master, for tests and benchmarks."""
import json
import os
import socket
import subprocess
import time


def free_port():
    """A TCP port on the loopback that is free now (for a private ROS master)."""
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def fly_mission(folder, *launch_args, timeout=900.0):
    """Run ``main.launch`` headless as fast as possible with recording and exit_on_done.

    Returns ``(result, bag_path, wall_seconds)``; ``result`` is the monitor's evaluation (JSON in ``folder``).
    Raises ``RuntimeError`` with the launch log's tail when no evaluation was written.
    """
    os.makedirs(folder, exist_ok=True)
    bag = os.path.join(folder, 'mission.bag')
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f'http://127.0.0.1:{port}')
    log_path = os.path.join(folder, 'roslaunch.log')
    start = time.monotonic()
    with open(log_path, 'w') as log:
        subprocess.run(['roslaunch', '-p', str(port), 'quad_control', 'main.launch', 'rtf:=0',
                        'exit_on_done:=true', f'record:={bag}', f'output_dir:={folder}', *launch_args],
                       env=env, stdout=log, stderr=subprocess.STDOUT, timeout=timeout, check=False)
    wall = time.monotonic() - start
    try:
        with open(os.path.join(folder, 'evaluation.json')) as stream:
            return json.load(stream), bag, wall
    except OSError:
        with open(log_path) as stream:
            tail = stream.read()[-4000:]
        raise RuntimeError(f'the mission wrote no evaluation; end of {log_path}:\n{tail}') from None
