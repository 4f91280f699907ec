"""What can go wrong between a controller and its vehicle: one small, documented, reusable object."""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import numpy as np

__all__ = ["NOMINAL", "Perturbation"]

_WHERE = "Perturbation"


def _vector(value, name: str, size: int, *, positive: bool = False, allow_inf: bool = False) -> tuple:
    from ..core.errors import ArgumentError
    from ..core.validation import check_array

    a = check_array(value, name, where=_WHERE, ndim=(0, 1), finite=not allow_inf)
    if np.any(np.isnan(a)):
        raise ArgumentError(_WHERE, name, "numbers (not NaN)", value)
    if a.ndim == 1 and a.size != size:
        raise ArgumentError(_WHERE, name, f"a number or {size} numbers", received_text=f"{a.size} numbers")
    if positive and np.any(a <= 0):
        raise ArgumentError(_WHERE, name, "positive", value)
    if not positive and np.any(a < 0):
        raise ArgumentError(_WHERE, name, "non-negative", value)
    return tuple(float(v) for v in np.broadcast_to(a, (size,)))


@dataclass(frozen=True)
class Perturbation:
    """The disturbances of a sampled-data run (see :mod:`nonholonomic.sim.sampled`).

    Every field has the value of an ideal loop by default except the sample period; a loop with this
    object's defaults differs from the continuous closed loop only by sampling every 10 ms.

    Parameters
    ----------
    noise : float or sequence of float
        Standard deviation of the Gaussian measurement noise added to each plant state the controller reads
        (one number for all states, or one per state; units of the states: m and rad for the AUV).
    saturation : float or (4,) sequence
        Actuator limits ``|w_i| <= L_i`` on the plant's inputs (``inf``: none).  For the original AUV the
        inputs are ``(v, wx, wy, wz)`` in m/s and rad/s.
    current : (3,) sequence
        A constant world-frame drift velocity (m/s) added to the AUV's ``(x', y', z')``; the original plant
        only (the chained and power plants have no world frame).
    gain : float or (4,) sequence
        Multiplicative actuator gain: the plant receives ``gain_i * w_i`` (1: exact actuators).
    gain_spread : float
        Relative standard deviation of a random gain error drawn once per run (``gain_i (1 + s n_i)``).
    period : float
        Sample period ``h`` (s) of the zero-order hold.
    delay : int
        Measurement delay in whole samples (the law at ``t_k`` reads the state of ``t_{k-delay}``).

    Examples
    --------
    >>> p = Perturbation(noise=0.01, saturation=2.0, current=(0.1, 0, 0))
    >>> p.saturation_vector()
    array([2., 2., 2., 2.])
    >>> p.is_nominal, NOMINAL.is_nominal
    (False, True)
    >>> Perturbation(period=0.0)
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: Perturbation: period must be a positive finite number; got 0.0
    """

    noise: float | tuple = 0.0
    saturation: float | tuple = np.inf
    current: tuple = (0.0, 0.0, 0.0)
    gain: float | tuple = 1.0
    gain_spread: float = 0.0
    period: float = 0.01
    delay: int = 0

    def __post_init__(self) -> None:
        from ..core.validation import check_integer, check_positive, check_scalar

        noise = np.ndim(self.noise) and len(self.noise)
        if noise:
            object.__setattr__(self, "noise", _vector(self.noise, "noise", int(noise)))
        else:
            object.__setattr__(
                self, "noise", check_scalar(self.noise, "noise", where=_WHERE, nonnegative=True)
            )
        sat = _vector(self.saturation, "saturation", 4, positive=True, allow_inf=True)
        object.__setattr__(self, "saturation", sat[0] if len(set(sat)) == 1 else sat)
        current = _vector_signed(self.current, "current", 3)
        object.__setattr__(self, "current", current)
        gain = _vector(self.gain, "gain", 4, positive=True)
        object.__setattr__(self, "gain", gain[0] if len(set(gain)) == 1 else gain)
        spread = check_scalar(self.gain_spread, "gain_spread", where=_WHERE, nonnegative=True, high=0.5)
        object.__setattr__(self, "gain_spread", spread)
        object.__setattr__(self, "period", check_positive(self.period, "period", where=_WHERE))
        object.__setattr__(self, "delay", check_integer(self.delay, "delay", where=_WHERE, minimum=0))

    # ----------------------------------------------------------------------------------- vectors
    def noise_vector(self, n: int) -> np.ndarray:
        """The noise's standard deviation for each of ``n`` plant states.

        Parameters
        ----------
        n : int
            Number of plant states.

        Examples
        --------
        >>> Perturbation(noise=0.1).noise_vector(3)
        array([0.1, 0.1, 0.1])
        """
        if isinstance(self.noise, tuple):
            if len(self.noise) != n:
                from ..core.errors import ArgumentError

                raise ArgumentError(_WHERE, "noise", f"a number or {n} numbers (one per plant state)",
                                    received_text=f"{len(self.noise)} numbers")  # fmt: skip
            return np.array(self.noise)
        return np.full(n, float(self.noise))

    def saturation_vector(self) -> np.ndarray:
        """The four actuator limits.

        Examples
        --------
        >>> Perturbation(saturation=(1, 2, 3, 4)).saturation_vector()
        array([1., 2., 3., 4.])
        """
        return np.broadcast_to(np.asarray(self.saturation, dtype=float), (4,)).copy()

    def gain_vector(self) -> np.ndarray:
        """The four actuator gains.

        Examples
        --------
        >>> Perturbation(gain=0.9).gain_vector()
        array([0.9, 0.9, 0.9, 0.9])
        """
        return np.broadcast_to(np.asarray(self.gain, dtype=float), (4,)).copy()

    def current_vector(self) -> np.ndarray:
        """The current ``(c_x, c_y, c_z)`` in m/s.

        Examples
        --------
        >>> Perturbation(current=(0.1, 0, 0)).current_vector()
        array([0.1, 0. , 0. ])
        """
        return np.asarray(self.current, dtype=float)

    def samples(self, t_final: float, *, where: str = _WHERE) -> int:
        """The number of samples ``K = round(t_final / period)`` of a run (refused if none fit the delay).

        Parameters
        ----------
        t_final : float
            The horizon in seconds.
        where : str, optional
            The function named in the error.

        Examples
        --------
        >>> Perturbation(period=0.05).samples(10.0)
        200
        >>> Perturbation(period=0.05, delay=4).samples(0.2, where="monte_carlo")
        Traceback (most recent call last):
        ...
        nonholonomic.core.errors.ArgumentError: monte_carlo: perturbation must be a sample period ...
        """
        K = int(round(t_final / self.period))
        if K < 1 or self.delay >= K:
            from ..core.errors import ArgumentError

            raise ArgumentError(
                where,
                "perturbation",
                "a sample period and a delay shorter than the horizon",
                received_text=f"period {self.period:g} s, delay {self.delay} samples, t_final {t_final:g} s",
            )
        return K

    def random_gains(self, rng: np.random.Generator, rows: int) -> np.ndarray:
        """``(rows, 4)`` actuator gains ``gain_i (1 + gain_spread n_i)`` with ``n_i`` drawn from ``rng``.

        Parameters
        ----------
        rng : numpy.random.Generator
            The source of the random gain errors (drawn even when ``gain_spread`` is 0, so that the
            noise drawn after them is the same at every spread).
        rows : int
            The number of runs.

        Examples
        --------
        >>> Perturbation(gain=0.9).random_gains(np.random.default_rng(0), 2)
        array([[0.9, 0.9, 0.9, 0.9],
               [0.9, 0.9, 0.9, 0.9]])
        """
        return self.gain_vector() * (1.0 + self.gain_spread * rng.standard_normal((rows, 4)))

    # ------------------------------------------------------------------------------------ reports
    @property
    def is_nominal(self) -> bool:
        """No noise, no saturation, no current, exact gains, no delay (sampling aside)."""
        return (
            not np.any(np.asarray(self.noise))
            and bool(np.all(np.isinf(self.saturation_vector())))
            and not np.any(self.current_vector())
            and bool(np.all(self.gain_vector() == 1.0))
            and self.gain_spread == 0.0
            and self.delay == 0
        )

    def with_(self, **changes) -> Perturbation:
        """A copy with some fields changed (checked again).

        Parameters
        ----------
        **changes
            New values of fields.

        Examples
        --------
        >>> NOMINAL.with_(delay=2).delay
        2
        """
        from ..core.validation import check_field_names

        return replace(self, **check_field_names(changes, Perturbation, where="Perturbation.with_"))

    def as_dict(self) -> dict:
        """JSON-ready fields (``inf`` written as ``None``).

        Examples
        --------
        >>> Perturbation(noise=0.01).as_dict()["saturation"] is None
        True
        """

        def clean(v):
            if isinstance(v, tuple):
                return [clean(x) for x in v]
            return None if isinstance(v, float) and np.isinf(v) else v

        return {k: clean(v) for k, v in asdict(self).items()}


def _vector_signed(value, name: str, size: int) -> tuple:
    from ..core.errors import ArgumentError
    from ..core.validation import check_array

    a = check_array(value, name, where=_WHERE, shape=(size,))
    if a.shape != (size,):  # pragma: no cover - check_array enforces the shape
        raise ArgumentError(_WHERE, name, f"{size} numbers", value)
    return tuple(float(v) for v in a)


#: The ideal loop, sampled every 10 ms.
NOMINAL = Perturbation()
