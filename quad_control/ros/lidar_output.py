"""The Simulator's LIDAR output: the poses of a revolution recorded per physics step, the revolution cast in a
process of its own, a PointCloud2 per revolution.

:mod:`quad_control.sim.lidar_worker` says why the cast runs in another process and how; the stepping thread
only copies the UAV's pose after each published odometry (a few microseconds). A finished revolution is
published on /hummingbird/lidar (sensor_msgs/PointCloud2, x y z float32 in frame ``hummingbird/lidar``, stamped
with the simulated time of its last pose) when the process answers, at most ``max_pending`` revolutions later;
the static TF ``hummingbird/base_link -> hummingbird/lidar`` (the mount offset) is sent with the simulator's
world -> worldNED, since one node's /tf_static publisher latches only its last message. If the LIDAR process
ends, the simulator reports the fault ``lidar_failed:`` on /hummingbird/fault and flies on without scans.
"""
from __future__ import annotations

import time

import numpy as np
import rospy
from sensor_msgs.msg import PointCloud2, PointField

from quad_control.ros import odometry as conv
from quad_control.ros import topics
from quad_control.ros.node import NodeError
from quad_control.sim.lidar import LidarSpec
from quad_control.sim.lidar_worker import LidarWorker

LIDAR_FRAME = 'hummingbird/lidar'
_FIELDS = [PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1) for i, n in enumerate('xyz')]


def lidar_spec(cfg) -> LidarSpec:
    """The :class:`LidarSpec` of a :class:`~quad_control.sim.settings.SimulatorConfig`."""
    return LidarSpec(beams=cfg.lidar_beams, min_elevation=cfg.lidar_min_elevation,
                     max_elevation=cfg.lidar_max_elevation, horizontal_step=cfg.lidar_horizontal_step,
                     rate=cfg.lidar_rate, min_range=cfg.lidar_min_range, max_range=cfg.lidar_max_range,
                     noise=cfg.lidar_noise)


def cloud_message(points: np.ndarray, stamp: rospy.Time, frame: str = LIDAR_FRAME) -> PointCloud2:
    """A PointCloud2 of (M, 3) points [m] (x, y, z float32, dense)."""
    data = np.ascontiguousarray(points, dtype=np.float32)
    return PointCloud2(header=rospy.Header(stamp=stamp, frame_id=frame), height=1, width=len(data),
                       fields=_FIELDS, is_bigendian=False, point_step=12, row_step=12 * len(data),
                       data=data.tobytes(), is_dense=True)


class LidarOutput:
    """Records the poses of a QuadSimulator ``sim`` for the LIDAR process and publishes its scans;
    ``outputs`` is the node's SimulatorOutputs (its static TF broadcaster), ``on_fault(keyword, text)`` the
    node's fault report."""

    def __init__(self, cfg, sim, outputs, on_fault) -> None:
        self.steps_per_scan = max(1, int(round(1.0 / (cfg.lidar_rate * cfg.dt))))
        self.spec = lidar_spec(cfg)
        self.sim = sim
        self._on_fault = on_fault
        self.pub = rospy.Publisher(topics.LIDAR, PointCloud2, queue_size=4)
        mount = conv.transform(rospy.Time(0), conv.BASE_FRAME, LIDAR_FRAME, tuple(cfg.lidar_offset),
                               (0.0, 0.0, 0.0, 1.0))
        outputs.static_tf.sendTransform([conv.world_to_ned_transform(rospy.Time(0)), mount])
        self.positions = np.zeros((self.steps_per_scan, 3))
        self.rotations = np.zeros((self.steps_per_scan, 9))
        self.slot = 0
        self.submitted = 0
        self._stamps: dict[int, rospy.Time] = {}
        self.record_time = 0.0  # [s, wall] on the stepping thread (recording and handing over)
        self.max_step_time = 0.0
        self.cast_time = 0.0  # [s, wall] in the LIDAR process
        self.scans = 0
        self.failed = False
        try:
            self.worker = LidarWorker(cfg.world, self.spec, self.steps_per_scan, cfg.lidar_seed,
                                      tuple(cfg.lidar_offset), self._publish, self._failed, ground=cfg.ground)
        except RuntimeError as err:
            raise NodeError(f'~lidar: {err}') from None
        rospy.loginfo('Simulator: LIDAR %d x %d rays at %g Hz, range %g-%g m, noise %g m, cast in process %d',
                      self.spec.beams, self.spec.columns, cfg.lidar_rate, cfg.lidar_min_range,
                      cfg.lidar_max_range, cfg.lidar_noise, self.worker.pid)

    @classmethod
    def create(cls, cfg, sim, outputs, on_fault) -> LidarOutput | None:
        """The output when ``~lidar`` is true, else None."""
        return cls(cfg, sim, outputs, on_fault) if cfg.lidar else None

    def step(self) -> None:
        """Record this step's pose; hand a finished revolution to the LIDAR process."""
        start = time.perf_counter()
        position, _, rotation, _, _ = self.sim.raw_enu()
        self.positions[self.slot] = position
        self.rotations[self.slot] = rotation
        self.slot += 1
        if self.slot == self.steps_per_scan:
            self.slot = 0
            if not self.failed:
                index = self.submitted
                self._stamps[index] = rospy.Time(*divmod(int(round(self.sim.steps * self.sim.dt * 1e9)),
                                                         1_000_000_000))
                self.submitted += 1
                self.worker.submit(index, self.positions, self.rotations)
        elapsed = time.perf_counter() - start
        self.record_time += elapsed
        self.max_step_time = max(self.max_step_time, elapsed)

    def _publish(self, index: int, scan, cast_seconds: float) -> None:
        self.cast_time += cast_seconds
        self.scans += 1
        stamp = self._stamps.pop(index)
        if not rospy.is_shutdown():
            self.pub.publish(cloud_message(scan.points, stamp))

    def _failed(self, text: str) -> None:
        self.failed = True
        self._on_fault(f'{text}; no more scans')

    def close(self) -> None:
        self.worker.close()

    def report(self) -> str:
        """Shutdown figures: scans, cost per step on the stepping thread, cost per scan in the LIDAR process."""
        steps = max(1, self.sim.steps)
        return (f'LIDAR: {self.scans} scans of {self.submitted}; {1e3 * self.record_time / steps:.3f} ms per step '
                f'on the stepping thread ({1e3 * self.max_step_time:.3f} ms at most), '
                f'{1e3 * self.cast_time / max(1, self.scans):.1f} ms per scan in the LIDAR process')
