"""Collision reporting: onsets of contact between the UAV and world bodies.

A collision is reported once, when a contact with a body begins (after the body has been out of contact for
``release_time``, so that the solver's contact flicker does not repeat it). The ground does not count while the
UAV lands on it or rests on it: a ground contact begins a collision only when the UAV hits it faster than
``impact_speed`` (the speed measured at the step before the contact, before the contact slows it down).
"""
import math
from collections.abc import Iterable


class CollisionMonitor:
    """Turns the per-step sets of touched bodies into collision onsets.

    Parameters
    ----------
    ground_names : names of the bodies that are ground (landing on them is not a collision).
    impact_speed : speed [m/s] above which touching the ground is a collision.
    release_time : time [s] out of contact after which a new contact with the same body is a new onset.
    """

    def __init__(self, ground_names: Iterable[str] = (), impact_speed: float = 1.0, release_time: float = 0.05) -> None:
        if not (math.isfinite(impact_speed) and impact_speed >= 0 and math.isfinite(release_time)
                and release_time >= 0):
            raise ValueError(f'collision monitor: impact_speed and release_time must be >= 0, got '
                             f'{impact_speed!r}, {release_time!r}')
        self.ground_names = frozenset(ground_names)
        self.impact_speed = float(impact_speed)
        self.release_time = float(release_time)
        self._last_touch: dict[str, float] = {}
        self._speed = 0.0
        self.count = 0

    def update(self, time: float, touching: Iterable[str], speed: float) -> list[str]:
        """Record the bodies touched at ``time`` [s] and the UAV's ``speed`` [m/s] after the step.

        Returns the sorted names of the bodies whose collision begins now.
        """
        onsets = []
        for name in touching:
            last = self._last_touch.get(name)
            if last is None or time - last > self.release_time:
                if name not in self.ground_names or self._speed > self.impact_speed:
                    onsets.append(name)
            self._last_touch[name] = time
        self._speed = speed
        self.count += len(onsets)
        return sorted(onsets)
