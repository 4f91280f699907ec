"""The python-control bridge: a driftless system as a :class:`control.NonlinearIOSystem`."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

from .errors import ArgumentTypeError

if TYPE_CHECKING:  # pragma: no cover
    from .system import DriftlessSystem

__all__ = ["to_nlsys"]


def to_nlsys(system: DriftlessSystem, name: str | None = None, *, parameters: Mapping | None = None):
    """``system`` as a python-control :class:`control.NonlinearIOSystem` (the output is the full state).

    Parameters
    ----------
    system : DriftlessSystem
        The system.
    name : str, optional
        The I/O system's name (default the system's).
    parameters : mapping, optional
        Parameter overrides, checked now (not at the first evaluation).

    Returns
    -------
    control.NonlinearIOSystem
        With the model's state and input names.

    Examples
    --------
    >>> from nonholonomic.models import unicycle
    >>> sys = to_nlsys(unicycle(), "unicycle")
    >>> sys.nstates, sys.ninputs, sys.noutputs
    (3, 2, 3)
    """
    import control

    where = f"{system.name}.to_nlsys"
    system.parameter_vector(parameters, where=where)  # refuse bad values now, not mid-run
    fixed = dict(parameters or {})
    if name is not None and not isinstance(name, str):
        raise ArgumentTypeError(where, "name", "a string", name)

    def update(t, x, u, params):
        return system.rhs(x, u, parameters=fixed)

    return control.nlsys(
        update,
        None,
        inputs=list(system.inputs),
        states=list(system.state_names),
        outputs=list(system.state_names),
        name=name or system.name,
    )
