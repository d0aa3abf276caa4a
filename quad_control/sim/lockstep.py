"""Lockstep between the simulator and its controller (docs/ROS_API.md, Lockstep).

After each physics step the simulator publishes the odometry and the step waits, for at most ``timeout`` wall
seconds, for the command that answers it; the command is what the next step applies. Commands carry no
sequence number (geometry_msgs/Wrench has no header), so the gate pairs by order: the answer to an odometry is
the first command received after it was published. The thread that receives the answer applies the next step
itself (no hand-over to another thread in the loop's path); after a missed deadline the stepping thread goes on
with the last command and counts the miss, and a late answer then pairs with the next odometry (the pairing
stays one step behind until the controller skips one, and never deadlocks).
"""
import threading
import time


class LockstepGate:
    """Decides, for each published odometry, which thread applies the next step.

    Protocol: :meth:`arm` just before publishing an odometry; the command callback calls :meth:`deliver`, which
    returns True for the answer (that caller steps); the stepping thread calls :meth:`expire`, which returns
    True once the deadline passed without an answer (that caller steps with :attr:`command`). Exactly one of
    them gets True per armed odometry. :meth:`answered` waits for the answer instead (a start-up handshake).

    Parameters
    ----------
    timeout : longest wait for an answer [s, wall].
    initial : the command applied until the first one arrives.
    clock : wall clock [s] (injected for tests).

    Attributes
    ----------
    missed : number of missed deadlines.
    max_lateness : longest delay [s, wall] of an answer that came after its deadline.
    """

    def __init__(self, timeout, initial=None, clock=time.monotonic):
        if not timeout > 0:
            raise ValueError(f'lockstep_timeout must be > 0 s, got {timeout!r}')
        self.timeout = float(timeout)
        self._condition = threading.Condition()
        self._command = initial
        self._clock = clock
        self._pending = False
        self._deadline = 0.0
        self._answer_awaited = False
        self.missed = 0
        self.max_lateness = 0.0
        self._missed_at = None

    def arm(self, timeout=None):
        """An odometry is about to be published: wait for its answer (``timeout`` overrides the default)."""
        with self._condition:
            self._pending = True
            self._deadline = self._clock() + (self.timeout if timeout is None else timeout)

    def deliver(self, command):
        """Hand over a command (the subscriber's thread); True when it answers the armed odometry."""
        with self._condition:
            if self._missed_at is not None:
                # The late answer of a missed deadline: how late it came tells a slow controller from a dead one.
                self.max_lateness = max(self.max_lateness, self._clock() - self._missed_at)
                self._missed_at = None
            self._command = command
            answers = self._pending
            self._pending = False
            # Only a handshake waits for the answer itself: waking the stepping thread at every step would make
            # it take the GIL from the thread that is stepping.
            if self._answer_awaited:
                self._condition.notify_all()
            return answers

    def expire(self, poll=0.1):
        """Wait at most ``poll`` s; True when the armed odometry's deadline passed unanswered.

        It is then no longer armed and the miss is counted. False when it is not armed or the
        poll ended first; an answer does not end the wait early (see :meth:`answered`).
        """
        with self._condition:
            end = self._clock() + poll
            while self._pending:
                now = self._clock()
                if now >= self._deadline:
                    self._pending = False
                    self.missed += 1
                    self._missed_at = now
                    return True
                if now >= end:
                    return False
                self._condition.wait(min(self._deadline, end) - now)
            return False

    def answered(self, timeout):
        """Wait up to ``timeout`` s for the answer to the armed odometry (a start-up handshake: a miss is not
        counted); True when it came. Disarms."""
        with self._condition:
            self._answer_awaited = True
            end = self._clock() + timeout
            try:
                while self._pending:
                    left = end - self._clock()
                    if left <= 0:
                        self._pending = False
                        return False
                    self._condition.wait(left)
                return True
            finally:
                self._answer_awaited = False

    def disarm(self):
        """Claim the armed step for a thread that steps without waiting (no controller); True if it was armed."""
        with self._condition:
            armed = self._pending
            self._pending = False
            return armed

    @property
    def command(self):
        """The last command received (or the initial one)."""
        with self._condition:
            return self._command
