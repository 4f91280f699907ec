"""Restoring forces and moments ``g(eta)`` of a submerged body (weight at the CG, buoyancy at the CB).

With ``W`` acting down at ``r_bg`` and ``B`` up at ``r_bb`` (NED, body axes from the CO), the
generalized restoring force moved to the left-hand side of ``M nu' + C nu + D nu + g(eta) = tau`` is

    g(eta) = [ (W - B) s_theta, -(W - B) c_theta s_phi, -(W - B) c_theta c_phi,
               -(y_g W - y_b B) c_theta c_phi + (z_g W - z_b B) c_theta s_phi,
                (z_g W - z_b B) s_theta + (x_g W - x_b B) c_theta c_phi,
               -(x_g W - x_b B) c_theta s_phi - (y_g W - y_b B) s_theta ]

(Fossen 2021, Sec. 4.1).  For the neutrally buoyant torpedo with the CG 2 cm below the CB it is the
pendulum moment ``W z_g (c_theta s_phi, s_theta)`` in roll and pitch, the derivative of the potential
``W z_g (1 - c_phi c_theta)`` along the motion (:func:`restoring_potential`).
"""

from __future__ import annotations

import math

import numpy as np

from .parameters import TorpedoParameters

__all__ = ["restoring_forces", "restoring_potential"]


def restoring_forces(phi: float, theta: float, parameters: TorpedoParameters | None = None) -> np.ndarray:
    """``g(eta)`` at roll ``phi`` and pitch ``theta`` (rad).

    Parameters
    ----------
    phi : float
        Roll angle (rad).
    theta : float
        Pitch angle (rad).
    parameters : TorpedoParameters, optional
        The vehicle (default ``TorpedoParameters()``).

    Returns
    -------
    numpy.ndarray
        The six restoring forces and moments (N, N m), on the left-hand side of the equations.

    Examples
    --------
    >>> g = restoring_forces(0.1, 0.0)
    >>> bool(np.allclose(g[:3], 0)), bool(g[3] > 0)         # neutral buoyancy; roll moment rights it
    (True, True)
    """
    p = parameters or TorpedoParameters()
    W, B = p.weight, p.buoyancy
    xg, yg, zg = p.r_bg
    xb, yb, zb = p.r_bb
    st, ct, sf, cf = math.sin(theta), math.cos(theta), math.sin(phi), math.cos(phi)
    return np.array(
        [
            (W - B) * st,
            -(W - B) * ct * sf,
            -(W - B) * ct * cf,
            -(yg * W - yb * B) * ct * cf + (zg * W - zb * B) * ct * sf,
            (zg * W - zb * B) * st + (xg * W - xb * B) * ct * cf,
            -(xg * W - xb * B) * ct * sf - (yg * W - yb * B) * st,
        ]
    )


def restoring_potential(phi: float, theta: float, parameters: TorpedoParameters | None = None) -> float:
    """Potential of the restoring moments of a neutrally buoyant body with the CG on the z axis below
    the CB: ``W (z_g - z_b) (1 - cos(phi) cos(theta))`` (J).

    Parameters
    ----------
    phi, theta, parameters
        As for :func:`restoring_forces`.

    Returns
    -------
    float
        The potential energy (J), zero upright.

    Examples
    --------
    >>> restoring_potential(0.0, 0.0)
    0.0
    >>> round(restoring_potential(0.1, 0.2), 4)     # W z_g (1 - cos 0.1 cos 0.2), W z_g = 6.09 N m
    0.1512
    """
    p = parameters or TorpedoParameters()
    return p.weight * (p.r_bg[2] - p.r_bb[2]) * (1.0 - math.cos(phi) * math.cos(theta))
