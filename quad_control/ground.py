"""What the airframe's geometry allows on the ground: the tilt up to which the vehicle stands on its feet.

Hovering in a horizontal wind F the vehicle tilts into it by ``atan(F / m g)`` (the thrust's horizontal share
balances the wind). Near the floor at that tilt its lowest point is either a landing foot or the rim of a rotor
disc on the upwind side. Past the tilt at which a rotor reaches lower than every foot, a take-off pivoted on its
upwind feet, or a landing, touches the floor with a rotor first; so the wind a take-off or a landing can meet
on its feet depends on the wind's direction relative to the arms. The shapes are the URDF's (read by
:func:`quad_control.vehicle.load_vehicle`: the base link's collision spheres are the feet, each rotor link's
cylinder its disc). Depths below the centre, tilted by theta with the body's horizontal direction ``d`` going
down, are ``p_z cos(theta) + (p . d) sin(theta)`` for a body point p (FRD): a foot's lowest point is its centre's
depth plus its radius, a disc's the depth of its bottom face's rim towards d,
``(c_z + h) cos(theta) + (c . d + r) sin(theta)``.
"""
from __future__ import annotations

import math

import numpy as np

from quad_control.types import FloatArray
from quad_control.vehicle import GRAVITY, VehicleModel, VehicleModelError

TILT_STEP = 1e-4
"""Resolution [rad] of :func:`tilt_limit` (a grid over 0 to pi/2, evaluated at once)."""


def _depths(model: VehicleModel, direction: float, tilts: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Depth [m] below the centre of the lowest foot and of the lowest rotor disc, per tilt of ``tilts`` (n,)
    towards body direction ``direction`` [rad from body x towards body y, FRD]."""
    if len(model.feet) == 0:
        raise VehicleModelError(f'{model.urdf_path}: the base link has no <sphere> collision shapes (landing '
                                f'feet): nothing to stand on')
    if not (len(model.rotor_radii) == len(model.rotor_half_thickness) == len(model.rotor_positions)):
        raise VehicleModelError(f'{model.urdf_path}: no rotor disc for each rotor link')
    d = np.array([math.cos(direction), math.sin(direction)])
    cos, sin = np.cos(tilts)[:, None], np.sin(tilts)[:, None]
    feet = np.asarray(model.feet, dtype=float)
    foot = feet[:, 2] * cos + (feet[:, :2] @ d) * sin + np.asarray(model.foot_radii)
    hubs = np.asarray(model.rotor_positions, dtype=float)
    rotor = (hubs[:, 2] + np.asarray(model.rotor_half_thickness)) * cos \
        + (hubs[:, :2] @ d + np.asarray(model.rotor_radii)) * sin
    return foot.max(axis=1), rotor.max(axis=1)


def hover_tilt(model: VehicleModel, force: float) -> float:
    """The tilt [rad] at which the thrust's horizontal share balances a horizontal wind ``force`` [N] in hover:
    ``atan(F / m g)``."""
    return math.atan2(force, model.mass * GRAVITY)


def _lower_rotor(model: VehicleModel, direction: float, up_to: float) -> tuple[FloatArray, int | None]:
    """The tilt grid from 0 to ``up_to`` [rad] (:data:`TILT_STEP`; every grid shares its first points) and the
    index of its first tilt at which a rotor disc is as low as the lowest foot (None: none up to ``up_to``)."""
    tilts = np.arange(0.0, up_to + TILT_STEP, TILT_STEP)
    foot, rotor = _depths(model, direction, tilts)
    lower = np.flatnonzero(rotor >= foot)
    if lower.size and lower[0] == 0:
        raise VehicleModelError(f'{model.urdf_path}: a rotor disc is as low as the feet on level ground')
    return tilts, int(lower[0]) if lower.size else None


def tilt_limit(model: VehicleModel, direction: float) -> float:
    """The largest tilt [rad] towards body direction ``direction`` [rad from body x (forward) towards body y
    (right), FRD] at which a landing foot is still the vehicle's lowest point (pi/2 when no rotor gets lower
    first), to :data:`TILT_STEP`."""
    tilts, first = _lower_rotor(model, direction, math.pi / 2)
    return float(tilts[first - 1]) if first is not None else math.pi / 2


def limits(model: VehicleModel, directions: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(tilt limits [rad], wind limits [N]) for each body direction of ``directions`` (n,) [rad]; the wind limit
    is the wind whose hover tilt (:func:`hover_tilt`) is the tilt limit."""
    tilts = np.array([tilt_limit(model, float(a)) for a in directions])
    return tilts, model.mass * GRAVITY * np.tan(np.minimum(tilts, math.pi / 2 - 1e-9))


def wind_limit(model: VehicleModel, direction: float) -> float:
    """The horizontal wind [N] whose hover tilt is :func:`tilt_limit` towards ``direction``: the strongest wind
    from that side (relative to the body) a take-off or landing meets on its feet."""
    return float(limits(model, np.array([direction]))[1][0])


WARNING_DIRECTIONS = np.radians(np.arange(0.0, 360.0, 5.0))
"""Body directions over which :func:`wind_warning` takes the weakest limit (the heading in the wind changes)."""


def wind_warning(model: VehicleModel, wind: FloatArray) -> str | None:
    """A warning when the horizontal part of ``wind`` (3,) [N] exceeds what the vehicle meets on its feet from
    some side (the weakest of :data:`WARNING_DIRECTIONS`), else None."""
    force = math.hypot(float(wind[0]), float(wind[1]))
    tilt = hover_tilt(model, force)
    # The simulator asks at every start: the grids are searched only up to the hover tilt (a crossing beyond it
    # leaves a limit above it) unless some side crosses there; then the whole limits, for the message.
    if all(_lower_rotor(model, float(a), tilt)[1] is None for a in WARNING_DIRECTIONS):
        return None
    tilts, winds = limits(model, WARNING_DIRECTIONS)
    weakest = int(np.argmin(winds))
    if force <= winds[weakest]:
        return None
    return (f'a horizontal wind of {force:.2f} N tilts the hovering UAV by {tilt:.3f} rad, past the '
            f'{tilts[weakest]:.3f} rad at which a rotor disc reaches below its feet when the wind blows from '
            f'{math.degrees(WARNING_DIRECTIONS[weakest]):.0f} deg off body x (a wind of {winds[weakest]:.2f} N; '
            f'{winds.max():.2f} N from the best side): a take-off or a landing may touch the floor with a rotor '
            f'first (bench/bench_ground_geometry.py)')
