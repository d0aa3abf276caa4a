"""flight_video: the chase-camera video of a flight, rendered after it (main.launch ``video:=PATH.mp4``).

During the flight the node only keeps, from /hummingbird/odometryNED (read in batches, as the other observers
do: quad_control.ros.wire), the samples a video at 30 frames per simulated second shows (for each frame the
last sample at or before it, :func:`quad_control.sim.render.frame_indices`); nothing is rendered while the
lockstep runs. When the node shuts down (the launch ends), it saves them to ``PATH.poses.npz`` and starts
``python3 -m quad_control.sim.render`` in a session of its own (it outlives the launch), at the lowest
priority, which renders them with PyBullet's TinyRenderer into ``PATH`` (written as ``PATH.part``, renamed when
whole), logs to ``PATH.log`` and removes the samples once the video is whole. The same video comes from a bag
with ``plot_mission BAG --video PATH``.

Parameters: ``~path`` (the MP4, required; its folder must exist), ``~world`` (``arena``: the world the
simulator flies in), ``~size`` (``[640, 360]`` pixels), ``~ground`` (false: the simulator's ``ground``).
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import threading

import numpy as np
import rospy

from quad_control.ros import topics
from quad_control.ros.node import NodeError
from quad_control.ros.wire.batching import DEFAULT_BUFF_SIZE, Batched
from quad_control.ros.wire.clock import read_clock_in_batches
from quad_control.ros.wire.raw_odometry import RawOdometry, odometry_values
from quad_control.sim.render import VIDEO_FPS, FrameSamples, ned_to_enu_poses, save_poses

RENDER_NICE = 19
"""Niceness of the renderer: it must not slow a flight that another launch starts meanwhile."""


class FlightVideoNode:
    """Keeps the frames' samples of the odometry; renders them after the flight (module docstring)."""

    def __init__(self, options: argparse.Namespace | None = None):
        read_clock_in_batches()
        self.path = str(rospy.get_param('~path', ''))
        self.world = str(rospy.get_param('~world', 'arena'))
        size = rospy.get_param('~size', [640, 360])
        self.ground = bool(rospy.get_param('~ground', False))
        if not self.path.endswith('.mp4'):
            raise NodeError(f'parameter ~path must name an .mp4 file, got {self.path!r}')
        folder = os.path.dirname(os.path.abspath(self.path))
        if not os.path.isdir(folder):
            raise NodeError(f'parameter ~path {self.path!r}: the folder {folder} does not exist')
        if not (isinstance(size, list) and len(size) == 2 and all(isinstance(v, int) and v >= 16 and v % 2 == 0
                                                                  for v in size)):
            raise NodeError(f'parameter ~size must be [width, height], even integers >= 16, got {size!r}')
        self.size = size
        self.exit_status = 0
        self._samples = FrameSamples(VIDEO_FPS)  # (t, x, y, z, qx, qy, qz, qw) world NED, body FRD -> NED
        self._lock = threading.Lock()
        self._done = False
        rospy.Subscriber(topics.ODOMETRY_NED, RawOdometry, Batched(self.on_odom), queue_size=None,
                         buff_size=DEFAULT_BUFF_SIZE)
        rospy.loginfo('flight_video: the video %s is rendered when the launch ends', self.path)

    def on_odom(self, msg: RawOdometry) -> None:
        secs, nsecs, pose, _ = odometry_values(msg.raw)
        with self._lock:
            self._samples.add(secs + 1e-9 * nsecs, *pose)

    def spin(self) -> None:
        rospy.spin()
        self.shutdown()

    def shutdown(self) -> None:
        """Save the samples and start the renderer (once)."""
        with self._lock:
            if self._done:
                return
            self._done = True
            rows = self._samples.rows()
        if not rows:
            rospy.logerr('flight_video: no odometry received: no video %s', self.path)
            self.exit_status = 1
            return
        data = np.array(rows, dtype=float)
        position, quaternion = ned_to_enu_poses(data[:, 1:4], data[:, 4:8])
        poses = self.path + '.poses.npz'
        save_poses(poses, data[:, 0], position, quaternion)
        command = [sys.executable, '-m', 'quad_control.sim.render', poses, self.path, '--world', self.world,
                   '--size', f'{self.size[0]}x{self.size[1]}'] + (['--ground-plane'] if self.ground else [])
        with open(self.path + '.log', 'w') as log:
            process = subprocess.Popen(['nice', '-n', str(RENDER_NICE), *command], stdin=subprocess.DEVNULL,
                                       stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        frames = int(np.floor((data[-1, 0] - data[0, 0]) * VIDEO_FPS + 1e-9)) + 1
        rospy.loginfo('flight_video: rendering %d frames (%.1f s of flight) into %s in the background (pid %d, '
                      'log %s.log)', frames, data[-1, 0] - data[0, 0], self.path, process.pid, self.path)
