"""A spinning multi-beam LIDAR cast with PyBullet's batched ray test (pure: the ray function is injected).

The sensor frame ``hummingbird/lidar`` is body FLU translated by a mount offset. Beams are ``beams`` elevations
evenly spread over [``min_elevation``, ``max_elevation``] at every ``horizontal_step`` of azimuth over 360 deg;
one revolution takes ``1 / rate`` s. A revolution is cast in slices, one per physics step (the azimuth sector
the head sweeps during that step), each slice from the pose of its step, so the cost per step is bounded by
``ceil(rays / steps_per_scan)`` rays (16 x 900 rays at 10 Hz and 1 kHz: 144 rays per step). A finished scan
returns its points in the sensor frame of the scan's last pose (the motion during the revolution is
compensated by construction, since every slice is cast in the world). Ranges get Gaussian noise from an
injected ``numpy.random.Generator``; rays see the static bodies only (:data:`STATIC_BODIES`: the world, not
the UAV itself); a return beyond ``max_range`` (or no hit) is dropped, as a real unit
reports nothing there; ranges below ``min_range`` are not measured (the ray starts there).
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from quad_control.types import FloatArray, Points

RayCast = Callable[[Points, Points], tuple[FloatArray, np.ndarray]]
"""``cast(starts (K, 3), ends (K, 3)) world ENU -> (hit fractions (K,) in [0, 1] or 1 for none, body ids (K,),
-1 for none)``: one batched ray test (:func:`pybullet_caster`)."""

STATIC_BODIES = 2
"""Bullet's collision filter group of static bodies (mass 0: every world model here). Rays cast with this mask
see the world and not the UAV (a dynamic body), whose frame and rotors surround the sensor."""


@dataclass(frozen=True)
class LidarSpec:
    """Geometry, timing and noise of the LIDAR (defaults: a 16-beam unit).

    Attributes
    ----------
    beams : number of elevations.
    min_elevation, max_elevation : [deg] lowest and highest beam, sensor frame (up positive).
    horizontal_step : [deg] azimuth step.
    rate : [Hz] revolutions per second.
    min_range, max_range : [m] measured range.
    noise : [m] standard deviation of the Gaussian range noise (0: exact).
    """

    beams: int = 16
    min_elevation: float = -15.0
    max_elevation: float = 15.0
    horizontal_step: float = 0.4
    rate: float = 10.0
    min_range: float = 0.1
    max_range: float = 30.0
    noise: float = 0.01

    def __post_init__(self) -> None:
        problems = []
        if not (isinstance(self.beams, int) and self.beams >= 1):
            problems.append(f'beams must be an integer >= 1, got {self.beams!r}')
        if not (-90.0 <= self.min_elevation <= self.max_elevation <= 90.0):
            problems.append(f'elevations must satisfy -90 <= min {self.min_elevation} <= max '
                            f'{self.max_elevation} <= 90 deg')
        if not (0.0 < self.horizontal_step <= 360.0):
            problems.append(f'horizontal_step must be in (0, 360] deg, got {self.horizontal_step}')
        if not (self.rate > 0 and math.isfinite(self.rate)):
            problems.append(f'rate must be positive, got {self.rate}')
        if not (0.0 <= self.min_range < self.max_range < math.inf):
            problems.append(f'ranges must satisfy 0 <= min_range {self.min_range} < max_range {self.max_range}')
        if not (self.noise >= 0 and math.isfinite(self.noise)):
            problems.append(f'noise must be >= 0, got {self.noise}')
        if problems:
            raise ValueError('LIDAR: ' + '; '.join(problems))

    @property
    def columns(self) -> int:
        """Azimuth columns per revolution."""
        return max(1, int(round(360.0 / self.horizontal_step)))


def beam_directions(spec: LidarSpec) -> Points:
    """(columns * beams, 3) unit vectors in the sensor frame (FLU), column by column (azimuth from +x towards
    +y, then elevation from the lowest beam), the order in which the head sweeps them."""
    azimuth = np.radians(np.arange(spec.columns) * (360.0 / spec.columns))
    if spec.beams == 1:
        elevation = np.radians([0.5 * (spec.min_elevation + spec.max_elevation)])
    else:
        elevation = np.radians(np.linspace(spec.min_elevation, spec.max_elevation, spec.beams))
    az, el = np.meshgrid(azimuth, elevation, indexing='ij')
    return np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], axis=-1).reshape(-1, 3)


def cast_ranges(cast: RayCast, origin: FloatArray, directions: Points, min_range: float,
                max_range: float) -> FloatArray:
    """True ranges [m] along ``directions`` (K, 3) world ENU from ``origin`` (3,); inf where nothing is hit
    within ``max_range``. Each ray starts ``min_range`` out (nearer returns are not measured)."""
    fractions, ids = cast(origin + directions * min_range, origin + directions * max_range)
    fractions, ids = np.asarray(fractions, dtype=float), np.asarray(ids)
    ranges = min_range + fractions * (max_range - min_range)
    ranges[(ids < 0) | (fractions >= 1.0)] = np.inf
    return ranges


def measure(ranges: FloatArray, spec: LidarSpec, rng: np.random.Generator | None) -> FloatArray:
    """Ranges with the Gaussian noise (``rng`` None or ``spec.noise`` 0: exact); NaN where the return is
    dropped (no hit, or beyond ``max_range`` after the noise)."""
    measured = ranges.copy()
    if rng is not None and spec.noise > 0:
        finite = np.isfinite(measured)
        measured[finite] += rng.normal(0.0, spec.noise, int(finite.sum()))
    measured[~(np.isfinite(measured) & (measured <= spec.max_range) & (measured >= spec.min_range))] = np.nan
    return measured


@dataclass
class Scan:
    """One revolution.

    Attributes
    ----------
    points : (M, 3) returns [m] in the sensor frame of the last pose.
    position : (3,) sensor origin [m] world ENU at the last slice.
    rotation : (3, 3) sensor -> world ENU rotation at the last slice.
    rays : rays cast for the revolution (returns and dropouts).
    """

    points: Points
    position: FloatArray
    rotation: FloatArray
    rays: int


class SlicedLidar:
    """Casts one revolution over ``steps_per_scan`` calls of :meth:`step`, one azimuth sector each.

    Parameters
    ----------
    spec : the LIDAR.
    steps_per_scan : physics steps per revolution (``round(1 / (rate * dt))``, >= 1).
    cast : the batched ray test.
    rng : range noise (None: exact).
    offset : (3,) sensor origin in body FLU [m].
    """

    def __init__(self, spec: LidarSpec, steps_per_scan: int, cast: RayCast, rng: np.random.Generator | None = None,
                 offset: Sequence[float] = (0.0, 0.0, 0.0)) -> None:
        if not (isinstance(steps_per_scan, int) and steps_per_scan >= 1):
            raise ValueError(f'steps_per_scan must be an integer >= 1, got {steps_per_scan!r}')
        self.spec, self.cast, self.rng = spec, cast, rng
        self.offset = np.asarray(offset, dtype=float)
        self.directions = beam_directions(spec)
        self.steps_per_scan = steps_per_scan
        bounds = np.linspace(0, spec.columns, steps_per_scan + 1).round().astype(int) * spec.beams
        self.slices = list(zip(bounds[:-1], bounds[1:], strict=True))
        self.slice = 0
        self._world: list[Points] = []

    @property
    def max_rays_per_step(self) -> int:
        """The most rays one :meth:`step` casts."""
        return max(b - a for a, b in self.slices)

    def step(self, body_position: FloatArray, body_rotation: FloatArray) -> Scan | None:
        """Cast the next sector from the body pose (position (3,) world ENU, rotation (3, 3) body FLU -> world);
        the :class:`Scan` when this sector completes the revolution, else None."""
        first, last = self.slices[self.slice]
        rotation = np.asarray(body_rotation, dtype=float).reshape(3, 3)
        origin = np.asarray(body_position, dtype=float) + rotation @ self.offset
        if last > first:
            directions = self.directions[first:last] @ rotation.T
            ranges = measure(cast_ranges(self.cast, origin, directions, self.spec.min_range,
                                         self.spec.max_range), self.spec, self.rng)
            keep = np.isfinite(ranges)
            self._world.append(origin + directions[keep] * ranges[keep, None])
        self.slice += 1
        if self.slice < self.steps_per_scan:
            return None
        self.slice = 0
        world = np.concatenate(self._world) if self._world else np.zeros((0, 3))
        self._world = []
        return Scan(points=(world - origin) @ rotation, position=origin, rotation=rotation,
                    rays=len(self.directions))


def cast_revolution(spec: LidarSpec, steps_per_scan: int, cast: RayCast, positions: Points,
                    rotations: FloatArray, rng: np.random.Generator | None = None,
                    offset: Sequence[float] = (0.0, 0.0, 0.0)) -> Scan:
    """One revolution cast at once from the body poses of its ``steps_per_scan`` steps: the scan
    :class:`SlicedLidar` returns after as many :meth:`~SlicedLidar.step` calls with these poses (the same
    sectors, each from its step's pose, the same noise draws in the same order), in one batched ray test.

    Parameters
    ----------
    positions : (S, 3) body positions [m] world ENU, one per step of the revolution.
    rotations : (S, 3, 3) body FLU -> world ENU rotations.
    """
    positions = np.asarray(positions, dtype=float).reshape(steps_per_scan, 3)
    rotations = np.asarray(rotations, dtype=float).reshape(steps_per_scan, 3, 3)
    directions = beam_directions(spec)
    bounds = np.linspace(0, spec.columns, steps_per_scan + 1).round().astype(int) * spec.beams
    owner = np.repeat(np.arange(steps_per_scan), np.diff(bounds))  # the step whose pose casts each ray
    offset_body = np.asarray(offset, dtype=float)
    origins = np.array([p + r @ offset_body for p, r in zip(positions, rotations, strict=True)])
    # Sector by sector with the sliced cast's own products: Bullet's convex ray casts (cylinders) converge to
    # a tolerance, and a last-bit difference in a ray moved its return by up to 6e-5 m.
    world_dirs = np.concatenate([directions[a:b] @ r.T for a, b, r in zip(bounds[:-1], bounds[1:], rotations,
                                                                          strict=True)])
    ray_origins = origins[owner]
    ranges = measure(cast_ranges(cast, ray_origins, world_dirs, spec.min_range, spec.max_range), spec, rng)
    keep = np.isfinite(ranges)
    world = ray_origins[keep] + world_dirs[keep] * ranges[keep, None]
    origin, rotation = origins[-1], rotations[-1]
    return Scan(points=(world - origin) @ rotation, position=origin, rotation=rotation, rays=len(directions))


def pybullet_caster(client: int, mask: int = STATIC_BODIES, threads: int = 1) -> RayCast:
    """:data:`RayCast` on a PyBullet client with ``rayTestBatch`` (batches split at its limit), seeing the
    bodies of collision filter group ``mask`` (default: the static ones, not the UAV)."""
    import pybullet

    limit = int(getattr(pybullet, 'MAX_RAY_INTERSECTION_BATCH_SIZE', 16384)) - 1

    def cast(starts: Points, ends: Points) -> tuple[FloatArray, np.ndarray]:
        fractions = np.ones(len(starts))
        ids = np.full(len(starts), -1, dtype=int)
        for a in range(0, len(starts), limit):
            results = pybullet.rayTestBatch(starts[a:a + limit].tolist(), ends[a:a + limit].tolist(),
                                            numThreads=threads, collisionFilterMask=mask,
                                            physicsClientId=client)
            ids[a:a + len(results)] = [r[0] for r in results]
            fractions[a:a + len(results)] = [r[2] for r in results]
        return fractions, ids

    return cast
