"""First-order motor lag of the rotors (RotorS' motor model, docs/ROS_API.md, Vehicle).

Each rotor speed ``w`` follows its command ``w_c`` as ``dw/dt = (w_c - w) / T`` with ``T = T_up`` while speeding
up and ``T = T_down`` while slowing down. The step is the exact solution over ``dt`` for a command held
constant, ``w <- w_c + (w - w_c) exp(-dt / T)``, so the lag does not depend on the step size.
"""
import math
from collections.abc import Sequence

import numpy as np

from quad_control.types import ArrayLike, FloatArray


class MotorModel:
    """Rotor speeds lagging their commands, vectorised over the rotors.

    Parameters
    ----------
    time_constant_up, time_constant_down : lag time constants [s] while accelerating / decelerating.
    dt : step [s].
    max_speed : upper speed limit [rad/s]; commands are clipped into ``[0, max_speed]``.
    count : number of rotors.
    """

    def __init__(self, time_constant_up: float, time_constant_down: float, dt: float, max_speed: float,
                 count: int = 4) -> None:
        for name, value in (('time_constant_up', time_constant_up), ('time_constant_down', time_constant_down),
                            ('dt', dt), ('max_speed', max_speed)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f'motor model: {name} must be a positive number, got {value!r}')
        self.max_speed = float(max_speed)
        self.dt = float(dt)
        self.time_constants = (float(time_constant_up), float(time_constant_down))
        # Fraction of the remaining gap closed in one step, accelerating / decelerating.
        self._gain_up = 1.0 - math.exp(-dt / time_constant_up)
        self._gain_down = 1.0 - math.exp(-dt / time_constant_down)
        # A list of floats: numpy's per-call overhead exceeds the work on 4 rotors (see bench/bench_simulator.py).
        self._speeds = [0.0] * count

    @property
    def speeds(self) -> FloatArray:
        """Current rotor speeds (count,) [rad/s] (a new array)."""
        return np.array(self._speeds)

    @property
    def speed_list(self) -> list[float]:
        """Current rotor speeds as the model's own list of floats [rad/s] (no copy: read, do not modify)."""
        return self._speeds

    def reset(self, speeds: ArrayLike | None = None) -> None:
        """Set the rotor speeds (count,) [rad/s] (zeros by default), clipped into the limits."""
        count = len(self._speeds)
        if speeds is None:
            self._speeds = [0.0] * count
            return
        values = np.asarray(speeds, dtype=float)
        if values.shape != (count,) or not np.all(np.isfinite(values)):
            raise ValueError(f'motor model: expected {count} finite rotor speeds, got {values!r}')
        self._speeds = np.minimum(np.maximum(values, 0.0), self.max_speed).tolist()

    def step(self, commanded: Sequence[float]) -> list[float]:
        """Advance one step towards the commanded speeds (count,) [rad/s], clipped into ``[0, max_speed]``.

        Returns the new speeds as a list of floats (the simulator's hot path avoids array allocations).
        """
        top, up, down = self.max_speed, self._gain_up, self._gain_down
        speeds = []
        if len(commanded) != len(self._speeds):
            raise ValueError(f'motor model: expected {len(self._speeds)} commanded speeds, got {len(commanded)}')
        for current, target in zip(self._speeds, commanded, strict=True):
            target = min(max(target, 0.0), top)
            gap = target - current
            speeds.append(current + gap * (up if gap > 0.0 else down))
        self._speeds = speeds
        return speeds
