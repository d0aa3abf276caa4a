#!/usr/bin/env python3
"""Benchmark of the simulator: prints simulated steps per wall second.

1. The core alone (QuadSimulator, no ROS): hovering in the air and resting on the ground of the arena, for
   several PyBullet sub-step counts, and the per-call cost of the pieces of a step.
2. The Simulator node in lockstep with a minimal echo controller (bench/sim_echo_controller answering each
   odometry with the hover wrench) over real ROS transport, on a private master; rtf 0.
3. The transport's own limit: a bare rospy Odometry -> Wrench ping-pong between two processes.

Usage (inside the environment: ``source script/env.sh``):
    python3 bench/bench_simulator.py [--steps 15000] [--core-only | --ros-only] [--profile FILE.prof]
``--profile`` runs the node under cProfile and prints its top functions (the numbers are then slower).
"""
import argparse
import math
import os
import pstats
import re
import subprocess
import sys
import time
import timeit

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from quad_control.evaluation.runner import free_port  # noqa: E402
from quad_control.sim.simulator import QuadSimulator  # noqa: E402
from quad_control.vehicle import GRAVITY, load_vehicle  # noqa: E402


def bench_core(steps):
    vehicle = load_vehicle()
    hover = vehicle.mass * GRAVITY
    w = math.sqrt(hover / 4.0 / vehicle.motor_constant)
    print('== core (QuadSimulator, arena world, no ROS)')
    for substeps in (10, 5, 1):
        with QuadSimulator(vehicle, world='arena', spawn_enu=(0.0, -9.0, 3.0), substeps=substeps) as sim:
            sim.set_rotor_speeds([w] * 4)
            start = time.perf_counter()
            for _ in range(steps):
                sim.step(hover, (0.0, 0.0, 0.0))
            air = steps / (time.perf_counter() - start)
            sim.reset(spawn_enu=(0.0, -9.0, 0.0))
            start = time.perf_counter()
            for _ in range(steps):
                sim.step(0.0, (0.0, 0.0, 0.0))
            ground = steps / (time.perf_counter() - start)
        print(f'  substeps {substeps:2d}: {air:8.0f} steps/s hovering, {ground:8.0f} steps/s resting on the ground')
    with QuadSimulator(vehicle, world='arena', spawn_enu=(0.0, -9.0, 3.0)) as sim:
        calls = {
            'step (substeps 10, in the air)': lambda: sim.step(hover, (0.0, 0.0, 0.0)),
            'allocation.speeds': lambda: sim.allocation.speeds(hover, 0.0, 0.0, 0.0),
            'motors.step': lambda: sim.motors.step([w, w, w, w]),
            'state() (RigidBodyState NED)': sim.state,
            'raw_enu()': sim.raw_enu,
            'contacts()': sim.contacts,
        }
        for name, call in calls.items():
            n = 5000
            print(f'  {name:32s} {timeit.timeit(call, number=n) / n * 1e6:7.2f} us')


class RosSession:
    """A private master and the processes started on it (each ended by its own pid)."""

    def __init__(self):
        self.env = dict(os.environ, ROS_MASTER_URI=f'http://127.0.0.1:{free_port()}',
                        PYTHONPATH=ROOT + os.pathsep + os.environ.get('PYTHONPATH', ''))
        self.procs = []
        port = self.env['ROS_MASTER_URI'].rsplit(':', 1)[1]
        self.start(['rosmaster', '--core', '-p', port])
        for _ in range(100):
            if subprocess.run(['rosparam', 'set', '/use_sim_time', 'true'], env=self.env,
                              capture_output=True).returncode == 0:
                break
            time.sleep(0.1)

    def start(self, cmd, output=False):
        proc = subprocess.Popen(cmd, env=self.env, stdout=subprocess.PIPE if output else subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, text=True)
        self.procs.append(proc)
        return proc

    def close(self):
        for proc in reversed(self.procs):
            if proc.poll() is None:
                proc.terminate()
                try:
                    proc.wait(10)
                except subprocess.TimeoutExpired:
                    proc.kill()


def cpu_seconds(pid):
    """User + system CPU time [s] of a process so far (Linux /proc)."""
    with open(f'/proc/{pid}/stat') as stream:
        fields = stream.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def first_rate(proc, timeout):
    """The rate printed by sim_echo_controller, or None."""
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
    match = re.search(r': (\d+) per wall second', out or '')
    return int(match.group(1)) if match else None


def bench_ros(steps, profile, repeat):
    echo = [sys.executable, os.path.join(ROOT, 'bench', 'sim_echo_controller')]
    print('== Simulator node in lockstep with bench/sim_echo_controller (rtf 0, real ROS transport)')
    rates = []
    for _ in range(repeat):
        session = RosSession()
        try:
            node = [sys.executable] + (['-m', 'cProfile', '-o', profile] if profile else []) + [
                os.path.join(ROOT, 'script', 'Simulator'), '__name:=bench_simulator', '_rtf:=0',
                '_wait_for_controller:=true', '_spawn:=[0.0, -9.0, 4.0]', '_world:=arena']
            sim = session.start(node)
            time.sleep(4.0)  # start-up (imports, PyBullet, world) done: the node now waits for a controller
            cpu0 = cpu_seconds(sim.pid)
            controller = session.start(echo + ['_mode:=echo', f'_steps:={steps}', '_warmup:=1'], output=True)
            rate = first_rate(controller, timeout=steps / 500.0 + 60)
            cpu = (cpu_seconds(sim.pid) - cpu0) / steps
            rates.append(rate or 0)
            print(f'  lockstep: {rate} simulated steps per wall second ({(rate or 0) / 1000.0:.1f}x real time at '
                  f'1 kHz); Simulator CPU {cpu * 1e6:.0f} us per step')
            sim.send_signal(2)  # SIGINT: lets cProfile write its file
            sim.wait(20)
        finally:
            session.close()
    print(f'  best {max(rates)}, median {sorted(rates)[len(rates) // 2]} steps per wall second')
    if profile:
        print(f'  profile of the node ({profile}), top 15 by own time:')
        pstats.Stats(profile).sort_stats('tottime').print_stats(15)

    print('== bare rospy ping-pong (Odometry -> Wrench, two processes)')
    session = RosSession()
    try:
        session.start(echo + ['_mode:=pong', '__name:=bench_pong'])
        time.sleep(2.0)
        ping = session.start(echo + ['_mode:=ping', f'_steps:={steps}', '__name:=bench_ping'], output=True)
        rate = first_rate(ping, timeout=steps / 500.0 + 60)
        print(f'  ping-pong: {rate} round trips per wall second')
    finally:
        session.close()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--steps', type=int, default=15000)
    parser.add_argument('--core-only', action='store_true')
    parser.add_argument('--ros-only', action='store_true')
    parser.add_argument('--profile', default='')
    parser.add_argument('--repeat', type=int, default=3, help='lockstep runs (the machine is shared: noisy)')
    args = parser.parse_args()
    if not args.ros_only:
        bench_core(args.steps)
    if not args.core_only:
        bench_ros(args.steps, args.profile, args.repeat)


if __name__ == '__main__':
    main()
