"""The Simulator node's stepping protocol: handshake, lockstep, missed deadlines, controller lost, shutdown.

:class:`SteppingRunner` decides which thread applies each physics step and with which command; everything it
touches is injected (``step``, ``publish``, ``connected``, ``is_shutdown``, ``failsafe``, ``on_fault`` and the
:class:`~quad_control.sim.lockstep.LockstepGate`'s clock), so it runs under pytest without ROS.

Contract (two threads: the stepping thread runs :meth:`handshake` then :meth:`run`; the command subscriber's
thread calls :meth:`on_command`):

- **Handshake**: t = 0 is published until the controller answers; the answer is the first step's command.
- **Lockstep**: after each step the gate is armed and the state published; the answer's thread applies the
  next step (:meth:`on_command` returns True when it did). After ``lockstep_timeout`` (wall) without an answer
  the stepping thread applies the last valid command (a *missed deadline*); while the controller stays
  silent, the following deadlines are ``silent_timeout`` (immediate when its connection is gone: a dead
  controller must not make each step wait the full timeout), and a late answer pairs with the newest
  odometry and ends that.
- **Bad answers** (``on_command(..., problem=...)``) answer their odometry, but the step applies the last valid
  command; they are reported as :attr:`Fault.BAD_COMMAND`, at most once per ``BAD_REPORT_STEPS`` steps.
- **Controller lost**: ``lost_steps`` consecutive steps without a valid answer (missed or bad) declare the
  paired controller lost, once (:attr:`Fault.CONTROLLER_LOST`); from then on the stepping thread applies
  ``failsafe()`` at every step, paced by ``step``, and ignores the lost controller's commands.
- **No controller** (none connected and none answered yet, or ``lockstep`` off): the stepping thread steps
  on its own with the last command (motors off until the first).
- **Shutdown**: :meth:`stop` (rospy's shutdown hook) waits for the step in progress; no step nor publish
  follows, and :meth:`run` returns within ``poll`` seconds of ``is_shutdown()`` becoming true.
"""
from __future__ import annotations

import enum
import threading
import time
from collections.abc import Callable

from quad_control.sim.commands import Fault
from quad_control.sim.lockstep import LockstepGate

Command = tuple  # (u_T [N], (tau_x, tau_y, tau_z) body FRD [N m])
BAD_REPORT_STEPS = 1000
"""Bad commands are reported at most once per this many steps (with their count so far)."""


class Mode(enum.Enum):
    """What drives the steps."""

    STARTING = 'starting'
    """Before :meth:`SteppingRunner.start`: nothing steps (the handshake's answers are only recorded)."""
    RUNNING = 'running'
    """Lockstep with the controller, or stepping alone while there is none."""
    FAILSAFE = 'failsafe'
    """The controller is lost: the failsafe law flies."""
    STOPPED = 'stopped'


class SteppingRunner:
    """The stepping protocol of the module docstring.

    Parameters
    ----------
    gate : the lockstep gate (its ``command`` is the last valid command).
    step : applies one physics step with a command, and paces it.
    publish : publishes the state after a step.
    connected : True while a controller publishes commands and reads the odometry.
    is_shutdown : True once the node shuts down.
    failsafe : the failsafe command for the current state.
    on_fault : reports a fault ``(fault, detail)`` (log and topic).
    lockstep : wait for the controller's answers (else apply commands as they come).
    lost_steps : consecutive steps without a valid answer that declare the controller lost (>= 1).
    dt : physics step [s] (for the messages).
    silent_timeout : deadline [s, wall] of the steps that follow a missed one.
    poll : longest wait [s, wall] of the stepping thread before it looks at ``is_shutdown`` again.
    sleep : sleeping function [s] (injected for tests).
    """

    def __init__(self, gate: LockstepGate, step: Callable[[Command], None], publish: Callable[[], None],
                 connected: Callable[[], bool], is_shutdown: Callable[[], bool], failsafe: Callable[[], Command],
                 on_fault: Callable[[Fault, str], None], lockstep: bool = True, lost_steps: int = 250,
                 dt: float = 1e-3, silent_timeout: float = 0.01, poll: float = 0.1,
                 sleep: Callable[[float], None] = time.sleep):
        if not (isinstance(lost_steps, int) and lost_steps >= 1):
            raise ValueError(f'lost_steps must be an integer >= 1, got {lost_steps!r}')
        self.gate = gate
        self._step, self._publish, self._connected = step, publish, connected
        self._is_shutdown, self._failsafe, self._on_fault = is_shutdown, failsafe, on_fault
        self.lockstep, self.lost_steps, self.dt, self.poll = lockstep, lost_steps, dt, poll
        self.silent_timeout = silent_timeout
        self._sleep = sleep
        self._lock = threading.Lock()  # held while a step is applied and published
        self.mode = Mode.STARTING
        self.paired = False  # a controller has answered
        self.steps = 0
        self.silent = 0  # consecutive missed deadlines
        self.unanswered = 0  # consecutive steps without a valid answer (missed or bad)
        self.bad_commands = 0
        self.ignored_after_lost = 0
        self._bad_reported: int | None = None  # step of the last bad_command report

    # ----------------------------------------------------------------- start-up
    def handshake(self, answer_timeout: float = 0.5, settle: float = 0.1) -> bool:
        """Publish the t = 0 state until the controller answers it; False when shut down first.

        A message published while a subscriber's connection is still being set up is lost; losing the first
        odometry would make step 1 a missed deadline and leave every later answer paired one step late. When
        t = 0 had to be repeated, the answers to the repeats arrive within ``settle`` [s] and are absorbed.
        """
        gate = self.gate
        while not self._is_shutdown() and self.mode is Mode.STARTING:
            gate.arm()
            self._publish()
            if gate.answered(answer_timeout):
                self._sleep(settle)
                return True
        return False

    def start(self, answered: bool) -> None:
        """Begin stepping: with the handshake's answer (``answered``), or by publishing t = 0 for the loop."""
        with self._lock:
            if self.mode is not Mode.STARTING:
                return
            self.mode = Mode.RUNNING
            if answered:
                self.paired = True
            else:
                self._arm()
                self._publish()
        if answered:
            self._advance(self.gate.command)

    def stop(self) -> None:
        """No step or publish after this returns (waits for the step in progress)."""
        self.mode = Mode.STOPPED  # first, so that no thread claims another step while this waits
        with self._lock:
            self.mode = Mode.STOPPED

    # ----------------------------------------------------------------- the two threads
    def on_command(self, command: Command, problem: str | None = None) -> bool:
        """A command of the paired controller (subscriber's thread); ``problem`` says why it is bad.

        Returns True when this call applied the next step.
        """
        if self.mode is Mode.FAILSAFE:
            self.ignored_after_lost += 1
            return False
        gate = self.gate
        if problem is not None:
            self.bad_commands += 1
            if self._bad_reported is None or self.steps - self._bad_reported >= BAD_REPORT_STEPS:
                self._bad_reported = self.steps
                self._on_fault(Fault.BAD_COMMAND, f'{problem} at t = {self.steps * self.dt:.3f} s '
                                                  f'({self.bad_commands} so far); the last valid command applies')
            command = gate.command
        if not gate.deliver(command):
            return False
        self.silent = 0
        self.unanswered = 0 if problem is None else self.unanswered + 1
        if self.mode is Mode.STARTING:
            return False  # the handshake's answer: start() applies it
        self.paired = True
        if self.unanswered >= self.lost_steps:
            self._declare_lost()
            return False
        return self._advance(command)

    def run(self) -> None:
        """The stepping thread's loop, until ``is_shutdown()``."""
        gate = self.gate
        while not self._is_shutdown() and self.mode is not Mode.STOPPED:
            if self.mode is Mode.FAILSAFE:
                self._advance(None)
            elif self.lockstep and (self.paired or self._connected()):
                # A paired controller whose connection went while it was awaited will not answer either.
                if gate.expire(self.poll):
                    self._missed()
                elif self.paired and not self._connected() and gate.disarm():
                    gate.missed += 1
                    self._missed()
            elif gate.disarm() or not self.lockstep:
                self._advance(gate.command)
            else:
                self._sleep(1e-4)  # a command's thread claimed this step and is applying it

    # ----------------------------------------------------------------- internals
    def _missed(self) -> None:
        if self.paired:
            self.silent += 1
            self.unanswered += 1
            if self.unanswered >= self.lost_steps:
                self._declare_lost()
                return
        self._advance(self.gate.command)

    def _declare_lost(self) -> None:
        with self._lock:
            if self.mode is not Mode.RUNNING:
                return
            self.mode = Mode.FAILSAFE
            self.gate.disarm()
        self._on_fault(Fault.CONTROLLER_LOST,
                       f'no valid answer for {self.unanswered} steps ({self.unanswered * self.dt:.3f} s of '
                       f'simulated time) at t = {self.steps * self.dt:.3f} s; failsafe: level descent, motors '
                       f'off at touchdown')

    def _arm(self) -> None:
        if self.lockstep and self.mode is Mode.RUNNING:
            timeout = None
            if self.silent:
                # Its connection gone, nothing will answer (the stepping thread also notices it while waiting).
                timeout = self.silent_timeout if self._connected() else 0.0
            self.gate.arm(timeout)

    def _advance(self, command: Command | None) -> bool:
        """One step with ``command`` (None: the failsafe's) and the new state, from whichever thread claimed
        the step; everything that reads or steps the simulation happens under the lock that :meth:`stop`
        takes."""
        with self._lock:
            if self.mode not in (Mode.RUNNING, Mode.FAILSAFE):
                return False
            self._step(self._failsafe() if command is None else command)
            self.steps += 1
            self._arm()
            self._publish()
            return True
