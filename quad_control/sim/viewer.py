"""The PyBullet GUI, decoupled from the lockstep: a window in a process of its own mirroring the UAV's pose.

In PyBullet's GUI mode the physics client renders inside its own calls (every command waits for the frame being
drawn): with the lockstep's 1,000 steps per simulated second, each carrying a few PyBullet calls, a software
renderer made the mission run at 0.01x real time (0.468 s simulated in 46 s wall), and the controller's
failsafe fired on the stalls. Here the physics always runs in a DIRECT client, exactly as headless (a GUI run
flies bit for bit as a headless one); :class:`GuiViewer` starts a child process with a GUI client holding a
visual copy of the scene (:func:`quad_control.sim.render.build_scene`), and a thread of the simulator's
process writes the UAV's latest pose to the child's standard input ``rate`` times per wall second. The child
draws the newest pose it has read (the lockstep never waits for it), the side panels and the three camera
previews hidden,
and with ``follow`` keeps the camera at ``camera``'s distance, yaw and pitch from the UAV (the GUI answers
camera queries a few frames late, so the mouse's changes cannot be kept; without ``follow`` the camera is set
once, at the spawn, and is the mouse's).

Closing the window ends the child only: the simulation goes on headless, and :meth:`GuiViewer.alive` says so.
The child ends with its parent (its standard input closes). ``python3 -m quad_control.sim.viewer OPTIONS_JSON
READY_FD`` is the child; it reads lines ``pose t x y z qx qy qz qw``, ``ground_plane`` and ``close``.
"""
from __future__ import annotations

import json
import os
import select
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field

from quad_control.sim.render import ChaseCamera

PoseSource = Callable[[], tuple[float, Sequence[float], Sequence[float]]]
"""Returns ``(t [s], position (3,) world ENU [m], quaternion (x, y, z, w) body FLU -> world ENU)``."""
NICE = 19
"""Scheduling niceness of the child where SCHED_IDLE is refused: the window is for looking, the lockstep's two
processes come first (each of the lockstep's hand-offs waits for a free core)."""
START_TIMEOUT = 60.0
"""Longest wait [s, wall] for the window to open (a software renderer loading the scene)."""
READY = 'ready'
"""What the child prints once its window shows the scene."""


@dataclass(frozen=True)
class ViewerOptions:
    """How the GUI draws.

    Attributes
    ----------
    rate : [Hz, wall] frames drawn per second (each shows the newest pose).
    follow : the camera's target follows the UAV.
    camera : the initial camera (distance [m], yaw [deg], pitch [deg] around the UAV at spawn).
    """

    rate: float = 30.0
    follow: bool = True
    camera: ChaseCamera = field(default_factory=ChaseCamera)

    def __post_init__(self) -> None:
        if not 0 < self.rate <= 240:
            raise ValueError(f'the GUI rate must be within (0, 240] Hz, got {self.rate!r}')


def _read_lines(stream, pending: bytearray) -> list[str] | None:
    """The complete lines available on a non-blocking stream; None at its end."""
    while select.select([stream], [], [], 0.0)[0]:
        chunk = os.read(stream.fileno(), 65536)
        if not chunk:
            return None
        pending.extend(chunk)
    *lines, rest = bytes(pending).split(b'\n')
    pending[:] = rest
    return [line.decode() for line in lines]


def _commands(lines: list[str], client: int) -> tuple[list[float] | None, bool]:
    """The newest pose ``[x, y, z, qx, qy, qz, qw]`` of the lines read (None: none), and whether to close."""
    from quad_control.sim.render import add_ground

    pose = None
    for line in lines:
        words = line.split()
        if words[:1] == ['close']:
            return pose, True
        if words[:1] == ['ground_plane']:
            add_ground(client)
        elif words[:1] == ['pose'] and len(words) == 9:
            pose = [float(w) for w in words[2:]]
    return pose, False


def run_viewer(world: str | None, urdf_path: str, options: ViewerOptions, ready_fd: int, stream=None) -> int:
    """The child's loop: a GUI client drawing the newest pose read from ``stream`` (stdin) ``options.rate``
    times per second, until ``close``, the end of the stream, or its window closing; returns 0."""
    import pybullet

    from quad_control.sim.render import build_scene

    stream = stream or sys.stdin
    client = pybullet.connect(pybullet.GUI)
    if client < 0:
        print('cannot open the PyBullet GUI', file=sys.stderr)
        return 1
    for flag in (pybullet.COV_ENABLE_GUI, pybullet.COV_ENABLE_RGB_BUFFER_PREVIEW,
                 pybullet.COV_ENABLE_DEPTH_BUFFER_PREVIEW, pybullet.COV_ENABLE_SEGMENTATION_MARK_PREVIEW,
                 pybullet.COV_ENABLE_RENDERING):
        pybullet.configureDebugVisualizer(flag, 0, physicsClientId=client)
    uav = build_scene(client, world, urdf_path)
    pybullet.configureDebugVisualizer(pybullet.COV_ENABLE_RENDERING, 1, physicsClientId=client)
    cam, period = options.camera, 1.0 / options.rate
    first, pending = True, bytearray()
    os.write(ready_fd, READY.encode())
    os.close(ready_fd)
    try:
        while pybullet.isConnected(physicsClientId=client):
            start = time.monotonic()
            lines = _read_lines(stream, pending)
            if lines is None:
                return 0
            pose, close = _commands(lines, client)
            if close:
                return 0
            if pose is not None:
                position, quaternion = pose[:3], pose[3:]
                pybullet.resetBasePositionAndOrientation(uav, position, quaternion, physicsClientId=client)
                if first or options.follow:
                    # The GUI answers camera queries a few frames late: the camera is set, never read back.
                    pybullet.resetDebugVisualizerCamera(cam.distance, cam.yaw, cam.pitch, position,
                                                        physicsClientId=client)
                    first = False
            time.sleep(max(0.0, period - (time.monotonic() - start)))
    except pybullet.error:
        pass  # the window was closed
    finally:
        if pybullet.isConnected(physicsClientId=client):
            pybullet.disconnect(physicsClientId=client)
    return 0


class GuiViewer:
    """The GUI window of a simulation (see the module docstring).

    Parameters
    ----------
    world, urdf_path : the scene (as :func:`quad_control.sim.render.build_scene`).
    source : the UAV's latest pose (called from the viewer's feeder thread: reads only).
    options : rate, follow, camera.
    start_timeout : longest wait [s, wall] for the window; RuntimeError when it does not open.
    """

    def __init__(self, world: str | None, urdf_path: str, source: PoseSource, options: ViewerOptions | None = None,
                 start_timeout: float = START_TIMEOUT) -> None:
        self.options = options or ViewerOptions()
        self._source = source
        self._stop = threading.Event()
        self._lock = threading.Lock()  # one writer at a time on the child's stdin
        config = {'world': world, 'urdf_path': urdf_path, 'rate': self.options.rate,
                  'follow': self.options.follow, 'camera': asdict(self.options.camera)}
        # PyBullet's own messages go to this process's output; the child says it is ready on a pipe of its own.
        ready_read, ready_write = os.pipe()
        # Mesa's software renderer would start a thread per core for the window: one does at this size.
        env = dict(os.environ, LP_NUM_THREADS=os.environ.get('LP_NUM_THREADS', '1'))
        try:
            self._process = subprocess.Popen(
                [sys.executable, '-m', 'quad_control.sim.viewer', json.dumps(config), str(ready_write)],
                stdin=subprocess.PIPE, text=True, pass_fds=(ready_write,), env=env)
        finally:
            os.close(ready_write)
        self.poses = 0
        try:
            deadline = time.monotonic() + start_timeout
            while not select.select([ready_read], [], [], 0.2)[0]:
                if self._process.poll() is not None or time.monotonic() > deadline:
                    self.close()
                    raise RuntimeError('the PyBullet GUI did not open (no usable X display or OpenGL?)')
            if os.read(ready_read, 64).decode().strip() != READY:
                self.close()
                raise RuntimeError('the PyBullet GUI ended while opening')
        finally:
            os.close(ready_read)
        self._send_pose()  # the spawn pose is the first thing shown
        self._feeder = threading.Thread(target=self._feed, name='gui-feeder', daemon=True)
        self._feeder.start()

    def _send(self, line: str) -> bool:
        stdin = self._process.stdin
        assert stdin is not None
        with self._lock:
            try:
                stdin.write(line + '\n')
                stdin.flush()
                return True
            except (BrokenPipeError, OSError, ValueError):
                return False  # the window is closed

    def _send_pose(self) -> bool:
        t, position, quaternion = self._source()
        self.poses += 1
        return self._send('pose ' + ' '.join(repr(float(v)) for v in (t, *position, *quaternion)))

    def _feed(self) -> None:
        period = 1.0 / self.options.rate
        while not self._stop.wait(period):
            if not self._send_pose():
                if not self._stop.is_set():
                    print('quad_control: the PyBullet GUI window was closed; the simulation goes on without it',
                          file=sys.stderr, flush=True)
                return

    @property
    def alive(self) -> bool:
        """The window is open."""
        return self._process.poll() is None

    def add_ground_plane(self) -> None:
        """Show the plane z = 0 that the simulator added."""
        self._send('ground_plane')

    def close(self, timeout: float = 5.0) -> None:
        """Close the window and end the child (idempotent)."""
        self._stop.set()
        if self.alive:
            self._send('close')
            try:
                self._process.wait(timeout)
            except subprocess.TimeoutExpired:
                self._process.terminate()
                self._process.wait(timeout)
        try:
            if self._process.stdin is not None:
                self._process.stdin.close()
        except (BrokenPipeError, OSError):
            pass


def idle_priority() -> str:
    """Run this process (and the threads it starts afterwards) only on CPU time nothing else wants.

    PyBullet's GUI thread never sleeps: its loop polls with ``usleep(0)`` and redraws every 4 ms whatever
    ``rate`` says (no vsync under Xvfb or a software renderer), so the child takes every core cycle it is given
    (measured: 0.9-1.3 cores alone with Mesa's llvmpipe). Under SCHED_IDLE it gets only what the lockstep and
    the other nodes leave, and a waking lockstep process preempts it at once, where under nice 10 it still
    held a share. Returns the policy set: 'idle', or 'nice' where SCHED_IDLE is refused.
    """
    try:
        os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))
        return 'idle'
    except (AttributeError, OSError):
        os.nice(NICE)
        return 'nice'


def main(argv: list[str] | None = None) -> int:
    """The child process: ``python3 -m quad_control.sim.viewer '{"world": ..., "urdf_path": ..., ...}' READY_FD``."""
    args = argv or sys.argv[1:]
    idle_priority()
    # A Ctrl-C reaches the whole process group: this window ends when its simulator closes it, or with it.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    config = json.loads(args[0])
    options = ViewerOptions(config['rate'], config['follow'], ChaseCamera(**config['camera']))
    return run_viewer(config['world'], config['urdf_path'], options, int(args[1]))


if __name__ == '__main__':
    sys.exit(main())
