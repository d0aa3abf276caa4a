"""Rotor allocation of a "+" quadrotor: wrench command <-> rotor thrusts and speeds, with named saturation.

This replaces the original's ned_plugin (report section 3, "control is actuated publishing the propellers'
total thrust u_T and torques tau^b"). Rotor ``i`` at hub position ``r_i`` (body FRD, relative to the centre of
mass) produces a thrust ``f_i = k_f w_i^2`` along ``-z_FRD`` (up) and a drag torque
``d_i c f_i`` about ``+z_FRD``, where ``c`` is the moment constant and ``d_i = +1`` for a rotor spinning
counter-clockwise seen from above (the drag of a counter-clockwise rotor yaws the body clockwise seen from
above, i.e. positive about the FRD z axis pointing down). The wrench ``[u_T, tau_x, tau_y, tau_z]`` (FRD) is
then ``A f`` with

    A = [[1, 1, 1, 1], [-r_y,i], [r_x,i], [c d_i]]          (4, 4)

since ``r_i x (0, 0, -f_i) = (-r_y,i f_i, r_x,i f_i, 0)``.

Saturation (rotor speeds in ``[0, w_max]``) keeps attitude authority first: the torques are kept whole when
some total thrust makes them feasible (and the thrust is clipped into the feasible interval), otherwise they are
scaled down uniformly, which keeps their direction, to the largest feasible fraction.
"""
import math
from dataclasses import dataclass

import numpy as np

from quad_control.types import ArrayLike, Vector3, Vector4
from quad_control.vehicle import VehicleModel

Solution = tuple[list[float], float, float, bool]
"""``(rotor thrusts (4,) [N], total thrust [N], torque scale, saturated)`` of one command."""

_TOLERANCE = 1e-9
"""Relative slack [-] below which a clipped demand does not count as saturated (floating-point noise)."""


@dataclass(frozen=True)
class Allocation:
    """The outcome of allocating one wrench command.

    Attributes
    ----------
    speeds : (4,) commanded rotor speeds [rad/s], in the vehicle's rotor order, within ``[0, w_max]``.
    thrusts : (4,) rotor thrusts [N] (``k_f speeds^2``).
    thrust : total thrust actually allocated [N] (may differ from the demand when saturated).
    torque : (3,) body torque actually allocated, body FRD [N m].
    torque_scale : fraction (0, 1] of the demanded torque kept (1 unless the torques alone are infeasible).
    saturated : True when the demand could not be met exactly.
    """

    speeds: Vector4
    thrusts: Vector4
    thrust: float
    torque: Vector3
    torque_scale: float
    saturated: bool


class RotorAllocation:
    """Allocation matrix of a quadrotor and its saturating inverse.

    Parameters
    ----------
    vehicle : quad_control.vehicle.VehicleModel
        Supplies the rotor positions (4, 3) body FRD [m], spin directions (4,), ``motor_constant`` k_f
        [N s^2/rad^2], ``moment_constant`` c [m] and ``max_rotor_speed`` [rad/s].
    """

    def __init__(self, vehicle: VehicleModel) -> None:
        positions = np.asarray(vehicle.rotor_positions, dtype=float)
        if positions.shape != (4, 3):
            raise ValueError(f'rotor allocation needs 4 rotor positions (4, 3), got shape {positions.shape}')
        self.motor_constant = float(vehicle.motor_constant)
        self.max_speed = float(vehicle.max_rotor_speed)
        self.max_rotor_thrust = self.motor_constant * self.max_speed ** 2
        self.matrix = np.vstack([np.ones(4), -positions[:, 1], positions[:, 0],
                                 vehicle.moment_constant * np.asarray(vehicle.rotor_directions, dtype=float)])
        if abs(np.linalg.det(self.matrix)) < 1e-12:
            raise ValueError('rotor layout gives a singular allocation matrix: torques cannot be controlled')
        self.inverse = np.linalg.inv(self.matrix)
        # Rotor thrusts per newton of total thrust; all positive for a layout whose centre of mass lies inside
        # the rotors' footprint, which the feasibility bounds below rely on.
        self._per_newton = self.inverse[:, 0].copy()
        if np.any(self._per_newton <= 0):
            raise ValueError('centre of mass outside the rotor footprint: hover thrust needs a negative rotor')
        self._torque_map = self.inverse[:, 1:].copy()
        self._upper = self.max_rotor_thrust / self._per_newton
        self._inverse_rows = tuple(tuple(row) for row in self.inverse.tolist())
        self._matrix_rows = tuple(tuple(row) for row in self.matrix.tolist())

    def thrusts_to_wrench(self, thrusts: ArrayLike) -> Vector4:
        """Wrench ``[u_T, tau_x, tau_y, tau_z]`` (4,) body FRD [N, N m] of rotor thrusts (4,) [N]."""
        return self.matrix @ np.asarray(thrusts, dtype=float)

    def speeds_to_wrench(self, speeds: ArrayLike) -> Vector4:
        """Wrench ``[u_T, tau_x, tau_y, tau_z]`` (4,) body FRD of rotor speeds (4,) [rad/s]."""
        w = np.asarray(speeds, dtype=float)
        return self.matrix @ (self.motor_constant * w * w)

    def speeds_to_wrench_list(self, speeds: list[float]) -> list[float]:
        """Fast form of :meth:`speeds_to_wrench` on a sequence of 4 floats, returning a list of 4 floats."""
        kf = self.motor_constant
        thrusts = [kf * w * w for w in speeds]
        return [a * thrusts[0] + b * thrusts[1] + c * thrusts[2] + d * thrusts[3]
                for a, b, c, d in self._matrix_rows]

    def exact_thrusts(self, thrust: float, torque: ArrayLike) -> Vector4:
        """Rotor thrusts (4,) [N] giving the wrench exactly, ignoring the limits (may be negative)."""
        return self.inverse @ np.concatenate(([thrust], np.asarray(torque, dtype=float)))

    def allocate(self, thrust: float, torque: ArrayLike) -> Allocation:
        """Rotor speeds for a total thrust [N] and a body torque (3,) FRD [N m], saturated with torque priority.

        Returns
        -------
        Allocation
            Speeds within ``[0, max_speed]``; ``saturated`` is set when the thrust had to be clipped or the
            torques scaled.
        """
        tau = np.asarray(torque, dtype=float)
        if tau.shape != (3,):
            raise ValueError(f'torque must have 3 components (body FRD, N m), got shape {tau.shape}')
        thrust_list, total, scale, saturated = self._solve(float(thrust), *tau.tolist())
        thrusts = np.array(thrust_list)
        return Allocation(speeds=np.sqrt(thrusts / self.motor_constant), thrusts=thrusts, thrust=total,
                          torque=scale * tau, torque_scale=scale, saturated=saturated)

    def speeds(self, thrust: float, tx: float, ty: float, tz: float) -> tuple[list[float], bool]:
        """Fast form of :meth:`allocate` for the simulator's step: ``(speeds list (4,) [rad/s], saturated)``."""
        thrusts, _, _, saturated = self._solve(thrust, tx, ty, tz)
        kf = self.motor_constant
        return [math.sqrt(f / kf) for f in thrusts], saturated

    def _solve(self, thrust: float, tx: float, ty: float, tz: float) -> Solution:
        """``(rotor thrusts list (4,) [N], total thrust [N], torque scale, saturated)`` of one command."""
        if not (math.isfinite(thrust) and math.isfinite(tx) and math.isfinite(ty) and math.isfinite(tz)):
            raise ValueError(f'wrench command must be finite, got thrust={thrust!r}, torque=({tx!r}, {ty!r}, '
                             f'{tz!r})')
        # Plain floats: numpy's per-call overhead dominates on 4-element arrays (bench/README.md,
        # Micro-measurements), and the feasible case below is the one taken at nearly every step.
        thrusts = [a * thrust + b * tx + c * ty + d * tz for a, b, c, d in self._inverse_rows]
        if min(thrusts) >= 0.0 and max(thrusts) <= self.max_rotor_thrust:
            return thrusts, thrust, 1.0, False
        return self._saturate(thrust, np.array((tx, ty, tz)))

    def _saturate(self, thrust: float, torque: Vector3) -> Solution:
        """The infeasible case: torque priority, then the thrust clipped into the interval left."""
        # In units of total thrust: rotor i stays within its limits iff -g_i <= u_T <= h_i - g_i.
        g = (self._torque_map @ torque) / self._per_newton
        h = self._upper
        spread = g[:, None] - g[None, :]
        # Largest torque fraction alpha with alpha (g_i - g_j) <= h_i for all i, j: some u_T then fits.
        with np.errstate(divide='ignore'):
            limits = np.where(spread > 0, h[:, None] / spread, np.inf)
        scale = min(1.0, float(limits.min()))
        low = float(np.max(-scale * g))
        high = float(np.min(h - scale * g))
        total = min(max(thrust, low), high)
        thrusts = np.minimum(np.maximum((scale * g + total) * self._per_newton, 0.0), self.max_rotor_thrust)
        saturated = scale < 1.0 - _TOLERANCE or abs(total - thrust) > _TOLERANCE * max(1.0, abs(thrust))
        return thrusts.tolist(), total, scale, bool(saturated)
