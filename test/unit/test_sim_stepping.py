"""The stepping protocol (quad_control/sim/stepping.py) with a controller played by a thread, as rospy's
subscriber thread would call it: the handshake's first step, lockstep, a missed deadline, a late answer, bad
answers, the controller lost and the failsafe, no controller, shutdown in the middle of a step."""
import queue
import threading
import time

import pytest

from quad_control.sim.commands import Fault
from quad_control.sim.failsafe import MOTORS_OFF
from quad_control.sim.lockstep import LockstepGate
from quad_control.sim.stepping import Mode, SteppingRunner

FAILSAFE = (1.5, (0.0, 0.0, 0.0))


def command(k):
    """The controller's answer to odometry k: its thrust is k."""
    return (float(k), (0.0, 0.0, 0.0))


class Bench:
    """A runner with recording callables, a controller thread answering each published odometry, and a
    stepping thread.

    ``answer(k)`` returns what the controller does with odometry k: ``('ok', delay)``, ``('bad', delay)``
    or None (no answer).
    """

    def __init__(self, answer, timeout=0.05, lost_steps=5, connected=True, handshake=True, steps=60,
                 step_hook=None):
        self.answer, self.steps_wanted = answer, steps
        self.gate = LockstepGate(timeout, initial=MOTORS_OFF)
        self.applied = []  # (step number, command)
        self.published = []
        self.faults = []
        self.shutdown = threading.Event()
        self.odometry = queue.Queue()
        self.step_hook = step_hook
        self.is_connected = connected
        self.runner = SteppingRunner(self.gate, step=self.step, publish=self.publish,
                                     connected=lambda: self.is_connected, is_shutdown=self.shutdown.is_set,
                                     failsafe=lambda: FAILSAFE, on_fault=lambda f, d: self.faults.append((f, d)),
                                     lost_steps=lost_steps, poll=0.02)
        self.controller = threading.Thread(target=self.play_controller, daemon=True)
        self.handshake = handshake

    def step(self, cmd):
        k = len(self.applied) + 1
        if self.step_hook is not None:
            self.step_hook(k)
        self.applied.append((k, cmd))
        if k >= self.steps_wanted:
            self.shutdown.set()

    def publish(self):
        k = len(self.applied)
        self.published.append(k)
        self.odometry.put(k)

    def play_controller(self):
        while not self.shutdown.is_set():
            try:
                k = self.odometry.get(timeout=0.05)
            except queue.Empty:
                continue
            what = self.answer(k)
            if what is None:
                continue
            kind, delay = what
            if delay:
                time.sleep(delay)
            self.runner.on_command(command(k), None if kind == 'ok' else 'non-finite value (thrust nan)')

    def run(self, limit=10.0):
        self.controller.start()
        answered = self.runner.handshake(answer_timeout=0.5, settle=0.0) if self.handshake else False
        self.runner.start(answered)
        thread = threading.Thread(target=self.runner.run, daemon=True)
        thread.start()
        thread.join(limit)
        assert not thread.is_alive(), 'run() did not return after shutdown'
        self.shutdown.set()
        self.controller.join(1.0)
        return dict(self.applied)


def test_the_first_step_applies_the_handshake_answer_and_every_step_its_answer():
    bench = Bench(lambda k: ('ok', 0.0))
    applied = bench.run()
    # Step k applies the answer to odometry k - 1: the handshake's (t = 0) first.
    assert [applied[k][0] for k in range(1, 61)] == [float(k - 1) for k in range(1, 61)]
    assert bench.gate.missed == 0 and bench.faults == [] and bench.runner.mode is Mode.RUNNING
    assert bench.published[0] == 0 and bench.runner.paired


def test_a_missed_deadline_applies_the_last_command_once_and_lockstep_resumes():
    bench = Bench(lambda k: None if k == 10 else ('ok', 0.0), timeout=0.05)
    start = time.monotonic()
    applied = bench.run()
    assert bench.gate.missed == 1
    assert applied[11][0] == 9.0  # odometry 10 unanswered: the last valid command, that of odometry 9
    assert all(applied[k][0] == k - 1 for k in range(12, 61))  # the answer to 11 came in time
    assert bench.faults == [] and bench.runner.mode is Mode.RUNNING
    assert 0.04 < time.monotonic() - start < 5.0  # the deadline was waited for once


def test_a_late_answer_pairs_with_the_newest_odometry_without_losing_the_controller():
    bench = Bench(lambda k: ('ok', 0.09 if k == 10 else 0.0), timeout=0.05, lost_steps=50)
    applied = bench.run()
    # 90 ms of silence: the 50 ms deadline, then the 10 ms ones of a silent controller (about 4 in all);
    # the lateness is measured from the last of them.
    assert 2 <= bench.gate.missed <= 6 and bench.gate.max_lateness > 0.0
    assert applied[11][0] == 9.0
    # The late answer (10) was applied to a later step, and the controller kept flying.
    late = [k for k, c in applied.items() if c[0] == 10.0]
    assert late and late[0] > 11
    assert bench.faults == [] and bench.runner.mode is Mode.RUNNING
    assert applied[60][0] > 50.0


def test_a_silent_controller_is_lost_after_lost_steps_and_the_failsafe_flies_on():
    bench = Bench(lambda k: ('ok', 0.0) if k < 20 else None, timeout=0.05, lost_steps=5, steps=200)
    start = time.monotonic()
    applied = bench.run()
    assert [f for f, _ in bench.faults] == [Fault.CONTROLLER_LOST]
    assert 'no valid answer for 5 steps' in bench.faults[0][1]
    # Odometry 20..24 unanswered: steps 21..24 reuse command 19, then the failsafe steps until the end.
    assert [applied[k][0] for k in range(21, 25)] == [19.0] * 4
    assert all(applied[k] == FAILSAFE for k in range(25, 201))
    assert bench.runner.mode is Mode.FAILSAFE and bench.gate.missed == 5
    # One full timeout, then the silent deadlines (10 ms each), not a timeout per step.
    assert time.monotonic() - start < 0.05 + 4 * 0.01 + 3.0
    bench.runner.on_command(command(99))  # the lost controller's commands are ignored
    assert bench.runner.ignored_after_lost == 1


def test_a_dropped_connection_misses_at_once():
    bench = Bench(lambda k: ('ok', 0.0) if k < 20 else None, timeout=5.0, lost_steps=5, steps=100)
    original = bench.publish

    def publish():
        if len(bench.applied) >= 20:
            bench.is_connected = False  # as rospy sees a killed controller's socket close
        original()

    bench.runner._publish = publish
    start = time.monotonic()
    bench.run()
    assert [f for f, _ in bench.faults] == [Fault.CONTROLLER_LOST]
    assert time.monotonic() - start < 4.0  # the 5 s deadline was never waited for


def test_bad_answers_apply_the_last_valid_command_are_reported_and_lose_the_controller():
    bench = Bench(lambda k: ('ok', 0.0) if k < 10 else ('bad', 0.0), lost_steps=5, steps=100)
    applied = bench.run()
    assert [applied[k][0] for k in range(11, 15)] == [9.0] * 4
    assert [f for f, _ in bench.faults] == [Fault.BAD_COMMAND, Fault.CONTROLLER_LOST]
    assert 'non-finite' in bench.faults[0][1] and bench.runner.bad_commands == 5
    assert all(applied[k] == FAILSAFE for k in range(15, 101))
    assert bench.gate.missed == 0  # every bad command answered its odometry


def test_one_bad_answer_is_a_fault_but_not_a_lost_controller():
    bench = Bench(lambda k: ('bad', 0.0) if k == 10 else ('ok', 0.0), lost_steps=5)
    applied = bench.run()
    assert applied[11][0] == 9.0 and all(applied[k][0] == k - 1 for k in range(12, 61))
    assert [f for f, _ in bench.faults] == [Fault.BAD_COMMAND] and bench.runner.mode is Mode.RUNNING


def test_without_a_controller_it_steps_alone_with_the_motors_off():
    bench = Bench(lambda k: None, connected=False, handshake=False, steps=30)
    applied = bench.run()
    assert sorted(applied) == list(range(1, 31)) and all(c == MOTORS_OFF for c in applied.values())
    assert bench.faults == [] and not bench.runner.paired


def test_stop_in_the_middle_of_a_step_waits_for_it_and_nothing_follows():
    entered, release = threading.Event(), threading.Event()

    def hook(k):
        if k == 5:
            entered.set()
            release.wait(2.0)

    bench = Bench(lambda k: ('ok', 0.0), step_hook=hook, steps=10_000)
    thread = threading.Thread(target=bench.run, daemon=True)
    thread.start()
    assert entered.wait(5.0)
    stopper = threading.Thread(target=bench.runner.stop)
    stopper.start()
    stopper.join(0.1)
    assert stopper.is_alive(), 'stop() must wait for the step in progress'
    release.set()
    stopper.join(1.0)
    assert not stopper.is_alive()
    published = len(bench.published)
    assert bench.runner.on_command(command(5)) is False
    thread.join(2.0)
    assert not thread.is_alive(), 'run() did not end after stop()'
    assert len(bench.applied) == 5 and len(bench.published) == published


def test_lost_steps_must_be_a_positive_integer():
    with pytest.raises(ValueError, match='lost_steps'):
        SteppingRunner(LockstepGate(1.0), *([lambda *a: None] * 6), lost_steps=0)
