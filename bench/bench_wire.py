#!/usr/bin/env python3
"""Benchmark of the wire-level speed-ups of quad_control.ros.wire against the plain rospy/genpy way (no master).

    python3 bench/bench_wire.py [--repeat 2000] [--points 21665]

Prints, best of 5 rounds, the time of: decoding one nav_msgs/Odometry into a RigidBodyState (genpy against
wire.raw_odometry), serialising one (genpy against ros.odometry.PackedOdometry), decoding and encoding the
mission's trajectory (genpy against wire.fast_trajectory and ros.plan_msgs.PackedTrajectory), and one 700-byte
write to a loopback socket whose reader, in another process, is blocked on it or naps as wire.batching's
subscribers do (the cost of a kernel wake-up charged to the writer).
``--ros``: an Odometry -> Wrench ping-pong between two processes over a private master
(bench/sim_echo_controller), with synchronous publishers (wire.publishers) and with rospy's queued ones.
"""
import argparse
import io
import multiprocessing
import os
import socket
import sys
import time

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.realpath(__file__)), '..'))
sys.path.insert(0, ROOT)


def best(fn, repeat, rounds=5):
    """Best mean time [s] of ``fn()`` over ``rounds`` rounds of ``repeat`` calls."""
    times = []
    for _ in range(rounds):
        start = time.perf_counter()
        for _ in range(repeat):
            fn()
        times.append((time.perf_counter() - start) / repeat)
    return min(times)


def odometry(repeat):
    import rospy
    from nav_msgs.msg import Odometry

    from quad_control.frames import euler_to_rotation
    from quad_control.ros.odometry import odometry_to_state, state_to_odometry
    from quad_control.ros.wire.raw_odometry import RawOdometry, odometry_state
    from quad_control.state import RigidBodyState

    state = RigidBodyState(position=np.array([1.0, -2.0, -0.5]), velocity=np.array([0.1, 0.2, -0.3]),
                           rotation=euler_to_rotation(0.05, -0.02, 1.2), angular_velocity=np.array([0.1, 0, 0]))
    packed = state_to_odometry(state, rospy.Time(12, 345))
    buff = io.BytesIO()
    packed.serialize(buff)
    raw = buff.getvalue()
    plain = Odometry().deserialize(raw)

    genpy_decode = best(lambda: odometry_to_state(Odometry().deserialize(raw)), repeat)
    wire_decode = best(lambda: odometry_state(RawOdometry().deserialize(raw).raw), repeat)
    print(f'odometry -> state: genpy {1e6 * genpy_decode:5.1f} us, wire.raw_odometry {1e6 * wire_decode:5.1f} us')

    def serialise(msg):
        out = io.BytesIO()
        msg.serialize(out)

    genpy_write = best(lambda: serialise(plain), repeat)
    packed_write = best(lambda: serialise(packed), repeat)
    print(f'odometry serialise: genpy {1e6 * genpy_write:5.1f} us, PackedOdometry {1e6 * packed_write:5.1f} us')


def trajectory(points):
    from quad_control.msg import Trajectory
    from quad_control.planning.trajectory import TrajectoryArrays
    from quad_control.ros.plan_msgs import PackedTrajectory
    from quad_control.ros.trajectory_msgs import trajectory_to_msg
    from quad_control.ros.wire.fast_trajectory import FastTrajectory

    rng = np.random.default_rng(0)
    traj = TrajectoryArrays(np.full(points, 0.0034), rng.random((points, 3)), rng.random(points),
                            rng.random((points, 3)), rng.random(points), rng.random((points, 3)), rng.random(points))

    def serialised(msg):
        out = io.BytesIO()
        msg.serialize(out)
        return out.getvalue()

    raw = serialised(PackedTrajectory(traj))
    genpy_decode = best(lambda: Trajectory().deserialize(raw), 1, rounds=3)
    fast_decode = best(lambda: FastTrajectory().deserialize(raw), 3)
    genpy_encode = best(lambda: serialised(trajectory_to_msg(traj)), 1, rounds=3)
    packed_encode = best(lambda: serialised(PackedTrajectory(traj)), 3)
    print(f'trajectory of {points} points, decode: genpy {1e3 * genpy_decode:6.1f} ms, FastTrajectory '
          f'{1e3 * fast_decode:5.2f} ms; build + serialise: genpy {1e3 * genpy_encode:6.1f} ms, '
          f'PackedTrajectory {1e3 * packed_encode:5.2f} ms')


def _reader(sock, nap, stop):
    sock.setblocking(True)
    while not stop.is_set():
        try:
            if not sock.recv(1 << 20):
                return
        except OSError:
            return
        if nap:
            time.sleep(nap)


def socket_writes(count=20000, nap=0.01):
    """Mean time [s] of a 700-byte ``sendall`` with the reader blocked on the socket, and napping."""
    results = []
    for reader_nap in (0.0, nap):
        server = socket.socket()
        server.bind(('127.0.0.1', 0))
        server.listen(1)
        stop = multiprocessing.Event()
        client = socket.create_connection(server.getsockname())
        client.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        client.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 1 << 20)
        peer, _ = server.accept()
        peer.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        proc = multiprocessing.Process(target=_reader, args=(peer, reader_nap, stop), daemon=True)
        proc.start()
        payload = b'x' * 700
        time.sleep(0.2)
        times = np.empty(count)
        for k in range(count):
            start = time.perf_counter()
            client.sendall(payload)
            times[k] = time.perf_counter() - start
            # 50 us apart (a lockstep step is 150-300 us): a blocked reader is back on its socket before the
            # next write, and a napping one finds about 200 messages (140 kB) in its buffer.
            deadline = time.perf_counter() + 5e-5
            while time.perf_counter() < deadline:
                pass
        stop.set()
        client.close()
        proc.join(timeout=2.0)
        peer.close()
        server.close()
        results.append(float(np.median(times)))
    print(f'700-byte write to a loopback socket: reader blocked on it {1e6 * results[0]:5.1f} us, reader napping '
          f'{1e3 * nap:.0f} ms between reads {1e6 * results[1]:5.1f} us (median of {count})')


def ping_pong(steps=10000):
    """Round trips per wall second with synchronous and with queued publishers at both ends."""
    from bench_simulator import RosSession, first_rate

    echo = [sys.executable, os.path.join(ROOT, 'bench', 'sim_echo_controller')]
    rates = {}
    for label, queue in (('synchronous (queue_size=None)', 0), ('queued (queue_size=10)', 10)):
        session = RosSession()
        try:
            session.start(echo + ['_mode:=pong', '__name:=bench_pong', f'_queue_size:={queue}'])
            time.sleep(2.0)
            ping = session.start(echo + ['_mode:=ping', f'_steps:={steps}', '__name:=bench_ping',
                                         f'_queue_size:={queue}'], output=True)
            rates[label] = first_rate(ping, timeout=steps / 300.0 + 60)
        finally:
            session.close()
    print('Odometry -> Wrench ping-pong between two processes: ' +
          ', '.join(f'{label} {rate} round trips/s' for label, rate in rates.items()))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--repeat', type=int, default=2000)
    parser.add_argument('--points', type=int, default=21665, help='trajectory points (the mission: 21665)')
    parser.add_argument('--ros', action='store_true', help='also the ping-pong over a private master')
    args = parser.parse_args()
    odometry(args.repeat)
    trajectory(args.points)
    socket_writes()
    if args.ros:
        ping_pong()


if __name__ == '__main__':
    main()
