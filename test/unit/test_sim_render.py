"""The flight video's pieces (quad_control.sim.render): frame sampling, NED -> PyBullet poses, TinyRenderer frames,
the MP4 written whole; and the GUI's parameters (quad_control.sim.settings, quad_control.sim.viewer)."""
import math
import os

import numpy as np
import pytest

from quad_control.config import ConfigError
from quad_control.sim.render import (ChaseCamera, FlightRenderer, FrameSamples, frame_indices, ned_to_enu_poses,
                                     render_flight, write_video)
from quad_control.sim.settings import SimulatorConfig
from quad_control.sim.viewer import ViewerOptions
from quad_control.vehicle import load_vehicle

imageio_ffmpeg = pytest.importorskip('imageio_ffmpeg')


def read_video(path):
    reader = imageio_ffmpeg.read_frames(path)
    meta = next(reader)
    width, height = meta['size']
    return meta, [np.frombuffer(f, np.uint8).reshape(height, width, 3) for f in reader]


def test_frame_indices_take_the_last_sample_at_or_before_each_frame():
    t = np.arange(0, 1001) * 1e-3  # 1 s at 1 kHz
    index = frame_indices(t, 30)
    assert len(index) == 31  # frames at 0, 1/30, ..., 30/30 s
    np.testing.assert_array_equal(index[:4], [0, 33, 66, 100])
    assert index[-1] == 1000
    assert np.all(t[index] <= np.arange(31) / 30 + 1e-9)
    # Irregular samples: the frame at 1/30 s shows the sample at 0.02 s (the next is at 0.05 s).
    np.testing.assert_array_equal(frame_indices(np.array([0.0, 0.02, 0.05, 0.1]), 30), [0, 1, 2, 3])
    with pytest.raises(ValueError, match='non-decreasing'):
        frame_indices(np.array([0.0, 0.2, 0.1]))
    with pytest.raises(ValueError, match='non-empty'):
        frame_indices(np.array([]))


def test_the_live_samples_kept_show_the_same_frames_as_the_whole_stream():
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.0, 2e-3, 5000))  # irregular stamps, and a 0.2 s gap (frames without a new sample)
    t[2500:] += 0.2
    values = rng.normal(size=len(t))
    samples = FrameSamples(30)
    for stamp, value in zip(t, values, strict=True):
        samples.add(stamp, value)
    kept = np.array(samples.rows())
    assert len(kept) < len(t) / 10
    whole = values[frame_indices(t)]
    np.testing.assert_array_equal(kept[frame_indices(kept[:, 0]), 1], whole)


def test_ned_poses_become_pybullet_enu_flu():
    # Level, nose north (NED yaw 0): ENU/FLU yaw pi/2; NED (1, 2, 3) is ENU (2, 1, -3).
    position, quaternion = ned_to_enu_poses(np.array([[1.0, 2.0, 3.0]]), np.array([[0.0, 0.0, 0.0, 1.0]]))
    np.testing.assert_allclose(position, [[2.0, 1.0, -3.0]])
    np.testing.assert_allclose(quaternion, [[0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)]], atol=1e-12)
    # Nose east (NED yaw pi/2): ENU yaw 0, the identity.
    _, quaternion = ned_to_enu_poses(np.zeros((1, 3)), np.array([[0.0, 0.0, math.sin(math.pi / 4),
                                                                  math.cos(math.pi / 4)]]))
    np.testing.assert_allclose(quaternion, [[0.0, 0.0, 0.0, 1.0]], atol=1e-12)


def test_a_short_synthetic_flight_becomes_an_mp4_of_the_expected_frames(tmp_path):
    # 0.2 s at 1 kHz climbing 1 m/s along z and drifting 2 m/s north (ENU): 7 frames at 30 per second.
    t = np.arange(201) * 1e-3
    position = np.column_stack([np.zeros_like(t), -9.0 + 2.0 * t, 0.3 + t])
    quaternion = np.tile([0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)], (len(t), 1))
    path = str(tmp_path / 'flight.mp4')
    count = render_flight(path, t, position, quaternion, 'arena', load_vehicle().urdf_path, width=64, height=48)
    assert count == 7
    assert os.path.isfile(path) and not os.path.exists(path + '.part')
    meta, frames = read_video(path)
    assert meta['size'] == (64, 48) and meta['fps'] == pytest.approx(30.0)
    assert len(frames) == 7
    assert all(f.shape == (48, 64, 3) for f in frames)
    assert frames[0].std() > 10  # a picture (ground, walls), not a blank frame


def test_the_uav_is_in_the_middle_of_the_chase_camera_frame():
    urdf = load_vehicle().urdf_path
    with FlightRenderer(None, urdf, 96, 64, ChaseCamera(distance=1.0, pitch=-30.0)) as renderer:
        empty_pose = renderer.frame([0.0, 0.0, 50.0], [0.0, 0.0, 0.0, 1.0])
        frame = renderer.frame([3.0, 4.0, 1.0], [0.0, 0.0, 0.0, 1.0])
    # Empty space: one background colour; the UAV covers the centre of the frame, whatever its position.
    background = empty_pose[0, 0].astype(int)
    changed = np.any(np.abs(frame.astype(int) - background) > 30, axis=2)
    assert changed[24:40, 36:60].mean() > 0.3
    assert changed[:8].mean() < 0.05 and changed[:, :8].mean() < 0.05


def test_write_video_refuses_frames_of_another_size_and_leaves_no_file(tmp_path):
    path = str(tmp_path / 'bad.mp4')
    frames = [np.zeros((32, 32, 3), np.uint8), np.zeros((32, 48, 3), np.uint8)]
    with pytest.raises(ValueError, match='frame 1'):
        write_video(path, frames)
    assert os.listdir(tmp_path) == []
    with pytest.raises(ValueError, match='no frame'):
        write_video(path, [])
    with pytest.raises(ValueError, match='does not exist'):
        write_video(str(tmp_path / 'missing' / 'x.mp4'), frames[:1])


def test_camera_and_gui_parameters_are_checked():
    with pytest.raises(ValueError, match='distance'):
        ChaseCamera(distance=0.0)
    with pytest.raises(ValueError, match='pitch'):
        ChaseCamera(pitch=-90.0)
    with pytest.raises(ValueError, match='rate'):
        ViewerOptions(rate=0.0)
    with pytest.raises(ValueError, match='even'):
        FlightRenderer(None, load_vehicle().urdf_path, 63, 48)
    config = SimulatorConfig().validate()
    assert (config.gui_rate, config.gui_follow, config.gui_camera) == (30.0, True, [3.0, 0.0, -25.0])
    with pytest.raises(ConfigError, match='gui_camera'):
        SimulatorConfig(gui_camera=[3.0, 0.0, 95.0]).validate()
    with pytest.raises(ConfigError, match='gui_rate'):
        SimulatorConfig(gui_rate=0.0).validate()
