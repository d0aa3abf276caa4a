"""Lockstep between the simulator and its controller (SPEC section 6).

After each physics step the simulator publishes the odometry and waits, for at most ``timeout`` wall seconds,
for the command that answers it; the command is what the next step applies. Commands carry no sequence number
(geometry_msgs/Wrench has no header), so the gate counts them: the answer to odometry k is the first command
received after odometry k was published. After a missed deadline the step goes on with the last command and
the miss is counted; a late answer then pairs with the next odometry (the pairing stays one step behind until
the controller skips one, and never deadlocks).
"""
import threading
import time


class LockstepGate:
    """A bounded rendezvous between the stepping thread and the command callback.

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
        self._received = 0
        self._command = initial
        self._clock = clock
        self.missed = 0
        self.max_lateness = 0.0
        self._missed_at = None

    def deliver(self, command):
        """Hand over a command (called by the subscriber's thread)."""
        with self._condition:
            if self._missed_at is not None:
                # The late answer of a missed deadline: how late it came tells a slow controller from a dead one.
                self.max_lateness = max(self.max_lateness, self._clock() - self._missed_at)
                self._missed_at = None
            self._command = command
            self._received += 1
            self._condition.notify()

    def reset_statistics(self):
        """Forget the missed deadlines counted so far (e.g. those of a start-up handshake)."""
        with self._condition:
            self.missed = 0
            self.max_lateness = 0.0
            self._missed_at = None

    def mark(self):
        """The number of commands received so far: call it just before publishing the odometry."""
        with self._condition:
            return self._received

    @property
    def command(self):
        """The last command received (or the initial one)."""
        with self._condition:
            return self._command

    def wait(self, mark, timeout=None):
        """Wait until a command arrives after ``mark``; returns ``(command, answered)``.

        ``answered`` is False after a missed deadline (counted in ``missed``); the command is then the last one.
        """
        timeout = self.timeout if timeout is None else timeout
        with self._condition:
            if self._received > mark:
                return self._command, True
            deadline = self._clock() + timeout
            while self._received <= mark:
                left = deadline - self._clock()
                if left <= 0:
                    self.missed += 1
                    self._missed_at = self._clock()
                    return self._command, False
                self._condition.wait(left)
            return self._command, True
