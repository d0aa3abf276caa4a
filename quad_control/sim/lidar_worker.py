"""The LIDAR cast in a process of its own, off the lockstep's critical path.

Cast on the stepping thread, one sector per physics step (:class:`quad_control.sim.lidar.SlicedLidar`), the
LIDAR took 0.86-0.89 ms per step at 0.8 deg (bench/bench_explore.py): several times the physics step, so the
exploring mission could not reach 1x real time. The rays see only the world's static bodies, and those never
move, so a copy of the world in another PyBullet client answers them as well: the stepping thread records the
body pose of each step (12 floats), hands a finished revolution's poses to the child, and the child casts the
whole revolution in one batched ray test (:func:`quad_control.sim.lidar.cast_revolution`: the same sectors
from the same poses and the same noise draws as the sliced cast) while the simulation goes on. A scan is
published when the child answers, stamped with the simulated time of its last pose.

At most ``max_pending`` revolutions are in the child at once; the next submission waits for the oldest answer,
so no scan is ever dropped and a run's scans do not depend on the machine's load (the simulation waits
instead). Measured: a revolution of 7,200 rays on the arena costs 15 ms in the child (86 ms as 100 sectors on
the stepping thread: the batch saves the per-call overhead); on a machine loaded by other work the niced child
took up to 140 ms, hence four revolutions of slack. The child ends with its parent (its standard input
closes).

Wire format, little-endian: a request is ``<II`` (scan index, steps S) then S x 12 float64 (position (3,) world
ENU, rotation (9,) row-major body FLU -> world ENU); an answer is ``<IIId`` (scan index, points M, rays, the
child's cast time [s]) then 12 float64 (the sensor origin and rotation of the last pose) and M x 3 float32 (the
points in the sensor frame). The child writes :data:`READY` once the world is loaded.

``python3 -m quad_control.sim.lidar_worker OPTIONS_JSON`` is the child.
"""
from __future__ import annotations

import json
import os
import signal
import struct
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import asdict

import numpy as np

from quad_control.sim.lidar import LidarSpec, Scan, cast_revolution, pybullet_caster

READY = b'LIDR'
START_TIMEOUT = 60.0
"""Longest wait [s, wall] for the child to load the world."""
_REQUEST = struct.Struct('<II')
_ANSWER = struct.Struct('<IIId')


def _read_exactly(stream, size: int) -> bytes | None:
    """``size`` bytes from a binary stream; None at its end."""
    chunks, left = [], size
    while left:
        chunk = stream.read(left)
        if not chunk:
            return None
        chunks.append(chunk)
        left -= len(chunk)
    return b''.join(chunks)


def serve(options: dict, requests, answers) -> int:
    """The child's loop: load the world, then answer every revolution's poses read from ``requests`` with its
    scan on ``answers``, until the end of ``requests``; returns 0."""
    import pybullet

    from quad_control.world import parse_sdf, resolve_world, spawn_in_pybullet

    client = pybullet.connect(pybullet.DIRECT)
    spawn_in_pybullet(parse_sdf(resolve_world(options['world'])), client)
    if options.get('ground'):  # the simulator's ``~ground``: the plane z = 0 it adds to the world
        pybullet.createMultiBody(baseMass=0.0, physicsClientId=client,
                                 baseCollisionShapeIndex=pybullet.createCollisionShape(pybullet.GEOM_PLANE,
                                                                                      physicsClientId=client))
    spec = LidarSpec(**options['spec'])
    steps, offset = int(options['steps_per_scan']), options['offset']
    rng = np.random.default_rng(options['seed']) if spec.noise > 0 else None
    cast = pybullet_caster(client)
    answers.write(READY)
    answers.flush()
    while True:
        header = _read_exactly(requests, _REQUEST.size)
        if header is None:
            return 0
        index, count = _REQUEST.unpack(header)
        poses = np.frombuffer(_read_exactly(requests, count * 96) or b'', dtype='<f8')
        if len(poses) != count * 12 or count != steps:
            print(f'lidar_worker: malformed request for scan {index} ({count} poses, expected {steps})',
                  file=sys.stderr)
            return 1
        poses = poses.reshape(count, 12)
        start = time.perf_counter()
        scan = cast_revolution(spec, steps, cast, poses[:, :3], poses[:, 3:], rng, offset)
        elapsed = time.perf_counter() - start
        points = np.ascontiguousarray(scan.points, dtype='<f4')
        answers.write(_ANSWER.pack(index, len(points), scan.rays, elapsed))
        answers.write(np.concatenate([scan.position, scan.rotation.ravel()]).astype('<f8').tobytes())
        answers.write(points.tobytes())
        answers.flush()


class LidarWorker:
    """The parent's side: starts the child for ``world`` (plus the plane z = 0 with ``ground``) and calls
    ``on_scan(index, scan, cast_seconds)`` from a reader thread for every answer, or ``on_error(text)`` once if
    the child ends first.

    Raises RuntimeError when the child does not start (its standard error is in the message).
    """

    def __init__(self, world: str, spec: LidarSpec, steps_per_scan: int, seed: int,
                 offset: tuple[float, float, float], on_scan: Callable[[int, Scan, float], None],
                 on_error: Callable[[str], None], max_pending: int = 4, ground: bool = False) -> None:
        options = {'world': world, 'spec': asdict(spec), 'steps_per_scan': steps_per_scan, 'seed': seed,
                   'offset': list(offset), 'ground': ground}
        self.steps_per_scan = steps_per_scan
        self._on_scan, self._on_error = on_scan, on_error
        self._pending = threading.Semaphore(max_pending)
        self._closing = False
        self.stderr = b''  # the child's standard error, its last 4,000 bytes
        self._proc = subprocess.Popen([sys.executable, '-m', 'quad_control.sim.lidar_worker', json.dumps(options)],
                                      stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        assert self._proc.stdin is not None and self._proc.stdout is not None and self._proc.stderr is not None
        self._stdin, self._stdout, self._stderr = self._proc.stdin, self._proc.stdout, self._proc.stderr
        ready = self._wait_ready()
        if ready != READY:
            self._proc.kill()
            error = self._stderr.read().decode(errors='replace').strip()
            raise RuntimeError(f'the LIDAR process did not start: {error or "no answer"}')
        self._errors = threading.Thread(target=self._drain_errors, name='lidar-stderr', daemon=True)
        self._errors.start()
        self._reader = threading.Thread(target=self._read, name='lidar-answers', daemon=True)
        self._reader.start()

    def _wait_ready(self) -> bytes | None:
        got: list[bytes | None] = [None]

        def read() -> None:
            got[0] = _read_exactly(self._stdout, len(READY))

        thread = threading.Thread(target=read, daemon=True)
        thread.start()
        thread.join(START_TIMEOUT)
        return got[0]

    @property
    def pid(self) -> int:
        return self._proc.pid

    def _drain_errors(self) -> None:
        for line in self._stderr:
            self.stderr = (self.stderr + line)[-4000:]

    def _read(self) -> None:
        stream = self._stdout
        while True:
            header = _read_exactly(stream, _ANSWER.size)
            if header is None:
                break
            index, count, rays, elapsed = _ANSWER.unpack(header)
            pose = np.frombuffer(_read_exactly(stream, 96) or b'', dtype='<f8')
            points = np.frombuffer(_read_exactly(stream, count * 12) or b'', dtype='<f4')
            if len(pose) != 12 or len(points) != count * 3:
                break
            self._pending.release()
            self._on_scan(index, Scan(points=points.reshape(count, 3).astype(float), position=pose[:3],
                                      rotation=pose[3:].reshape(3, 3), rays=rays), elapsed)
        if not self._closing:
            self._proc.wait(timeout=5.0)
            code = self._proc.returncode
            detail = self.stderr.decode(errors='replace').strip().splitlines()
            # Its standard error says why only when it failed by itself (PyBullet's warnings come before).
            why = (f'killed by signal {-code}' if code < 0 else
                   f'exit status {code}' + (f': {detail[-1]}' if code and detail else ''))
            self._on_error(f'the LIDAR process ended ({why})')
        self._pending.release()  # a submitter waiting for an answer that cannot come goes on

    def submit(self, index: int, positions: np.ndarray, rotations: np.ndarray) -> bool:
        """Hand revolution ``index`` (poses (S, 3) and (S, 3, 3) or (S, 9)) to the child, waiting while
        ``max_pending`` are unanswered; False when the child is gone."""
        if self._proc.poll() is not None or self._closing:
            return False
        self._pending.acquire()
        if self._proc.poll() is not None:
            return False
        poses = np.concatenate([np.asarray(positions, dtype='<f8').reshape(-1, 3),
                                np.asarray(rotations, dtype='<f8').reshape(-1, 9)], axis=1)
        try:
            self._stdin.write(_REQUEST.pack(index, len(poses)) + poses.tobytes())
            self._stdin.flush()
        except (BrokenPipeError, OSError, ValueError):
            return False
        return True

    def close(self, timeout: float = 5.0) -> None:
        """Let the child answer what it has, then end it."""
        self._closing = True
        try:
            self._stdin.close()
        except (BrokenPipeError, OSError):
            pass
        try:
            self._proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self._proc.wait()
        self._reader.join(timeout)


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print('usage: python3 -m quad_control.sim.lidar_worker OPTIONS_JSON', file=sys.stderr)
        return 2
    os.nice(5)  # the lockstep's two processes come first
    # roslaunch stops a node by SIGINT to its process group, and a terminal's Ctrl-C reaches the whole
    # foreground group: the child would die before its parent, which then reported a LIDAR failure at every
    # normal shutdown. It ends when its parent closes its standard input, or dies (the pipe closes too).
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # PyBullet prints to file descriptor 1 from C (its build time, importer warnings): the answers get a
    # descriptor of their own and 1 goes to standard error.
    answers = os.fdopen(os.dup(1), 'wb')
    os.dup2(2, 1)
    return serve(json.loads(args[0]), sys.stdin.buffer, answers)


if __name__ == '__main__':
    sys.exit(main())
