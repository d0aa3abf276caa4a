"""Benchmark: real-time factor of the whole mission graph (simulator, planner, controller, manager, monitor)
with bag recording on, run as fast as possible. Prints simulated and wall durations and the RTF.

The lockstep loop hands a message between two processes 2,000 times per simulated second, so the figure
follows the machine's wake-up latency more than its arithmetic; a raw TCP ping-pong between two processes is
printed first as the machine's reference (the figures measured so far, each with its reference:
bench/README.md).

Usage (inside `source script/env.sh`): python3 bench/bench_mission.py [--controller PController] [--runs 1]
"""
import argparse
import os
import socket
import tempfile
import time

from quad_control.evaluation.runner import fly_mission


def ping_pong(round_trips=20000, size=700):
    """Round trips per second of a ``size``-byte message and a 56-byte answer over loopback TCP between two
    processes (TCP_NODELAY, blocking reads: what the lockstep does without ROS)."""
    server = socket.socket()
    server.bind(('127.0.0.1', 0))
    server.listen(1)
    pid = os.fork()
    if pid == 0:
        peer, _ = server.accept()
        peer.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        for _ in range(round_trips):
            peer.recv(65536)
            peer.sendall(b'a' * 56)
        os._exit(0)
    client = socket.create_connection(server.getsockname())
    client.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    message = b'q' * size
    start = time.perf_counter()
    for _ in range(round_trips):
        client.sendall(message)
        client.recv(65536)
    rate = round_trips / (time.perf_counter() - start)
    os.waitpid(pid, 0)
    client.close()
    server.close()
    return rate


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--controller', default='PController')
    parser.add_argument('--runs', type=int, default=1)
    args = parser.parse_args()
    print(f'machine reference: raw TCP ping-pong {ping_pong():.0f} round trips/s')
    for run in range(args.runs):
        with tempfile.TemporaryDirectory() as folder:
            result, _, wall = fly_mission(folder, f'controller:={args.controller}')
        print(f'run {run + 1}: completed={result["completed"]} simulated {result["sim_duration"]:.1f} s, '
              f'flight wall {result["wall_duration"]:.1f} s -> real-time factor {result["real_time_factor"]:.2f} '
              f'(whole launch incl. start-up and shutdown: {wall:.1f} s wall)')
    print(f'machine reference after: raw TCP ping-pong {ping_pong():.0f} round trips/s')


if __name__ == '__main__':
    main()
