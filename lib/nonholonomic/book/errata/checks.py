"""The errata's generic checkers and their one tolerance policy.

An erratum is confirmed when the seed's version fails a property and the corrected version holds it.  Most
properties are of three kinds, each with a checker here that builds the erratum's ``check``:

* :func:`formula` - a formula against the truth at random points: the seed's and the corrected version are
  both sympy expressions (compiled once; the LaTeX an entry shows is their typeset by :func:`equation`, which
  the table fills in from the chapter's ``TYPESET``), the truth is computed independently with each sample (a
  definition, central differences along the flow, an elementary rotation product, ...); :func:`identity` is
  its exact symbolic twin;
* :func:`rank` - full rank of a matrix or full accessibility rank of a system;
* :func:`simulation` - a simulated run and the error it must keep small.

Bespoke checks (a chapter's ``_check_*`` functions) remain only where the property is none of these (shapes,
singular sets, averaging, escape times, ...); their data entry says why in one line (``"bespoke"``).  They
decide with :func:`holds` too.

A chapter module's ``CHECKS`` is cheap to build: :func:`typeset` and :func:`deferred` put off the sympy work
(the LaTeX to compare with the data, a compiled formula) until it is asked for or the check first runs;
:func:`auv` and :func:`auv_chained` are the models most tables check against, and :func:`euler_trig` the
trigonometry of their Euler angles.

The tolerance policy is :func:`tolerance` (:data:`TOLERANCES` holds its levels): a residual below the level
of its kind of computation means "holds", a quantity above ``tolerance("significant")`` is nonzero.

Examples
--------
>>> tolerance("exact"), tolerance("differenced"), tolerance("significant")
(1e-09, 1e-06, 0.001)
>>> holds(3e-7, "differenced"), holds(3e-7)
(True, False)
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import cache, partial
from types import MappingProxyType

import numpy as np
import sympy as sp

from . import CheckResult

__all__ = [
    "SAMPLES",
    "TOLERANCES",
    "auv",
    "auv_chained",
    "deferred",
    "equation",
    "euler_trig",
    "formula",
    "holds",
    "identity",
    "random_states",
    "rank",
    "residual",
    "simulation",
    "tolerance",
    "typeset",
    "verdict",
    "versions",
]

#: The tolerance policy, one level per kind of computation (read it through :func:`tolerance`):
#: ``exact`` - closed forms evaluated in double precision; ``differenced`` - derivatives by central
#: differences (h ~ 1e-6) and integrated trajectories (solver tolerances ~ 1e-9 relative); ``significant`` -
#: a determinant, eigenvalue or gap at well-conditioned random states counts as nonzero above it.
TOLERANCES = MappingProxyType({"exact": 1e-9, "differenced": 1e-6, "significant": 1e-3})

#: Random states (and inputs) each check evaluates at.
SAMPLES = 24


def tolerance(kind: str = "exact") -> float:
    """The errata's one tolerance policy: the level below which a residual of ``kind`` means "holds".

    Parameters
    ----------
    kind : {"exact", "differenced", "significant"}
        The kind of computation (see :data:`TOLERANCES`).

    Returns
    -------
    float

    Examples
    --------
    >>> tolerance("differenced")
    1e-06
    """
    if kind not in TOLERANCES:
        raise ValueError(f"tolerance: kind must be one of {tuple(TOLERANCES)}; got {kind!r}")
    return TOLERANCES[kind]


def holds(value: float, kind: str = "exact") -> bool:
    """Whether a residual ``value`` is below :func:`tolerance` of its ``kind`` (NaN never holds).

    Parameters
    ----------
    value : float
        A residual ``max |version - truth|``.
    kind : str, optional
        The kind of computation (default ``"exact"``).

    Returns
    -------
    bool

    Examples
    --------
    >>> holds(1e-12), holds(float("nan"))
    (True, False)
    """
    return bool(value < tolerance(kind))


def random_states(system, count: int = SAMPLES, seed: int = 1221, margin: float = 0.1) -> np.ndarray:
    """``count`` reproducible random states of ``system``, at least ``margin`` from its singular set.

    Parameters
    ----------
    system : DriftlessSystem
        The model.
    count : int, optional
        How many (default :data:`SAMPLES`).
    seed : int, optional
        The random seed.
    margin : float, optional
        Distance to the singular set.

    Returns
    -------
    numpy.ndarray

    Examples
    --------
    >>> from nonholonomic.models import unicycle
    >>> random_states(unicycle(), 5).shape
    (5, 3)
    """
    return system.sample_states(np.random.default_rng(seed), count, margin=margin)


def residual(a, b) -> float:
    """``max |a - b|`` (NaN where either is not finite).

    Parameters
    ----------
    a, b : array_like
        Values to compare (broadcast).

    Returns
    -------
    float

    Examples
    --------
    >>> residual([1.0, 2.0], [1.0, 2.5])
    0.5
    """
    gap = np.abs(np.asarray(a, dtype=float) - np.asarray(b, dtype=float))
    return float(np.max(gap)) if np.all(np.isfinite(gap)) else float("nan")


def verdict(
    seed_residual: float, correct_residual: float, what: str, *, count: int = SAMPLES, kind: str = "exact"
) -> CheckResult:
    """Both versions compared with the truth: each holds where its residual is below the policy's level.

    Parameters
    ----------
    seed_residual, correct_residual : float
        ``max |version - truth|`` of the seed's and of the corrected version.
    what : str
        The quantity compared, for the detail (for example ``"u3 - x4'"``).
    count : int, optional
        Over how many sampled points (for the detail).
    kind : str, optional
        The kind of computation for :func:`tolerance` (default ``"exact"``).

    Returns
    -------
    CheckResult

    Examples
    --------
    >>> verdict(0.3, 1e-12, "u - u'").passed
    True
    """
    return CheckResult(
        seed_holds=holds(seed_residual, kind),
        correct_holds=holds(correct_residual, kind),
        detail=f"max |{what}| over {count} sampled points: seed {seed_residual:.3g}, "
        f"library {correct_residual:.3g}",
    )


def _matrix(expression) -> sp.Matrix:
    if not isinstance(expression, (sp.Basic, sp.MatrixBase)):
        raise TypeError(f"expected a sympy expression or matrix; got {type(expression).__name__}")
    return sp.Matrix(expression) if isinstance(expression, sp.MatrixBase) else sp.Matrix([expression])


def equation(lhs: str, expression) -> str:
    """``$lhs = <LaTeX of expression>$``: the text an entry shows, generated from its sympy expression.

    Parameters
    ----------
    lhs : str
        LaTeX of the left-hand side (for example ``"u_3"``).
    expression : sympy.Expr or sympy.Matrix
        The right-hand side, the same object the checker evaluates.

    Returns
    -------
    str

    Examples
    --------
    >>> import sympy as sp
    >>> equation("y", 2 * sp.sin(sp.Symbol("x")))
    '$y = 2 \\\\sin {x}$'
    """
    return f"${lhs} = {sp.latex(expression, fold_func_brackets=True)}$"


def formula(
    symbols: Sequence[sp.Symbol],
    seed,
    correct,
    sample: Callable[[], tuple[np.ndarray, np.ndarray]],
    what: str,
    *,
    kind: str = "exact",
) -> Callable[[], CheckResult]:
    """A check: the seed's and the corrected sympy formula against an independent truth at random points.

    Parameters
    ----------
    symbols : sequence of sympy.Symbol
        The arguments, in the order of the columns of the sampled points.
    seed, correct : sympy.Expr or sympy.Matrix
        The seed's formula as printed and the corrected one (same shape).
    sample : callable
        ``() -> (points, truth)``: random points ``(N, len(symbols))`` and the true values there, ``(N,)``
        for a scalar or ``(N, r, c)`` (or ``(N, r)`` for a column) for a matrix, computed independently.
    what : str
        The quantity compared, for the detail.
    kind : str, optional
        The kind of computation for :func:`tolerance` (default ``"exact"``; ``"differenced"`` when the truth
        is measured by differences or integration).

    Returns
    -------
    callable
        ``() -> CheckResult``.

    Examples
    --------
    >>> import numpy as np, sympy as sp
    >>> x = sp.Symbol("x")
    >>> def sample():
    ...     p = np.linspace(0.1, 1, 5)[:, None]
    ...     return p, np.sin(2 * p[:, 0])
    >>> formula([x], 2 * sp.sin(x), 2 * sp.sin(x) * sp.cos(x), sample, "sin 2x")().passed
    True
    >>> formula([x], sp.sin(2 * x), 2 * sp.sin(x) * sp.cos(x), sample, "sin 2x")().passed  # seed right
    False
    """
    from ...core.numeric import compile_matrix

    seed_matrix, correct_matrix = _matrix(seed), _matrix(correct)
    if seed_matrix.shape != correct_matrix.shape:
        raise ValueError(
            f"formula: seed {seed_matrix.shape} and correct {correct_matrix.shape} differ in shape"
        )
    seed_values = compile_matrix(seed_matrix, tuple(symbols))
    correct_values = compile_matrix(correct_matrix, tuple(symbols))

    def check() -> CheckResult:
        points, truth = sample()
        truth = np.asarray(truth, dtype=float).reshape(len(points), *seed_matrix.shape)
        return verdict(
            residual(seed_values(points), truth),
            residual(correct_values(points), truth),
            what,
            count=len(points),
            kind=kind,
        )

    return check


def identity(seed, correct, truth, what: str) -> Callable[[], CheckResult]:
    """A check: the seed's and the corrected formula against a symbolic truth, exactly (``version = truth``).

    Parameters
    ----------
    seed, correct, truth : sympy.Expr or sympy.Matrix, or callables returning one
        The seed's formula, the corrected one and the truth (callables are evaluated when the check runs).
    what : str
        The quantity compared, for the detail.

    Returns
    -------
    callable
        ``() -> CheckResult``.

    Examples
    --------
    >>> import sympy as sp
    >>> x = sp.Symbol("x")
    >>> identity(sp.cos(x) ** 2, 1 - sp.sin(x) ** 2, sp.cos(2 * x) / 2 + sp.Rational(1, 2), "cos^2")().passed
    False
    >>> identity(sp.cos(x), sp.cos(x) ** 2, sp.cos(2 * x) / 2 + sp.Rational(1, 2), "cos^2")().passed
    True
    """
    from ...core.symbolic import is_zero

    def value(x):
        return _matrix(x() if callable(x) and not isinstance(x, (sp.Basic, sp.MatrixBase)) else x)

    def check() -> CheckResult:
        s, c, t = value(seed), value(correct), value(truth)
        gaps = [sp.simplify(v - t) if v.shape == t.shape else None for v in (s, c)]
        ok = [g is not None and all(is_zero(e) for e in g) for g in gaps]
        shown = [
            "shape " + str(v.shape) if g is None else str(g[0] if g.shape == (1, 1) else g)
            for v, g in zip((s, c), gaps)
        ]
        return CheckResult(ok[0], ok[1], f"{what}: seed - truth = {shown[0]}, library - truth = {shown[1]}")

    return check


def _rank(target) -> tuple[int, int, str]:
    """(rank, full rank, what is ranked) of a system or a sympy matrix (or of a callable returning one)."""
    from ...core.system import DriftlessSystem

    if callable(target) and not isinstance(target, (DriftlessSystem, sp.MatrixBase)):
        target = target()
    if isinstance(target, DriftlessSystem):
        from ...analysis.controllability import accessibility

        return accessibility(target).rank, target.n, "accessibility rank"
    return _matrix(target).rank(simplify=True), _matrix(target).rows, "rank"


def rank(seed, correct, what: str) -> Callable[[], CheckResult]:
    """A check: a version holds when it has full row rank (a matrix) or full accessibility rank (a system).

    Parameters
    ----------
    seed, correct : DriftlessSystem or sympy.Matrix, or a callable returning one
        The seed's and the corrected object: a system is full when its accessibility rank is ``n``, a matrix
        when its rank is its number of rows (independent rows: coordinates, a decoupling matrix).
    what : str
        What is ranked, for the detail.

    Returns
    -------
    callable
        ``() -> CheckResult``.

    Examples
    --------
    >>> import sympy as sp
    >>> x, y = sp.symbols("x y")
    >>> rank(sp.Matrix([[x, y], [2 * x, 2 * y]]), sp.Matrix([[x, y], [y, x]]), "M")().passed
    True
    >>> rank(sp.eye(2), sp.Matrix([[x, y], [y, x]]), "M")().passed  # the seed's matrix is full too
    False
    """

    def check() -> CheckResult:
        (rs, fs, label), (rc, fc, _) = _rank(seed), _rank(correct)
        return CheckResult(
            rs == fs, rc == fc, f"{label} of {what}: seed {rs} (of {fs}), library {rc} (of {fc})"
        )

    return check


def simulation(
    seed: Callable[[], object],
    correct: Callable[[], object],
    error: Callable[[object], float],
    what: str,
    *,
    kind: str = "differenced",
) -> Callable[[], CheckResult]:
    """A check: each version's simulated run must complete with ``error(run)`` below the policy's level.

    Parameters
    ----------
    seed, correct : callable
        ``() -> run`` (a :class:`~nonholonomic.sim.result.SimulationResult` or anything with ``completed``) of
        the seed's and of the corrected version.
    error : callable
        ``run -> float``: the error that must be small (for example ``max |x - x_d|``).
    what : str
        The error measured, for the detail.
    kind : str, optional
        The kind of computation for :func:`tolerance` (default ``"differenced"``: integrated trajectories).

    Returns
    -------
    callable
        ``() -> CheckResult``.

    Examples
    --------
    >>> from types import SimpleNamespace as Run
    >>> check = simulation(lambda: Run(completed=True, e=0.4), lambda: Run(completed=True, e=1e-9),
    ...                    lambda run: run.e, "e")
    >>> check().passed
    True
    """

    def check() -> CheckResult:
        errors = []
        for make in (seed, correct):
            run = make()
            errors.append(float(error(run)) if getattr(run, "completed", True) else float("inf"))
        return CheckResult(
            holds(errors[0], kind),
            holds(errors[1], kind),
            f"{what}: seed {errors[0]:.3g}, library {errors[1]:.3g}",
        )

    return check


def deferred(factory: Callable[..., Callable[[], CheckResult]], *args) -> Callable[[], CheckResult]:
    """A check that ``factory(*args)`` builds on its first run (a chapter's ``CHECKS`` names it for free).

    Parameters
    ----------
    factory, *args : callable and its positional arguments
        ``factory(*args)`` returns the check: for example a function calling :func:`formula`, which compiles
        its expressions (bind keywords with :func:`functools.partial`).

    Returns
    -------
    callable
        ``() -> CheckResult``.

    Examples
    --------
    >>> built = []
    >>> check = deferred(lambda what: built.append(what) or (lambda: CheckResult(False, True, what)), "demo")
    >>> len(built)
    0
    >>> check().passed, check().detail, len(built)  # built once, on the first run
    (True, 'demo', 1)
    """
    build = cache(partial(factory, *args))

    def check() -> CheckResult:
        return build()()

    return check


def typeset(lhs: str, build: Callable[..., object], *args) -> Callable[[], str]:
    """``() -> equation(lhs, build(*args))``: an entry's LaTeX, typeset from its expression when asked for.

    Parameters
    ----------
    lhs : str
        LaTeX of the left-hand side.
    build, *args : callable and its positional arguments
        ``build(*args)`` is the sympy expression the check evaluates.

    Returns
    -------
    callable
        ``() -> str``.

    Examples
    --------
    >>> import sympy as sp
    >>> typeset("y", lambda k: k * sp.Symbol("x"), 3)()
    '$y = 3 x$'
    """
    return lambda: equation(lhs, build(*args))


def versions(lhs: str, build: Callable[[bool], object]) -> dict[str, Callable[[], str]]:
    """An entry's ``seed`` and ``correct`` LaTeX from one builder: ``build(True)`` as printed, else corrected.

    Parameters
    ----------
    lhs : str
        LaTeX of the left-hand side.
    build : callable
        ``printed -> sympy expression``.

    Returns
    -------
    dict
        ``{"seed": typeset(lhs, build, True), "correct": typeset(lhs, build, False)}``.

    Examples
    --------
    >>> import sympy as sp
    >>> {k: v() for k, v in versions("y", lambda printed: sp.Symbol("x") + (1 if printed else 2)).items()}
    {'seed': '$y = x + 1$', 'correct': '$y = x + 2$'}
    """
    return {"seed": typeset(lhs, build, True), "correct": typeset(lhs, build, False)}


def auv():
    """The AUV model (:func:`nonholonomic.models.auv`, cached there), imported on first use.

    Returns
    -------
    DriftlessSystem

    Examples
    --------
    >>> auv().n
    6
    """
    from ...models import auv as model

    return model()


def auv_chained():
    """The AUV's chained-form transformation (:func:`nonholonomic.forms.auv_chained`, cached there).

    Returns
    -------
    AUVChainedTransform

    Examples
    --------
    >>> auv_chained().system is auv()
    True
    """
    from ...forms import auv_chained as transform

    return transform()


def euler_trig() -> tuple[sp.Expr, ...]:
    """``(sin phi, cos phi, sin theta, cos theta, sin psi, cos psi)`` in the AUV's Euler-angle symbols.

    Returns
    -------
    tuple of sympy.Expr

    Examples
    --------
    >>> euler_trig()[:2]
    (sin(phi), cos(phi))
    """
    phi, theta, psi = auv().states[3:]
    return sp.sin(phi), sp.cos(phi), sp.sin(theta), sp.cos(theta), sp.sin(psi), sp.cos(psi)
