"""Exceptions raised by the library.

Every numeric routine that meets a configuration where a model is undefined raises
:class:`SingularConfigurationError` instead of returning ``nan`` or a huge number.
"""

from __future__ import annotations

__all__ = ["SingularConfigurationError"]


class SingularConfigurationError(ValueError):
    """A configuration at which a vector field, map or controller is undefined.

    Parameters
    ----------
    message : str
        Human-readable explanation (what is undefined and why).
    states : tuple of str, optional
        Names of the states involved (for example ``("theta",)``).
    reason : str, optional
        The condition that failed, for example ``"cos(theta) = 0"``.
    row : int, optional
        For batch evaluations, the index of the first offending row.
    time : float, optional
        For simulations, the time at which the singularity was met.

    Examples
    --------
    >>> err = SingularConfigurationError("g1 undefined", states=("phi",), reason="cos(phi) = 0")
    >>> err.states, err.reason
    (('phi',), 'cos(phi) = 0')
    >>> isinstance(err, ValueError)
    True
    """

    def __init__(
        self,
        message: str,
        *,
        states: tuple[str, ...] = (),
        reason: str = "",
        row: int | None = None,
        time: float | None = None,
    ) -> None:
        super().__init__(message)
        self.states = tuple(states)
        self.reason = reason
        self.row = row
        self.time = time
