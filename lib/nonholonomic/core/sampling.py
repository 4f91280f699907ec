"""Random states of a model, drawn from its ranges and kept away from its singular set."""

from __future__ import annotations

import numpy as np

from .errors import ArgumentError
from .numerics import CompiledNumerics
from .validation import check_integer, check_rng, check_scalar

__all__ = ["sample_states"]


def sample_states(
    numerics: CompiledNumerics, rng: np.random.Generator, count: int, *, margin: float = 0.05, where: str
) -> np.ndarray:
    """Draw ``count`` states from the model's ``state_ranges`` at least ``margin`` from its singularities.

    Parameters
    ----------
    numerics : CompiledNumerics
        The compiled model.
    rng : numpy.random.Generator
        The random generator.
    count : int
        How many states.
    margin : float, optional
        Smallest ``|d(q)|`` kept for every singular quantity d (default 0.05).
    where : str
        The caller, for messages.

    Returns
    -------
    numpy.ndarray
        Shape ``(count, n)``.

    Raises
    ------
    ArgumentError
        For a negative or non-integer count, a negative margin, or a margin so large that no state of
        the ranges is that far from the singular set.

    Examples
    --------
    >>> import numpy as np, sympy as sp
    >>> from nonholonomic.core.model import SymbolicModel
    >>> x, th = sp.symbols("x theta")
    >>> numerics = CompiledNumerics(SymbolicModel((x, th), [[1 / sp.cos(th), 0], [0, 1]]))
    >>> q = sample_states(numerics, np.random.default_rng(0), 50, margin=0.1, where="demo")
    >>> q.shape, bool(np.all(np.abs(np.cos(q[:, 1])) > 0.1))
    ((50, 2), True)
    """
    model = numerics.model
    rng = check_rng(rng, "rng", where=where)
    count = check_integer(count, "count", where=where, minimum=0)
    margin = check_scalar(margin, "margin", where=where, nonnegative=True)
    low = np.array([model.state_ranges[s][0] for s in model.state_names])
    high = np.array([model.state_ranges[s][1] for s in model.state_names])
    kept: list[np.ndarray] = []
    for _ in range(1000):
        if len(kept) >= count:
            break
        q = rng.uniform(low, high, size=(max(count, 8), model.n))
        d = numerics.singular_values(numerics.arguments(q))
        if d is not None:
            q = q[np.all(np.abs(d) > margin, axis=-1)]
        kept.extend(q)
    else:
        raise ArgumentError(
            where,
            "margin",
            "small enough that states of state_ranges lie that far from the singular set",
            margin,
        )
    return np.array(kept[:count], dtype=float).reshape(count, model.n)
