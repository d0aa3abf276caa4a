"""The Simulator's LIDAR output: one sector cast per physics step, a PointCloud2 per revolution.

PyBullet must be called from the thread that steps it, so the sectors are cast in the stepping thread, after
the odometry is published (while the controller computes its answer): :class:`quad_control.sim.lidar.
SlicedLidar` bounds each step's cost to one sector (``bench/bench_explore.py`` measures it). A finished
revolution is published on /hummingbird/lidar (sensor_msgs/PointCloud2, x y z float32 in frame
``hummingbird/lidar``, stamped with the simulated time of its last sector); the static TF
``hummingbird/base_link -> hummingbird/lidar`` (the mount offset) is sent with the simulator's world ->
worldNED, since one node's /tf_static publisher latches only its last message.
"""
from __future__ import annotations

import time

import numpy as np
import rospy
from sensor_msgs.msg import PointCloud2, PointField

from quad_control.ros import odometry as conv
from quad_control.ros import topics
from quad_control.sim.lidar import LidarSpec, SlicedLidar, pybullet_caster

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
    """Casts the LIDAR of a QuadSimulator ``sim`` (``client``: its PyBullet client) and
    publishes its scans; ``outputs`` is the node's SimulatorOutputs (its static TF broadcaster)."""

    def __init__(self, cfg, sim, client: int, outputs) -> None:
        steps = max(1, int(round(1.0 / (cfg.lidar_rate * cfg.dt))))
        self.lidar = SlicedLidar(lidar_spec(cfg), steps, pybullet_caster(client),
                                 rng=np.random.default_rng(cfg.lidar_seed), offset=cfg.lidar_offset)
        self.sim = sim
        self.pub = rospy.Publisher(topics.LIDAR, PointCloud2, queue_size=2)
        mount = conv.transform(rospy.Time(0), conv.BASE_FRAME, LIDAR_FRAME, tuple(cfg.lidar_offset),
                               (0.0, 0.0, 0.0, 1.0))
        outputs.static_tf.sendTransform([conv.world_to_ned_transform(rospy.Time(0)), mount])
        self.cast_time = 0.0  # [s, wall] spent casting, for the shutdown figures
        self.max_step_time = 0.0
        self.scans = 0
        rospy.loginfo('Simulator: LIDAR %d x %d rays at %g Hz (%d rays per step at most), range %g-%g m, '
                      'noise %g m', self.lidar.spec.beams, self.lidar.spec.columns, cfg.lidar_rate,
                      self.lidar.max_rays_per_step, cfg.lidar_min_range, cfg.lidar_max_range, cfg.lidar_noise)

    @classmethod
    def create(cls, cfg, sim, outputs) -> LidarOutput | None:
        """The output when ``~lidar`` is true, else None."""
        return cls(cfg, sim, sim._client, outputs) if cfg.lidar else None

    def step(self) -> None:
        """Cast this step's sector from the UAV's pose; publish the scan it completes."""
        start = time.perf_counter()
        position, _, rotation, _, _ = self.sim.raw_enu()
        scan = self.lidar.step(np.asarray(position), np.asarray(rotation).reshape(3, 3))
        if scan is not None:
            steps = self.sim.steps
            stamp = rospy.Time(*divmod(int(round(steps * self.sim.dt * 1e9)), 1_000_000_000))
            self.pub.publish(cloud_message(scan.points, stamp))
            self.scans += 1
        elapsed = time.perf_counter() - start
        self.cast_time += elapsed
        self.max_step_time = max(self.max_step_time, elapsed)

    def report(self) -> str:
        """Shutdown figures: scans, mean and largest cost per step [ms wall]."""
        steps = max(1, self.sim.steps)
        return (f'LIDAR: {self.scans} scans, {1e3 * self.cast_time / steps:.3f} ms per step on average, '
                f'{1e3 * self.max_step_time:.3f} ms at most')
