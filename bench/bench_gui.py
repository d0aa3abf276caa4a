#!/usr/bin/env python3
"""Benchmark of the GUI and the flight video: what they cost the simulator, and how fast frames are made.

1. QuadSimulator steps per wall second hovering in the arena, headless, then with ``gui=True`` (the window's
   child process mirroring the pose, quad_control.sim.viewer), and the CPU the child uses meanwhile
   (a fraction of one core, from /proc). Needs an X display (e.g. ``Xvfb :99 &`` and ``DISPLAY=:99``); skipped
   without one.
2. TinyRenderer frames of the flight video (quad_control.sim.render.FlightRenderer): CPU ms per frame at a few
   sizes.

Usage (inside the environment: ``source script/env.sh``):
    [DISPLAY=:99 LIBGL_ALWAYS_SOFTWARE=1] python3 bench/bench_gui.py [--steps 5000] [--frames 10]
"""
import argparse
import math
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from quad_control.sim.render import FlightRenderer  # noqa: E402
from quad_control.sim.simulator import QuadSimulator  # noqa: E402
from quad_control.vehicle import GRAVITY, load_vehicle  # noqa: E402


def process_cpu(pid):
    """User + system CPU seconds of a process."""
    with open(f'/proc/{pid}/stat') as stream:
        fields = stream.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def steps_per_second(sim, steps):
    vehicle = sim.vehicle
    hover = vehicle.mass * GRAVITY
    sim.set_rotor_speeds([math.sqrt(hover / 4.0 / vehicle.motor_constant)] * 4)
    start = time.perf_counter()
    for _ in range(steps):
        sim.step(hover, (0.0, 0.0, 0.0))
    return steps / (time.perf_counter() - start)


def bench_gui(steps):
    vehicle = load_vehicle()
    print('== simulator steps (arena, hovering at 1 m)')
    with QuadSimulator(vehicle, world='arena', spawn_enu=(0.0, -9.0, 1.0)) as sim:
        print(f'  headless:  {steps_per_second(sim, steps):8.0f} steps/s')
    if not os.environ.get('DISPLAY'):
        print('  gui: skipped (no DISPLAY)')
        return
    start = time.perf_counter()
    with QuadSimulator(vehicle, world='arena', spawn_enu=(0.0, -9.0, 1.0), gui=True) as sim:
        opened = time.perf_counter() - start
        pid = sim.viewer._process.pid
        cpu, wall = process_cpu(pid), time.monotonic()
        rate = steps_per_second(sim, steps)
        share = (process_cpu(pid) - cpu) / (time.monotonic() - wall)
        print(f'  gui=True:  {rate:8.0f} steps/s; the window opened in {opened:.1f} s; its process used '
              f'{share:.2f} of a core while stepping')


def bench_frames(frames):
    urdf = load_vehicle().urdf_path
    print('== flight video frames (TinyRenderer, arena, the UAV at 1 m)')
    for width, height in ((320, 180), (640, 360), (1280, 720)):
        with FlightRenderer('arena', urdf, width, height) as renderer:
            start = time.process_time()
            for k in range(frames):
                renderer.frame([0.0, -9.0 + 0.1 * k, 1.0], [0.0, 0.0, 0.0, 1.0])
            print(f'  {width}x{height}: {(time.process_time() - start) / frames * 1e3:6.1f} ms CPU per frame')


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--steps', type=int, default=5000)
    parser.add_argument('--frames', type=int, default=10)
    args = parser.parse_args()
    bench_gui(args.steps)
    bench_frames(args.frames)


if __name__ == '__main__':
    main()
