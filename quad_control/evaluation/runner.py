"""Running the whole mission (main.launch) as a subprocess on its own ROS master, for tests and benchmarks.

The private master and its nodes listen on the loopback only (ROS_IP=127.0.0.1), whatever the caller's
environment says. The launch runs through ``launch_checked`` (quad_control.ros.launch_status), so its exit
status is the mission's: 0 completed, 3 not completed, 1 a required node failed.
"""
import json
import os
import socket
import subprocess
import time
from dataclasses import dataclass


def free_port():
    """A TCP port on the loopback that is free now (for a private ROS master)."""
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def loopback_env(port, base=None):
    """The environment of a private master on ``port``: master URI and node addresses on the loopback."""
    env = dict(os.environ if base is None else base)
    env.pop('ROS_HOSTNAME', None)
    env.update(ROS_MASTER_URI=f'http://127.0.0.1:{port}', ROS_IP='127.0.0.1')
    return env


@dataclass
class MissionRun:
    """One run of main.launch: the monitor's result (None if it wrote none), the bag, the wall time [s], the
    launch's exit status and the path of its log (stdout and stderr)."""

    result: dict | None
    bag: str
    wall: float
    status: int
    log_path: str

    def log_text(self):
        with open(self.log_path) as stream:
            return stream.read()


def launch_mission(folder, *launch_args, timeout=900.0, launch='main.launch', record=True, port=None):
    """Run ``launch`` (main.launch or one including it) headless, as fast as possible, with exit_on_done,
    writing the evaluation (and the bag when ``record``) into ``folder``; returns a :class:`MissionRun`. The
    master runs on ``port`` (default: a free one)."""
    os.makedirs(folder, exist_ok=True)
    bag = os.path.join(folder, 'mission.bag')
    port = port or free_port()
    log_path = os.path.join(folder, 'roslaunch.log')
    args = ['rosrun', 'quad_control', 'launch_checked', '-p', str(port), 'quad_control', launch, 'rtf:=0',
            'exit_on_done:=true', f'output_dir:={folder}', *((f'record:={bag}',) if record else ()), *launch_args]
    start = time.monotonic()
    with open(log_path, 'w') as log:
        done = subprocess.run(args, env=loopback_env(port), stdout=log, stderr=subprocess.STDOUT,
                              timeout=timeout, check=False)
    wall = time.monotonic() - start
    try:
        with open(os.path.join(folder, 'evaluation.json')) as stream:
            result = json.load(stream)
    except OSError:
        result = None
    return MissionRun(result, bag, wall, done.returncode, log_path)


def fly_mission(folder, *launch_args, timeout=900.0):
    """Run ``main.launch`` headless as fast as possible with recording and exit_on_done.

    Returns ``(result, bag_path, wall_seconds)``; ``result`` is the monitor's evaluation (JSON in ``folder``).
    Raises ``RuntimeError`` with the launch log's tail when no evaluation was written.
    """
    run = launch_mission(folder, *launch_args, timeout=timeout)
    if run.result is None:
        raise RuntimeError(f'the mission wrote no evaluation; end of {run.log_path}:\n{run.log_text()[-4000:]}')
    return run.result, run.bag, run.wall
