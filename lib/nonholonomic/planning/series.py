"""Exact arithmetic on functions ``sum_k c_k t^p exp(i m omega t)`` (polynomials times harmonics).

The chained form driven by polynomial, piecewise-constant or sinusoidal inputs is integrated by quadrature
alone (``x_k' = x_(k-1) u1``), and products and integrals of such functions stay in the class.  A
:class:`Series` holds one of them on one segment of time (local time from 0), with a fixed base frequency;
the planners of :mod:`nonholonomic.planning.steering` use it to compute states and the effect of each input
coefficient exactly, with no numerical integration.

Examples
--------
>>> import numpy as np
>>> s = Series.sine(2.0, omega=np.pi)          # 2 sin(pi t)
>>> c = s.integral()                           # (2/pi)(1 - cos(pi t))
>>> round(float(c(1.0)), 12) == round(4 / np.pi, 12)
True
>>> (s * s).integral()(2.0).round(12)          # int_0^2 4 sin^2 = 4
np.float64(4.0)
"""

from __future__ import annotations

from math import factorial

import numpy as np
import sympy as sp

__all__ = ["Series"]

_DROP = 1e-300


class Series:
    """``f(t) = Re sum c[(p, m)] t^p exp(i m omega t)`` on one segment (see the module docstring).

    Parameters
    ----------
    terms : dict of (int, int) to complex
        Coefficients by (power of t, harmonic number m).
    omega : float
        Base angular frequency (ignored by terms with m = 0).

    A series is real: each harmonic ``m`` comes with the conjugate coefficient at ``-m`` (the constructors
    build them so, and a raw ``terms`` dict that is not real is refused), which makes products exact
    (``Re(a) Re(b) != Re(a b)`` otherwise).  Sums and products combine series of one base frequency only;
    another ``omega`` is refused (a constant, with no harmonics, combines with any).

    Examples
    --------
    >>> f = Series({(1, 0): 2.0, (0, 1): 0.5, (0, -1): 0.5}, omega=2.0)     # 2 t + cos(2 t)
    >>> f
    Series(3 terms, omega=2)
    >>> bool(np.isclose(f(0.5), 1.0 + np.cos(1.0)))
    True
    >>> bool(np.isclose((f * f - 2.0 * f)(0.5), (1.0 + np.cos(1.0)) ** 2 - 2 * (1.0 + np.cos(1.0))))
    True
    >>> Series({(0, 1): 1.0})                                                 # no conjugate at m = -1
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: Series: terms must be a real series: ...
    >>> f * Series.sine(1.0, 3.0)                                             # another base frequency
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: Series: other must be a series of the same base frequency ...
    """

    __slots__ = ("omega", "terms")

    def __init__(self, terms: dict | None = None, omega: float = 1.0) -> None:
        self.terms = {k: complex(v) for k, v in (terms or {}).items() if abs(v) > _DROP}
        self.omega = float(omega)
        for (power, m), c in self.terms.items():  # real: the products below are exact only then
            partner = self.terms.get((power, -m), 0j)
            if abs(partner - c.conjugate()) > 1e-12 * max(abs(c), 1.0):
                from ..core.errors import ArgumentError

                raise ArgumentError(
                    "Series", "terms", "a real series: at (p, -m) the conjugate of the coefficient at (p, m)",
                    received_text=f"{c!r} at {(power, m)} and {partner!r} at {(power, -m)}",
                )  # fmt: skip

    def _same_frequency(self, other: Series) -> None:
        harmonics = any(m for _, m in self.terms) and any(m for _, m in other.terms)
        if harmonics and other.omega != self.omega:
            from ..core.errors import ArgumentError

            raise ArgumentError(
                "Series", "other", f"a series of the same base frequency omega = {self.omega:g}",
                received_text=f"omega = {other.omega:g}",
            )  # fmt: skip

    # -------------------------------------------------------------- constructors
    @classmethod
    def constant(cls, value: float, omega: float = 1.0) -> Series:
        """The constant function.

        Parameters
        ----------
        value : float
            The constant.
        omega : float, optional
            The base frequency of the result (for sums and products with other series).

        Examples
        --------
        >>> Series.constant(3.0)([0.0, 1.0])
        array([3., 3.])
        """
        return cls({(0, 0): value}, omega)

    @classmethod
    def polynomial(cls, coefficients, omega: float = 1.0) -> Series:
        """``sum_p coefficients[p] t^p``.

        Parameters
        ----------
        coefficients : sequence of float
            The coefficients, lowest power first.
        omega : float, optional
            The base frequency of the result (for sums and products with other series).

        Examples
        --------
        >>> p = Series.polynomial([1.0, 0.0, 2.0])     # 1 + 2 t^2
        >>> float(p(2.0)), float(p.derivative()(2.0))
        (9.0, 8.0)
        """
        return cls({(p, 0): c for p, c in enumerate(coefficients)}, omega)

    @classmethod
    def sine(cls, amplitude: float, omega: float, harmonic: int = 1) -> Series:
        """``amplitude sin(harmonic omega t)``.

        Parameters
        ----------
        amplitude : float
            The amplitude.
        omega : float
            Base angular frequency (rad per unit time).
        harmonic : int, optional
            The multiple of ``omega`` (default 1).

        Examples
        --------
        >>> float(Series.sine(2.0, np.pi, harmonic=2)(0.25))    # 2 sin(pi / 2)
        2.0
        """
        return cls({(0, harmonic): -0.5j * amplitude, (0, -harmonic): 0.5j * amplitude}, omega)

    @classmethod
    def cosine(cls, amplitude: float, omega: float, harmonic: int = 1) -> Series:
        """``amplitude cos(harmonic omega t)``.

        Parameters
        ----------
        amplitude, omega, harmonic
            As for :meth:`sine`.

        Examples
        --------
        >>> c = Series.cosine(1.0, np.pi)
        >>> float(c(1.0)), float(c.derivative()(0.5))     # cos(pi), -pi sin(pi / 2)
        (-1.0, -3.141592653589793)
        """
        return cls({(0, harmonic): 0.5 * amplitude, (0, -harmonic): 0.5 * amplitude}, omega)

    # -------------------------------------------------------------- algebra
    def _other(self, other) -> Series:
        if isinstance(other, Series):
            return other
        return Series.constant(float(other), self.omega)

    def __add__(self, other) -> Series:
        other = self._other(other)
        self._same_frequency(other)
        terms = dict(self.terms)
        for k, v in other.terms.items():
            terms[k] = terms.get(k, 0) + v
        return Series(terms, self.omega)

    __radd__ = __add__

    def __neg__(self) -> Series:
        return Series({k: -v for k, v in self.terms.items()}, self.omega)

    def __sub__(self, other) -> Series:
        return self + (-self._other(other))

    def __rsub__(self, other) -> Series:
        return self._other(other) - self

    def __mul__(self, other) -> Series:
        if not isinstance(other, Series):
            return Series({k: v * float(other) for k, v in self.terms.items()}, self.omega)
        self._same_frequency(other)
        terms: dict = {}
        for (p1, m1), a in self.terms.items():
            for (p2, m2), b in other.terms.items():
                key = (p1 + p2, m1 + m2)
                terms[key] = terms.get(key, 0) + a * b
        return Series(terms, self.omega)

    __rmul__ = __mul__

    def integral(self) -> Series:
        """The antiderivative that vanishes at t = 0.

        Computed term by term in closed form (``t^p e^{lam t}`` integrates to the same class).

        Examples
        --------
        >>> import sympy as sp
        >>> Series.sine(1.0, 1.0).integral().to_sympy(sp.Symbol("t"))
        1.0 - 1.0*cos(1.0*t)
        >>> float(Series.polynomial([1.0, 0.0, 2.0]).integral()(1.0))   # 1 + 2/3
        1.6666666666666665
        """
        terms: dict = {}
        constant = 0j
        for (p, m), c in self.terms.items():
            if m == 0:
                terms[(p + 1, 0)] = terms.get((p + 1, 0), 0) + c / (p + 1)
                continue
            lam = 1j * m * self.omega
            # int t^p e^{lam t} = e^{lam t} sum_j (-1)^j p!/(p-j)! t^(p-j) / lam^(j+1)
            for j in range(p + 1):
                coefficient = c * (-1) ** j * factorial(p) / factorial(p - j) / lam ** (j + 1)
                terms[(p - j, m)] = terms.get((p - j, m), 0) + coefficient
            constant -= c * (-1) ** p * factorial(p) / lam ** (p + 1)
        terms[(0, 0)] = terms.get((0, 0), 0) + constant
        return Series(terms, self.omega)

    def derivative(self) -> Series:
        """``f'``.

        Examples
        --------
        >>> f = Series.sine(1.0, 2.0) * Series.polynomial([0.0, 1.0], omega=2.0)   # t sin(2 t)
        >>> bool(np.isclose(f.derivative()(0.3), np.sin(0.6) + 0.6 * np.cos(0.6)))
        True
        """
        terms: dict = {}
        for (p, m), c in self.terms.items():
            if p:
                terms[(p - 1, m)] = terms.get((p - 1, m), 0) + p * c
            if m:
                terms[(p, m)] = terms.get((p, m), 0) + 1j * m * self.omega * c
        return Series(terms, self.omega)

    # -------------------------------------------------------------- evaluation
    def __call__(self, t) -> np.ndarray:
        """The (real) values at times ``t``.

        Parameters
        ----------
        t : float or array_like
            Local times of the segment.

        Returns
        -------
        numpy.ndarray
            Of the shape of ``t`` (0-d for a scalar).

        Examples
        --------
        >>> Series.cosine(2.0, np.pi)([0.0, 0.5, 1.0]).round(12)
        array([ 2.,  0., -2.])
        """
        t = np.asarray(t, dtype=float)
        out = np.zeros(t.shape, dtype=complex)
        for (p, m), c in self.terms.items():
            term = c * t**p if p else np.full(t.shape, c)
            if m:
                term = term * np.exp(1j * m * self.omega * t)
            out = out + term
        return out.real

    def to_sympy(self, t: sp.Symbol) -> sp.Expr:
        """The function as a real sympy expression of ``t`` (floats as coefficients).

        Parameters
        ----------
        t : sympy.Symbol
            The time symbol.

        Examples
        --------
        >>> import sympy as sp
        >>> t = sp.Symbol("t")
        >>> Series.polynomial([1.0, 0.0, 2.0]).to_sympy(t)
        2.0*t**2 + 1.0
        >>> (Series.sine(2.0, 1.0) + 1.0).to_sympy(t)
        2.0*sin(1.0*t) + 1.0
        """
        expr = sp.Integer(0)
        pairs: dict = {}
        for (p, m), c in self.terms.items():
            key = (p, abs(m))
            pairs.setdefault(key, []).append((m, c))
        for (p, m), items in sorted(pairs.items()):
            if m == 0:
                value = sum(c for _, c in items).real
                if abs(value) > 1e-300:
                    expr += sp.Float(value) * t**p
                continue
            # Re(c e^{i m w t}) = Re(c) cos - Im(c) sin; the conjugate term adds the same
            cos_part = sum(c.real for _, c in items)
            sin_part = sum((-c.imag if mm > 0 else c.imag) for mm, c in items)
            angle = m * self.omega * t
            if abs(cos_part) > 1e-300:
                expr += sp.Float(cos_part) * t**p * sp.cos(angle)
            if abs(sin_part) > 1e-300:
                expr += sp.Float(sin_part) * t**p * sp.sin(angle)
        return expr

    def __repr__(self) -> str:
        return f"Series({len(self.terms)} terms, omega={self.omega:g})"
