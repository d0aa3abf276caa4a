"""The constant wind force of the original's WindPlugin (report section 1.2.3, table 1.1).

The plugin applied a constant force, given in the world frame, to one link of one model. Here the only
dynamic model is the UAV, so ``wind/model`` and ``wind/link`` must name it (or stay empty, the default); the
force is applied at the centre of mass, in world ENU, every physics step.
"""
from dataclasses import dataclass

import numpy as np

UAV_MODEL_NAME = 'hummingbird'
"""Model name of the simulated UAV (the TF prefix ``hummingbird/`` and RotorS' name)."""

UAV_BASE_LINK = 'base_link'
"""Name of the UAV's base link in its URDF."""


class WindConfigError(ValueError):
    """A wind parameter names another model/link or holds a bad value."""


@dataclass
class WindConfig:
    """Wind parameters (table 1.1; global ``wind/*`` parameters).

    Attributes
    ----------
    enabled : apply the force (default false).
    fx, fy, fz : force along world ENU x, y, z [N].
    model : model the force acts on; empty or ``hummingbird``.
    link : link the force acts on; empty, ``base_link`` or ``hummingbird/base_link``.
    """

    enabled: bool = False
    fx: float = 0.0
    fy: float = 0.0
    fz: float = 0.0
    model: str = ''
    link: str = ''

    def force_enu(self):
        """The force (3,) in world ENU [N] to apply to the UAV: zeros when disabled.

        Raises :class:`WindConfigError` when the force is not finite or the target is not the UAV, so that a
        typo cannot silently fly the mission without wind.
        """
        if not self.enabled:
            return np.zeros(3)
        force = np.array([self.fx, self.fy, self.fz], dtype=float)
        if not np.all(np.isfinite(force)):
            raise WindConfigError(f'wind/fx, wind/fy, wind/fz must be finite, got {force.tolist()}')
        if self.model not in ('', UAV_MODEL_NAME):
            raise WindConfigError(f'wind/model is {self.model!r}, but the only dynamic model is '
                                  f'{UAV_MODEL_NAME!r}')
        if self.link not in ('', UAV_BASE_LINK, f'{UAV_MODEL_NAME}/{UAV_BASE_LINK}'):
            raise WindConfigError(f'wind/link is {self.link!r}; the force acts on the UAV body, use '
                                  f'{UAV_BASE_LINK!r} or leave it empty')
        return force
