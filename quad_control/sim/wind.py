"""The constant wind force of the original's WindPlugin (report section 1.2.3, table 1.1).

The plugin applied a constant force, given in the world frame, to one link of one model. Here the only
dynamic model is the UAV, so ``wind/model`` and ``wind/link`` must name it (or stay empty, the default); the
force is applied at the centre of mass, in world ENU, every physics step.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import numpy.typing as npt

from quad_control.config import Config, ConfigError, param

UAV_MODEL_NAME = 'hummingbird'
"""Model name of the simulated UAV (the TF prefix ``hummingbird/`` and RotorS' name)."""

UAV_BASE_LINK = 'base_link'
"""Name of the UAV's base link in its URDF."""


class WindConfigError(ConfigError):
    """A wind parameter names another model/link or holds a bad value."""


@dataclass
class WindConfig(Config):
    """Wind parameters (table 1.1: the global ``wind/*`` parameters, ``config/wind.yaml``)."""

    PREFIX: ClassVar = 'wind/'
    ERROR: ClassVar = WindConfigError

    enabled: bool = param(False, doc='Apply the force.')
    fx: float = param(0.0, unit='N', doc='Force along world ENU x.')
    fy: float = param(0.0, unit='N', doc='Force along world ENU y.')
    fz: float = param(0.0, unit='N', doc='Force along world ENU z.')
    model: str = param('', choices=('', UAV_MODEL_NAME), doc='Model the force acts on: the only dynamic model '
                                                              'is the UAV.')
    link: str = param('', choices=('', UAV_BASE_LINK, f'{UAV_MODEL_NAME}/{UAV_BASE_LINK}'),
                      doc="Link the force acts on: the UAV's body (it is applied at the centre of mass).")

    def force_enu(self) -> npt.NDArray[np.float64]:
        """The force (3,) in world ENU [N] to apply to the UAV: zeros when disabled."""
        if not self.enabled:
            return np.zeros(3)
        return np.array([self.fx, self.fy, self.fz], dtype=float)
