"""Artificial potentials of section 2.1: attractive force (2.1), repulsive force (2.2), total force (2.3).

Forces are velocities (the report: "forces are seen as velocity vectors", q_dot = f_t(q)), so they are in m/s
for positions and rad/s for yaw. All functions broadcast over leading axes; the planner's integration loop
(:mod:`quad_control.planning.integrator`) evaluates the same expressions with scalars, and a unit test checks
that both agree.
"""
import numpy as np
import numpy.typing as npt

from quad_control.planning.arrays import FloatArray


def attractive_force(error: npt.ArrayLike, ka: float) -> FloatArray:
    """Attractive force of Eq. (2.1): paraboloid within unit error, cone beyond.

    Parameters
    ----------
    error : (..., D) array
        Goal error e(q) = q_g - q (any frame; [m] for positions, [rad] for a wrapped yaw error with D = 1).
    ka : float
        Attractive gain k_a > 0 [1/s].

    Returns
    -------
    (..., D) array
        ``ka * e`` where ``|e| <= 1``, ``ka * e / |e|`` where ``|e| > 1``.
    """
    error = np.asarray(error, dtype=float)
    norm = np.linalg.norm(error, axis=-1, keepdims=True)
    return ka * error / np.maximum(norm, 1.0)


def repulsive_magnitude(eta: npt.ArrayLike, eta0: float, kr: float, gamma: float) -> FloatArray:
    """Scalar factor of Eq. (2.2): ``kr / eta^2 * (1/eta - 1/eta0)^(gamma - 1)`` inside the range, else 0.

    Parameters
    ----------
    eta : array
        Distance eta_i(q) from the obstacle [m]; must be > 0 inside the range of influence.
    eta0 : float or array
        Range of influence eta_0,i [m].
    kr : float
        Repulsive gain k_r,i > 0.
    gamma : float
        2 or 3.

    Returns
    -------
    array
        The factor multiplying grad eta_i(q) [m/s per unit gradient]; 0 where ``eta > eta0``.
    """
    eta = np.asarray(eta, dtype=float)
    inside = eta <= eta0
    safe = np.where(inside, np.maximum(eta, 1e-9), 1.0)
    value = kr / safe ** 2 * (1.0 / safe - 1.0 / eta0) ** (gamma - 1.0)
    return np.where(inside, value, 0.0)


def repulsive_force(eta: npt.ArrayLike, gradient: npt.ArrayLike, eta0: float, kr: float,
                    gamma: float) -> FloatArray:
    """Repulsive force of Eq. (2.2) of one obstacle.

    Parameters
    ----------
    eta : (...,) array
        Distance to the obstacle [m].
    gradient : (..., 2) array
        Unit gradient of the distance (pointing away from the obstacle), horizontal plane of the planner.
    eta0, kr, gamma : float
        Range of influence [m], gain and exponent of Eq. (2.2).

    Returns
    -------
    (..., 2) array
        The force [m/s], in the frame of ``gradient``.
    """
    return repulsive_magnitude(eta, eta0, kr, gamma)[..., None] * np.asarray(gradient, dtype=float)


def cap_norm(vector: npt.ArrayLike, limit: float) -> FloatArray:
    """Scale ``vector`` (..., D) down so that its norm is at most ``limit`` (0 means no limit)."""
    vector = np.asarray(vector, dtype=float)
    if limit <= 0:
        return vector
    norm = np.linalg.norm(vector, axis=-1, keepdims=True)
    return vector * np.minimum(1.0, limit / np.maximum(norm, 1e-300))


def total_force(position_error: npt.ArrayLike, repulsive_sum: npt.ArrayLike, ka: float,
                max_vel: float) -> FloatArray:
    """Total positional force of Eq. (2.3), capped to ``max_vel`` (maxVel_p; 0 = unlimited).

    Parameters
    ----------
    position_error : (..., 3) array
        q_g - q, world NED [m].
    repulsive_sum : (..., 2) array
        Sum of the repulsive forces (2.2) in the horizontal plane, NED (north, east) [m/s].
    ka : float
        Attractive gain.
    max_vel : float
        Speed cap [m/s], 0 for none.

    Returns
    -------
    (..., 3) array
        f_t = f_a + sum f_r,i, world NED [m/s], scaled to at most ``max_vel``.
    """
    force = attractive_force(position_error, ka)
    force[..., :2] += np.asarray(repulsive_sum, dtype=float)
    return cap_norm(force, max_vel)
