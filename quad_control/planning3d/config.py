"""Configuration of APPlanner3D: every parameter of APPlanner2D (table 2.1 and its bounds) plus the 3D ones.

Declared, checked and loaded with :mod:`quad_control.config` like :class:`~quad_control.planning.config.
PlannerConfig`, which it extends: an unknown name is refused with the closest valid one.
"""
from __future__ import annotations

from dataclasses import dataclass

from quad_control.planning.config import ConfigError, PlannerConfig
from quad_control.config import param

__all__ = ['ConfigError', 'Planner3DConfig']


@dataclass
class Planner3DConfig(PlannerConfig):
    """APPlanner3D parameters: PlannerConfig's plus the octomap, the 3D escape and the altitude bounds."""

    world: str = param('arena', doc="World name: the octomap is worlds/octo/<world>.bt unless octomap_file is "
                                    "given.")
    octomap_file: str = param('', doc='Path of the .bt (written by buildOcto) to plan on; empty = the '
                                      "world's.")
    navResolution3D: float = param(0.2, gt=0, unit='m', doc='Cell edge of the 3D navigation function (a '
                                                            'multiple of the octomap resolution).')
    minAltitude: float = param(0.0, ge=0, unit='m', doc='Floor: a pose lower than this above the ground is '
                                                        'refused; the floor repels (Eq. (2.2), range etaFloor).')
    etaFloor: float = param(0.3, ge=0, unit='m', doc="Floor's range of influence (cut, per segment, to the "
                                                     "goal's height above the floor); 0 = no repulsion.")
    etaCeiling: float = param(0.3, ge=0, unit='m', doc="Ceiling's (maxAltitude) range of influence (cut to the "
                                                       "goal's depth below it); 0 = no repulsion.")
    showOctomap: bool = param(True, doc='Publish the occupied voxels as a visualization_msgs/MarkerArray '
                                        '(cubes coloured by height) on /octomapVoxels, once (latched).')

    def check(self) -> None:
        super().check()
        if self.minAltitude >= self.maxAltitude:
            self.fail('minAltitude', f'({self.minAltitude} m) must be below maxAltitude ({self.maxAltitude} m)')

    @property
    def octomap_path(self) -> str:
        """The .bt to read: octomap_file, or worlds/octo/<world>.bt."""
        from quad_control.mapping.octomap_builder import default_octomap_path
        return self.octomap_file or default_octomap_path(self.world)
