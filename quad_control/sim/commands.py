"""What the simulator accepts as a wrench command, from whom, and the faults it reports (issue 11).

- **Pairing**: the simulator flies the commands of one controller, the first publisher on
  /hummingbird/command/wrenchNED that also reads the odometry and answers it (at the start-up handshake in
  main.launch). Every other publisher is *foreign*: its commands are ignored, and it is reported once.
- **Range**: a command of the paired controller is *bad* when a value is not finite, the thrust is negative,
  or a value exceeds :data:`COMMAND_RANGE_FACTOR` times what the rotors can produce at full speed (a saturated
  demand of a controller is a few times that at most; 1e6 N is a fault, not a demand). A bad command counts as
  the answer to its odometry, and the step applies the last valid command.
- **Faults** are published on /hummingbird/fault as text starting with a :class:`Fault` keyword and a colon.
"""
from __future__ import annotations

import enum
import math
import threading
from collections.abc import Callable, Collection
from dataclasses import dataclass, field

import numpy as np

COMMAND_RANGE_FACTOR = 4.0
"""A command beyond this multiple of the rotors' reach (thrust, each torque axis) is a fault."""


class Fault(enum.Enum):
    """Faults the simulator reports; the value is the keyword that starts the fault's text."""

    CONTROLLER_LOST = 'controller_lost'
    """No valid answer from the paired controller for ``controller_lost_time``: the failsafe flies."""
    FOREIGN_COMMAND = 'foreign_command'
    """Commands from a publisher other than the paired controller (ignored)."""
    BAD_COMMAND = 'bad_command'
    """A non-finite or out-of-range command from the paired controller (the last valid one is applied)."""
    LIDAR_FAILED = 'lidar_failed'
    """The LIDAR's process ended: no more scans (the flight goes on; an exploring mission sees its map stop)."""


def fault_text(fault: Fault, detail: str) -> str:
    """The text published on /hummingbird/fault: ``'<keyword>: <detail>'``."""
    return f'{fault.value}: {detail}'


@dataclass(frozen=True)
class CommandLimits:
    """The largest wrench the rotors can produce, and the range a command must keep to.

    Attributes
    ----------
    max_thrust : total thrust of all rotors at full speed [N].
    max_torque : (3,) largest |tau_x|, |tau_y|, |tau_z| the rotors can produce, body FRD [N m].
    factor : a command beyond ``factor`` times these is bad.
    """

    max_thrust: float
    max_torque: tuple[float, ...]
    factor: float = COMMAND_RANGE_FACTOR
    _bounds: tuple[float, ...] = field(init=False, repr=False, compare=False, default=())

    def __post_init__(self) -> None:
        # The bounds on the hot path (one check per 1 ms step), computed once.
        bounds = (self.factor * self.max_thrust, *(self.factor * r for r in self.max_torque))
        object.__setattr__(self, '_bounds', bounds)

    @classmethod
    def from_allocation(cls, matrix: np.ndarray, max_rotor_thrust: float,
                        factor: float = COMMAND_RANGE_FACTOR) -> CommandLimits:
        """Limits of a (4, 4) allocation matrix (rows u_T, tau_x, tau_y, tau_z per rotor thrust) and the
        largest rotor thrust [N]: each rotor thrust lies in [0, max_rotor_thrust]."""
        matrix = np.asarray(matrix, dtype=float)
        reach = [max(row[row > 0].sum(), -row[row < 0].sum()) * max_rotor_thrust for row in matrix[1:]]
        return cls(float(matrix[0].sum() * max_rotor_thrust), tuple(float(r) for r in reach), float(factor))

    def problem(self, thrust: float, torque: tuple) -> str | None:
        """Why the command ``(thrust [N], torque (3,) body FRD [N m])`` is bad, or None when it is valid."""
        tx, ty, tz = torque
        # A sum of floats is finite only when every term is.
        if not math.isfinite(thrust + tx + ty + tz):
            return f'non-finite value (thrust {thrust}, torque {tuple(torque)})'
        if thrust < 0.0:
            return f'negative thrust {thrust:g} N'
        if thrust > self._bounds[0]:
            return f'thrust {thrust:g} N beyond {self.factor:g} x the rotors\' {self.max_thrust:.3g} N'
        _, rx, ry, rz = self._bounds
        if abs(tx) > rx or abs(ty) > ry or abs(tz) > rz:
            for axis, value, reach in zip('xyz', torque, self.max_torque, strict=True):
                if abs(value) > self.factor * reach:
                    return f'torque {axis} {value:g} N m beyond {self.factor:g} x the rotors\' {reach:.3g} N m'
        return None



class Source(enum.Enum):
    """Who sent a command, for :class:`CommandPairing`."""

    PAIRED = 'paired'
    FOREIGN = 'foreign'
    UNPAIRED = 'unpaired'
    """No controller paired yet and this sender does not qualify (it does not read the odometry)."""


class CommandPairing:
    """The pairing rule: the first command sender that reads the odometry becomes the controller.

    Parameters
    ----------
    readers : callable returning the caller ids of the odometry's subscribers (asked only while unpaired).

    Attributes
    ----------
    paired : caller id of the paired controller (None until the first qualifying command).
    foreign : caller ids of the senders whose commands were ignored, each with their number.
    """

    def __init__(self, readers: Callable[[], Collection[str]]):
        self._readers = readers
        self._lock = threading.Lock()  # rospy reads each publisher's connection in a thread of its own
        self.paired: str | None = None
        self.foreign: dict[str, int] = {}

    def classify(self, callerid: str) -> tuple[Source, bool]:
        """``(source, first)`` of a command from ``callerid``; ``first`` is True for the command that pairs
        and for the first ignored command of each other sender (report it once)."""
        if callerid == self.paired:
            return Source.PAIRED, False
        with self._lock:
            if self.paired is None and callerid in self._readers():
                self.paired = callerid
                return Source.PAIRED, True
            count = self.foreign.get(callerid, 0)
            self.foreign[callerid] = count + 1
            return (Source.FOREIGN if self.paired is not None else Source.UNPAIRED), count == 0
