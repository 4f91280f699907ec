"""The smooth saturation used by the globally stabilizing law (seed eq. (4.40)).

The seed asks for a non-decreasing C^3 function that is the identity on ``[-eps, eps]`` and bounded by
``delta``.  The library uses

    sigma(s) = s                                             for |s| <= eps,
    sigma(s) = sign(s) (eps + (delta - eps) g((|s| - eps) / (delta - eps)))   otherwise,
    g(r) = r / (1 + r^4)^(1/4),

because ``g(r) = r - r^5/4 + ...`` matches the identity to fourth order at the junction (so sigma is
C^4, more than the C^3 required), ``g' = (1 + r^4)^(-5/4) > 0`` (non-decreasing) and ``g -> 1`` (so
``|sigma| < delta``).  ``tanh`` would not do: it is never exactly the identity near 0 and only C^2-matched.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from ...core.errors import ArgumentError, ArgumentTypeError
from ...core.validation import check_array, check_positive

__all__ = ["Saturation", "smooth_saturation"]


def smooth_saturation(s, eps, delta):
    """sigma(s) for a sympy expression or a numpy array.

    For sympy, ``eps`` and ``delta`` may be symbols (the closed loop passes them as arguments, so new
    saturation levels do not recompile anything); the expression is written without ``Piecewise`` as
    ``s - sign(s) m + sign(s) w g(m / w)`` with ``m = max(|s| - eps, 0)`` and ``w = delta - eps``,
    which equals the definition above for every s.

    Parameters
    ----------
    s : sympy.Expr or array_like
        The argument: a sympy expression, or finite numbers.
    eps : float or sympy.Expr
        Half-width of the linear zone, ``0 < eps < delta`` when numeric.
    delta : float or sympy.Expr
        The bound: ``|sigma(s)| < delta``.

    Returns
    -------
    sympy.Expr or numpy.ndarray
        sigma(s), of the kind of ``s``.

    Raises
    ------
    ArgumentError
        For numeric levels that are not ``0 < eps < delta``.
    ArgumentTypeError
        For a numeric ``s`` with symbolic levels.

    Examples
    --------
    >>> import numpy as np
    >>> smooth_saturation(np.array([0.0005, -0.0005]), 0.001, 0.5)
    array([ 0.0005, -0.0005])
    >>> bool(np.all(np.abs(smooth_saturation(np.linspace(-100, 100, 11), 0.001, 0.5)) < 0.5))
    True
    >>> import sympy as sp
    >>> s, eps, delta = sp.symbols("s eps delta", positive=True)
    >>> smooth_saturation(s, eps, delta).subs({s: sp.Rational(1, 2), eps: 1, delta: 2})  # linear zone
    1/2
    """
    where = "smooth_saturation"
    symbolic_levels = isinstance(eps, sp.Basic) or isinstance(delta, sp.Basic)
    if not symbolic_levels:
        eps = check_positive(eps, "eps", where=where)
        delta = check_positive(delta, "delta", where=where)
        if not eps < delta:
            raise ArgumentError(
                where, "delta", f"larger than eps = {eps:g} (a saturation needs 0 < eps < delta)", delta
            )
    width = delta - eps
    if symbolic_levels and not isinstance(s, sp.Basic):
        raise ArgumentTypeError(
            where, "s", "a sympy expression when eps or delta is symbolic (numbers need numeric levels)", s
        )
    if isinstance(s, sp.Basic) or symbolic_levels:
        m = sp.Max(sp.Abs(s) - eps, 0)
        r = m / width
        return s - sp.sign(s) * m + sp.sign(s) * width * r / (1 + r**4) ** sp.Rational(1, 4)
    s = check_array(s, "s", where=where, allow_empty=True)
    r = np.maximum(np.abs(s) - eps, 0.0) / width
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        # g(r) = r / (1 + r^4)^(1/4), written (1 + r^-4)^(-1/4) for r > 1 so that a huge r gives 1
        g = np.where(r > 1.0, (1.0 + np.reciprocal(np.maximum(r, 1.0)) ** 4) ** -0.25, r / (1 + r**4) ** 0.25)
    return np.where(np.abs(s) <= eps, s, np.sign(s) * (eps + width * g))


@dataclass(frozen=True)
class Saturation:
    """Saturation levels of the law (4.40): bounds of sigma(rho), sigma(z1), sigma(z2) and the linear zone.

    The seed's §4.5.4 reads "delta is chosen to be 0.001 and the saturation functions sigma(rho(z)),
    sigma(z1) and sigma(z2) are 0.26, 0.5 and 0.1".  Our reading: 0.26, 0.5 and 0.1 are the bounds of
    the three saturations and 0.001 is the half-width ``eps`` of their linear zone (the seed uses delta
    for both the bound and the linear zone, which cannot both be 0.001 and 0.26).

    Parameters
    ----------
    rho : float, optional
        Bound of sigma(rho(z)) (default 0.26).
    z1 : float, optional
        Bound of sigma(z1) (default 0.5).
    z2 : float, optional
        Bound of sigma(z2) (default 0.1).
    eps : float, optional
        Half-width of the linear zone of the three saturations (default 0.001); every bound exceeds it.

    Raises
    ------
    ArgumentError
        For a level that is not a positive number, or a bound not larger than ``eps``.

    Examples
    --------
    >>> Saturation()  # the seed's levels, §4.5.4
    Saturation(rho=0.26, z1=0.5, z2=0.1, eps=0.001)
    >>> Saturation(z2=0.0005)
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: Saturation: z2 must be larger than eps = 0.001 ...
    """

    rho: float = 0.26
    z1: float = 0.5
    z2: float = 0.1
    eps: float = 0.001

    def __post_init__(self) -> None:
        where = "Saturation"
        for name in ("eps", "rho", "z1", "z2"):
            object.__setattr__(self, name, check_positive(getattr(self, name), name, where=where))
        for name in ("rho", "z1", "z2"):
            if not getattr(self, name) > self.eps:
                raise ArgumentError(
                    where,
                    name,
                    f"larger than eps = {self.eps:g} (bound {name} must exceed the linear zone eps)",
                    getattr(self, name),
                )
