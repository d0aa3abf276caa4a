"""What the GUI and the flight videos show: the world and the UAV as visual bodies, a chase camera, and MP4 frames.

Neither the GUI (:mod:`quad_control.sim.viewer`) nor the video steps physics: both mirror the UAV's pose, world
ENU / body FLU as PyBullet has it (:meth:`QuadSimulator.raw_enu` live, or the odometry of a bag), into a PyBullet
client of their own that holds only visual bodies, so the lockstep's physics client never renders.

- :func:`build_scene`: the SDF world's solids (:func:`quad_control.world.spawn_in_pybullet`), a textured plane
  for each ground plane (PyBullet draws no visual for a collision plane), the UAV from its URDF.
- :class:`ChaseCamera`: distance, yaw, pitch around the UAV (PyBullet's convention: yaw 0 looks along +y ENU,
  north; pitch < 0 looks down).
- :class:`FlightRenderer`: TinyRenderer frames (CPU, no display) of the UAV at given poses.
- :func:`frame_indices`: which odometry sample each frame shows (30 frames per simulated second).
- :func:`write_video`: MP4 (H.264) through imageio-ffmpeg, written to ``PATH.part`` then renamed.
"""
from __future__ import annotations

import math
import os
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np
import pybullet

from quad_control.frames import FLU_TO_FRD, ENU_TO_NED, quaternion_to_rotation, rotation_to_quaternion
from quad_control.types import FloatArray, Points

VIDEO_FPS = 30
"""Frames per simulated second of a flight video."""
GROUND_URDF = 'plane.urdf'
"""pybullet_data's checkered plane: the ground's visual."""


@dataclass(frozen=True)
class ChaseCamera:
    """A camera looking at the UAV from a fixed direction (world ENU).

    Attributes
    ----------
    distance : [m] from the UAV's centre of mass.
    yaw : [deg] PyBullet's camera yaw: 0 looks along +y ENU (north), 90 along -x (west).
    pitch : [deg] < 0 looks down at the UAV.
    fov : [deg] vertical field of view (video only; the GUI keeps its own).
    """

    distance: float = 3.0
    yaw: float = 0.0
    pitch: float = -25.0
    fov: float = 60.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.distance) and self.distance > 0):
            raise ValueError(f'camera distance must be positive [m], got {self.distance!r}')
        if not (math.isfinite(self.yaw) and -90.0 < self.pitch < 90.0):
            raise ValueError(f'camera yaw must be finite and pitch within (-90, 90) deg, got {self.yaw!r}, '
                             f'{self.pitch!r}')
        if not 0.0 < self.fov < 180.0:
            raise ValueError(f'camera fov must be within (0, 180) deg, got {self.fov!r}')


def _plane_orientation(normal: Iterable[float], rotation: FloatArray) -> list[float]:
    """Quaternion (x, y, z, w) turning pybullet_data's plane (normal +z) to ``rotation @ normal``."""
    n = rotation @ np.asarray(list(normal), dtype=float)
    n = n / np.linalg.norm(n)
    axis = np.cross([0.0, 0.0, 1.0], n)
    s, c = float(np.linalg.norm(axis)), float(n[2])
    if s < 1e-12:
        return [0.0, 0.0, 0.0, 1.0] if c > 0 else [1.0, 0.0, 0.0, 0.0]
    half = 0.5 * math.atan2(s, c)
    return [*(axis / s * math.sin(half)).tolist(), math.cos(half)]


def build_scene(client: int, world: str | None, urdf_path: str, ground_plane: bool = False) -> int:
    """Load the visual scene into a PyBullet client; returns the UAV's body id.

    Parameters
    ----------
    client : a PyBullet client that only draws (never stepped).
    world : a world name or SDF path (as QuadSimulator's), or None for empty space.
    urdf_path : the vehicle's URDF (loaded with the simulator's flags, so its base frame is the same).
    ground_plane : add the plane z = 0 that ``QuadSimulator.add_ground_plane`` adds.
    """
    import pybullet_data  # type: ignore[import-untyped]

    from quad_control.world import WorldModel, parse_sdf, resolve_world, spawn_in_pybullet

    plane = os.path.join(pybullet_data.getDataPath(), GROUND_URDF)
    planes: list[tuple[list[float], list[float]]] = []
    if world is not None:
        models = parse_sdf(resolve_world(world))
        solids = [WorldModel(m.name, m.static, tuple(s for s in m.shapes if s.kind != 'plane')) for m in models]
        spawn_in_pybullet(solids, client)
        planes = [(list(s.position), _plane_orientation(s.size, s.rotation))
                  for m in models for s in m.shapes if s.kind == 'plane']
    if ground_plane:
        planes.append(([0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]))
    for position, orientation in planes:
        pybullet.loadURDF(plane, position, orientation, useFixedBase=True, physicsClientId=client)
    return pybullet.loadURDF(urdf_path, [0.0, 0.0, 0.0], useFixedBase=True,
                             flags=pybullet.URDF_MERGE_FIXED_LINKS, physicsClientId=client)


def add_ground(client: int) -> None:
    """The plane z = 0 (ENU) of ``QuadSimulator.add_ground_plane``, added to a scene already built."""
    import pybullet_data

    pybullet.loadURDF(os.path.join(pybullet_data.getDataPath(), GROUND_URDF), [0.0, 0.0, 0.0],
                      useFixedBase=True, physicsClientId=client)


def ned_to_enu_poses(position_ned: Points, quaternion_ned: FloatArray) -> tuple[Points, FloatArray]:
    """Odometry poses (world NED, body FRD -> world NED quaternions (x, y, z, w)) to PyBullet's: world ENU
    positions (N, 3) [m] and body FLU -> world ENU quaternions (N, 4)."""
    position = np.asarray(position_ned, dtype=float) @ ENU_TO_NED.T
    quaternions = np.asarray(quaternion_ned, dtype=float).reshape(-1, 4)
    enu = [rotation_to_quaternion(ENU_TO_NED @ quaternion_to_rotation(q) @ FLU_TO_FRD) for q in quaternions]
    return position, np.array(enu, dtype=float).reshape(-1, 4)


def frame_indices(t: FloatArray, fps: float = VIDEO_FPS) -> np.ndarray:
    """For each frame k at ``t[0] + k / fps`` up to ``t[-1]``, the index of the last sample at or before it.

    Parameters
    ----------
    t : (N,) increasing sample times [s, simulated time]; N >= 1.
    fps : frames per simulated second.

    Returns (K,) int indices into ``t``; K = floor((t[-1] - t[0]) fps) + 1.
    """
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size == 0 or not np.all(np.isfinite(t)) or np.any(np.diff(t) < 0):
        raise ValueError('the sample times must be a non-empty, finite, non-decreasing (N,) series')
    if not (math.isfinite(fps) and fps > 0):
        raise ValueError(f'fps must be positive, got {fps!r}')
    count = int(math.floor((t[-1] - t[0]) * fps + 1e-9)) + 1
    times = t[0] + np.arange(count) / fps
    # A small tolerance: a frame due at 1/30 s shows the sample stamped 0.0333 s, not the one before it.
    return np.searchsorted(t, times + 1e-9, side='right') - 1


class FlightRenderer:
    """TinyRenderer frames of the UAV in its world, from a chase camera (a DIRECT client of its own).

    Parameters
    ----------
    world, urdf_path, ground_plane : as :func:`build_scene`.
    width, height : frame size [pixels] (even: H.264 needs it).
    camera : the chase camera.
    """

    def __init__(self, world: str | None, urdf_path: str, width: int = 640, height: int = 360,
                 camera: ChaseCamera | None = None, ground_plane: bool = False) -> None:
        if not (isinstance(width, int) and isinstance(height, int) and width >= 16 and height >= 16
                and width % 2 == 0 and height % 2 == 0):
            raise ValueError(f'the frame size must be even integers >= 16 [pixels], got {width!r} x {height!r}')
        self.width, self.height = width, height
        self.camera = camera or ChaseCamera()
        self._client = pybullet.connect(pybullet.DIRECT)
        try:
            self._uav = build_scene(self._client, world, urdf_path, ground_plane)
        except Exception:
            self.close()
            raise
        self._projection = pybullet.computeProjectionMatrixFOV(self.camera.fov, width / height, 0.05, 100.0,
                                                               physicsClientId=self._client)

    def frame(self, position_enu: Iterable[float], quaternion_enu: Iterable[float]) -> np.ndarray:
        """The (height, width, 3) uint8 RGB frame of the UAV at a pose (world ENU, body FLU -> ENU (x, y, z, w))."""
        position, quaternion = [float(v) for v in position_enu], [float(v) for v in quaternion_enu]
        client, cam = self._client, self.camera
        pybullet.resetBasePositionAndOrientation(self._uav, position, quaternion, physicsClientId=client)
        view = pybullet.computeViewMatrixFromYawPitchRoll(position, cam.distance, cam.yaw, cam.pitch, 0.0, 2,
                                                          physicsClientId=client)
        image = pybullet.getCameraImage(self.width, self.height, view, self._projection,
                                        renderer=pybullet.ER_TINY_RENDERER,
                                        flags=pybullet.ER_NO_SEGMENTATION_MASK, physicsClientId=client)[2]
        return np.asarray(image, dtype=np.uint8).reshape(self.height, self.width, 4)[:, :, :3]

    def frames(self, position_enu: Points, quaternion_enu: FloatArray) -> Iterator[np.ndarray]:
        """The frames of (N, 3) positions and (N, 4) quaternions, one by one."""
        for position, quaternion in zip(position_enu, quaternion_enu, strict=True):
            yield self.frame(position, quaternion)

    def close(self) -> None:
        """Disconnect (idempotent)."""
        if getattr(self, '_client', -1) >= 0:
            try:
                pybullet.disconnect(physicsClientId=self._client)
            except pybullet.error:
                pass
            self._client = -1

    def __enter__(self) -> FlightRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def write_video(path: str, frames: Iterable[np.ndarray], fps: float = VIDEO_FPS) -> int:
    """Encode RGB frames (H, W, 3) uint8, all of one size, into an MP4 (H.264, yuv420p); returns their count.

    The file is written as ``path + '.part'`` and renamed when complete: a video at ``path`` is whole. Raises
    ValueError (nothing left at ``path``) for no frame, or frames of another size than the first.
    """
    import imageio_ffmpeg  # type: ignore[import-untyped]

    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ValueError(f'cannot write the video {path}: the folder {folder} does not exist')
    partial = path + '.part'
    writer = None
    count = 0
    try:
        for frame in frames:
            frame = np.ascontiguousarray(frame, dtype=np.uint8)
            if writer is None:
                size = (frame.shape[1], frame.shape[0])
                writer = imageio_ffmpeg.write_frames(partial, size, fps=fps, codec='libx264', pix_fmt_out='yuv420p',
                                                     macro_block_size=2, output_params=['-f', 'mp4'])
                writer.send(None)  # start ffmpeg
            elif (frame.shape[1], frame.shape[0]) != size or frame.shape[2:] != (3,):
                raise ValueError(f'frame {count} is {frame.shape}, the first was {size[1]} x {size[0]} x 3')
            writer.send(frame)
            count += 1
        if writer is None:
            raise ValueError(f'no frame to write to {path}')
        writer.close()
        writer = None
        os.replace(partial, path)
    finally:
        if writer is not None:
            writer.close()
        if os.path.exists(partial):
            os.remove(partial)
    return count


def render_flight(path: str, t: FloatArray, position_enu: Points, quaternion_enu: FloatArray,
                  world: str | None, urdf_path: str, width: int = 640, height: int = 360,
                  camera: ChaseCamera | None = None, fps: float = VIDEO_FPS, ground_plane: bool = False) -> int:
    """The video of a flight: samples (N,) times [s], (N, 3) ENU positions, (N, 4) FLU -> ENU quaternions
    rendered at ``fps`` frames per simulated second (:func:`frame_indices`) into ``path``; returns the frame
    count."""
    position = np.asarray(position_enu, dtype=float).reshape(-1, 3)
    quaternion = np.asarray(quaternion_enu, dtype=float).reshape(-1, 4)
    if not (len(position) == len(quaternion) == len(np.asarray(t))):
        raise ValueError(f'{len(np.asarray(t))} times, {len(position)} positions and {len(quaternion)} '
                         f'quaternions: one of each per sample')
    if not (np.all(np.isfinite(position)) and np.all(np.isfinite(quaternion))):
        raise ValueError('the poses hold non-finite values')
    index = frame_indices(t, fps)
    with FlightRenderer(world, urdf_path, width, height, camera, ground_plane) as renderer:
        return write_video(path, renderer.frames(position[index], quaternion[index]), fps)


class FrameSamples:
    """Keeps, of a stream of samples, those a video at ``fps`` shows: for each frame the last sample at or before
    it, so that :func:`frame_indices` on the kept rows picks the same samples as on the whole stream.

    ``add(t, *values)`` with non-decreasing ``t`` [s]; ``rows()`` -> the kept rows (t, *values), in order.
    """

    def __init__(self, fps: float = VIDEO_FPS) -> None:
        self.fps = float(fps)
        self._rows: list[tuple[float, ...]] = []
        self._last: tuple[float, ...] | None = None
        self._t0: float | None = None
        self._next = 0  # the next frame due

    def add(self, t: float, *values: float) -> None:
        row = (t, *values)
        if self._t0 is None:
            self._t0 = t
        if t >= self._t0 + self._next / self.fps - 1e-9:
            # The frames due before t show the previous sample; a frame due at t shows this one.
            if self._last is not None and (not self._rows or self._rows[-1] is not self._last):
                self._rows.append(self._last)
            self._rows.append(row)
            self._next = int(math.floor((t - self._t0) * self.fps + 1e-9)) + 1
        self._last = row

    def rows(self) -> list[tuple[float, ...]]:
        """The kept rows, the stream's last sample included (it ends the video)."""
        rows = list(self._rows)
        if self._last is not None and (not rows or rows[-1] is not self._last):
            rows.append(self._last)
        return rows


def save_poses(path: str, t: FloatArray, position_enu: Points, quaternion_enu: FloatArray) -> None:
    """Write flight samples (as :func:`render_flight` takes them) to an ``.npz`` file (temp file, then renamed)."""
    partial = path + '.part'
    with open(partial, 'wb') as stream:
        np.savez(stream, t=np.asarray(t, dtype=float), position=np.asarray(position_enu, dtype=float),
                 quaternion=np.asarray(quaternion_enu, dtype=float))
    os.replace(partial, path)


def main(argv: list[str] | None = None) -> int:
    """``python3 -m quad_control.sim.render POSES.npz VIDEO.mp4 [--world W] [--size WxH] [--keep]``: the video of
    saved flight samples (:func:`save_poses`); the samples are removed once the video is whole (unless
    ``--keep``). Exit 0, or 1 with one line naming the problem (the samples are kept)."""
    import argparse
    import sys
    import time

    from quad_control.vehicle import load_vehicle

    parser = argparse.ArgumentParser(prog='python3 -m quad_control.sim.render',
                                     description='Render saved flight samples into a chase-camera MP4.')
    parser.add_argument('poses')
    parser.add_argument('video')
    parser.add_argument('--world', default='arena')
    parser.add_argument('--size', default='640x360', help='WIDTHxHEIGHT [pixels]')
    parser.add_argument('--ground-plane', action='store_true', help='add the plane z = 0')
    parser.add_argument('--keep', action='store_true', help='keep the samples file')
    args = parser.parse_args(argv)
    start = time.monotonic()
    try:
        width, height = (int(v) for v in args.size.lower().split('x'))
        with np.load(args.poses) as data:
            t, position, quaternion = data['t'], data['position'], data['quaternion']
        count = render_flight(args.video, t, position, quaternion, args.world, load_vehicle().urdf_path, width,
                              height, ground_plane=args.ground_plane)
    except Exception as err:  # noqa: BLE001 - one clear line, the samples kept for another try
        print(f'render: cannot render {args.poses} into {args.video}: {type(err).__name__}: {err}', file=sys.stderr)
        return 1
    if not args.keep:
        os.remove(args.poses)
    print(f'render: {args.video}: {count} frames {width}x{height} at {VIDEO_FPS} per simulated second, in '
          f'{time.monotonic() - start:.1f} s')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
