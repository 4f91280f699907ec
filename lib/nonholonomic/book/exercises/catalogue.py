# ruff: noqa: E501  (a catalogue of statements, hints and feedback sentences)
"""The exercises of the chapter notebooks 01.00-05.01 (2-3 each), with checkers that compute the truth
from the library and say what is wrong and why."""

from __future__ import annotations

import numpy as np
import sympy as sp

from ._core import (
    Exercise,
    Feedback,
    as_expression,
    as_integer,
    as_number,
    as_vector,
    close,
    fail,
    ok,
)

EXERCISES: list[Exercise] = []


def _stub(exercise_id: str, preamble: str = "", kind: str = "your answer") -> str:
    lines = [f"# Exercise {exercise_id}: replace ... with {kind}"]
    if preamble:
        lines.append(preamble.strip("\n"))
    lines += ["answer = ...", f'nh.exercises.check("{exercise_id}", answer)']
    return "\n".join(lines)


def _solution(exercise_id: str, code: str) -> str:
    """The solution as a cell: inside a function, so that it leaves the notebook's variables alone."""
    import textwrap

    name = "solution_" + exercise_id.replace(".", "_").replace("-", "_")
    body = textwrap.indent(code.strip(), "    ")
    return (
        f"# Exercise {exercise_id}: a solution (in a function: it leaves the notebook's variables alone)\n"
        f"def {name}():\n{body}\n    return answer\n\n\n"
        f'answer = {name}()\nnh.exercises.check("{exercise_id}", answer)'
    )


def exercise(id, title, statement, hints, *, stub="", kind="your answer", solution, mistakes=()):
    """Register the decorated checker as an exercise (a decorator factory).

    Parameters
    ----------
    id : str
        ``"NN.MM-k"``: the notebook and the exercise's number in it.
    title : str
        A short title.
    statement : str
        The statement (markdown with LaTeX); surrounding whitespace is stripped.
    hints : sequence of str
        Hints, shown one by one in collapsed blocks.
    stub : str, optional
        Code the stub cell starts with (before ``answer = ...`` and the call of the checker).
    kind : str, default "your answer"
        What the reader replaces ``...`` with, as the stub's first comment says ("an integer").
    solution : str
        Code of a reference solution that sets ``answer``; it is wrapped in a function so that running it
        leaves the notebook's variables alone.
    mistakes : sequence of (answer, phrase), optional
        Typical wrong answers and a phrase their feedback must contain (the tests check it).

    Returns
    -------
    callable
        The decorator: it appends an :class:`Exercise` to :data:`EXERCISES` and returns the checker
        unchanged.

    Examples
    --------
    >>> @exercise("99.00-1", "two", "What is $1 + 1$?", ["Count."], kind="an integer",
    ...           solution="answer = 2", mistakes=[(3, "not 3")])
    ... def _two(answer):
    ...     return ok("2 it is.") if answer == 2 else fail(f"{answer}: not {answer}.")
    >>> registered = EXERCISES.pop()  # keep the book's catalogue as it was
    >>> registered.id, registered.stub.splitlines()[0]
    ('99.00-1', '# Exercise 99.00-1: replace ... with an integer')
    >>> bool(registered.check(2)), bool(registered.check(3))
    (True, False)
    """

    def register(checker):
        EXERCISES.append(
            Exercise(
                id,
                title,
                statement.strip(),
                tuple(hints),
                _stub(id, stub, kind),
                _solution(id, solution),
                checker,
                tuple(mistakes),
            )
        )
        return checker

    return register


def _relative(value: float, truth: float) -> str:
    return f"{value:.6g} instead of {truth:.6g}"


def _near(target: float, **tolerances):
    """A target of :func:`_verdict` matched with tolerances of its own (``rtol``, ``atol`` of :func:`close`)."""
    return lambda value: close(value, target, **tolerances)


def _tiny(limit: float):
    """A target of :func:`_verdict` met by every value of magnitude below ``limit`` (a zero answer)."""
    return lambda value: abs(value) < limit


def _verdict(value: float, right, *wrong, otherwise: str, rtol: float = 1e-6, atol: float = 1e-9) -> Feedback:
    """The feedback on a number: ``ok`` if it matches ``right``, else that of the first ``wrong`` it matches.

    ``right`` and each of ``wrong`` are ``(target, message)``: a target is a number (matched by :func:`close`
    with ``rtol`` and ``atol``) or a predicate of the value.  A value that matches none gets
    ``fail(otherwise)``.
    """

    def matches(target) -> bool:
        return bool(target(value)) if callable(target) else close(value, target, rtol=rtol, atol=atol)

    if matches(right[0]):
        return ok(right[1])
    for target, message in wrong:
        if matches(target):
            return fail(message)
    return fail(otherwise)


# ================================================================================ 01.00
@exercise(
    "01.00-1",
    "the car at rest is not controllable through its linearization",
    r"""Linearize the kinematic car (`nh.models.kinematic_car(wheelbase=1.0)`) at the equilibrium
$q_e = (0.5, -1, 0.3, 0.2)$ with zero input and give the **rank of its Kalman matrix**
$[B, AB, \dots, A^3B]$ (an integer).""",
    [
        "`car.linearize(q_e, np.zeros(2))` returns `(A, B)`.",
        "`nh.controllability.kalman_rank(A, B)`; at rest $A = 0$, so only the columns of $B = G(q_e)$ count.",
    ],
    stub="car = nh.models.kinematic_car(wheelbase=1.0)\nq_e = np.array([0.5, -1.0, 0.3, 0.2])",
    kind="an integer",
    solution="""car = nh.models.kinematic_car(wheelbase=1.0)
A, B = car.linearize(np.array([0.5, -1.0, 0.3, 0.2]), np.zeros(2))
answer = nh.controllability.kalman_rank(A, B)""",
    mistakes=((4, "rank 4 would make"), (3, "counts")),
)
def _car_kalman(answer) -> Feedback:
    from ...analysis.controllability import kalman_rank
    from ...models import kinematic_car

    car = kinematic_car(wheelbase=1.0)
    A, B = car.linearize(np.array([0.5, -1.0, 0.3, 0.2]), np.zeros(2))
    truth = kalman_rank(A, B)
    rank = as_integer(answer, "an integer")
    if rank == truth:
        return ok(
            f"rank {truth} = m < n = 4: at rest A = 0, the Kalman matrix is [G(q_e), 0, 0, 0], and no linear "
            "feedback can move the linearized car sideways or turn it."
        )
    if rank == car.n:
        return fail(
            "rank 4 would make the linearization controllable. At v = 0 every entry of d(G v)/dq is "
            "multiplied by v, so A = 0 and AB = A^2 B = ... = 0: only B = G(q_e) remains."
        )
    return fail(
        f"{rank} is not it: the rank counts the independent columns of [B, AB, A^2 B, A^3 B]; with A = 0 "
        f"they are those of B = G(q_e), {car.m} independent fields."
    )


@exercise(
    "01.00-2",
    "a point behind the wheel",
    r"""Take as output the point a distance $b > 0$ **behind** the unicycle,
$p = (x - b\cos\theta,\ y - b\sin\theta)$. Compute its decoupling matrix $D = \frac{\partial p}{\partial q}G(q)$
with the library's $G$ and give $\det D$ (a sympy expression in `b`).""",
    [
        "`uni = nh.models.unicycle(); x, y, theta = uni.states`, then `p.jacobian(uni.states) * uni.G`.",
        "Simplify the determinant with `sp.simplify`.",
    ],
    stub="uni = nh.models.unicycle()\nx, y, theta = uni.states\nb = sp.Symbol('b', positive=True)",
    kind="a sympy expression",
    solution="""uni = nh.models.unicycle()
x, y, theta = uni.states
b = sp.Symbol("b", positive=True)
p = sp.Matrix([x - b * sp.cos(theta), y - b * sp.sin(theta)])
answer = sp.simplify((p.jacobian(uni.states) * uni.G).det())""",
    mistakes=((sp.Symbol("b"), "sign"), (sp.Integer(0), "behind")),
)
def _behind(answer) -> Feedback:
    from ...models import unicycle

    uni = unicycle()
    x, y, theta = uni.states
    b = sp.Symbol("b", positive=True)
    p = sp.Matrix([x - b * sp.cos(theta), y - b * sp.sin(theta)])
    truth = sp.simplify((p.jacobian(uni.states) * uni.G).det())
    value = sp.simplify(as_expression(answer, (b, *uni.states), scalar=True))
    if sp.simplify(value - truth) == 0:
        return ok(
            "det D = -b: never zero for b > 0, so the point behind the wheel can be steered by static "
            "feedback too (with the heading left as internal dynamics, which now behaves differently)."
        )
    if sp.simplify(value + truth) == 0:
        return fail(
            "the magnitude is right but the sign is not: for the point behind, the turning rate moves p "
            "the other way, and det D = -b (for the point ahead it is +b)."
        )
    if value == 0:
        return fail(
            "det D vanishes only for b = 0 (the wheel itself); for a point behind the wheel it does not."
        )
    return fail(f"det D = {sp.sstr(value)} is not what the library's G gives; compute p's Jacobian times G.")


@exercise(
    "01.00-3",
    "Brockett's bound near a sideways heading",
    r"""Repeat the residual computation of §3.2 with $\theta_{\max} = 1.4$ rad: what is the smallest value of
$r(q, \delta)/\delta = \min_v |G(q)v - (0, \delta, 0)|/\delta$ over $|\theta| \le \theta_{\max}$ (a number)?""",
    [
        r"By hand $r/\delta = |\cos\theta|$; its minimum over $|\theta| \le \theta_{\max}$ is at the edge.",
        "Numerically: least squares with `np.linalg.pinv(uni.G_numeric(q))` on a grid of headings.",
    ],
    kind="a number",
    solution="""uni = nh.models.unicycle()
thetas = np.linspace(-1.4, 1.4, 2801)
q = np.column_stack([np.zeros_like(thetas), np.zeros_like(thetas), thetas])
G = uni.G_numeric(q)
w = np.array([0.0, 1.0, 0.0])
v = np.einsum("kij,j->ki", np.linalg.pinv(G), w)
answer = np.linalg.norm(np.einsum("kij,kj->ki", G, v) - w, axis=1).min()""",
    mistakes=((np.cos(1.0), "theta_max = 1"), (0.0, "never reaches 0")),
)
def _brockett(answer) -> Feedback:
    value = as_number(answer, "a number")
    truth = np.cos(1.4)
    return _verdict(
        value,
        (
            truth,
            f"min r/delta = cos(1.4) = {truth:.4f}: still positive, so near q_e = 0 no available velocity "
            "points sideways; the bound only vanishes at theta = +-pi/2, far from the equilibrium.",
        ),
        (np.cos(1.0), "that is cos(1), the bound for theta_max = 1; the exercise asks for theta_max = 1.4."),
        (
            _tiny(1e-6),
            "r/delta = |cos theta| never reaches 0 for |theta| <= 1.4 < pi/2: the sideways velocity is only "
            "available at theta = +-pi/2.",
        ),
        otherwise=f"{_relative(value, truth)}; r/delta = |cos theta|, minimized over |theta| <= 1.4.",
        rtol=1e-3,
    )


# ================================================================================ 02.01
@exercise(
    "02.01-1",
    "the car's stopping time",
    r"""Drive the car from $q = 0$ with $v = 1$ m/s and a **constant** steering rate $\omega = 0.8$ rad/s. At what
time (s) does `nh.simulation.simulate` stop it? Predict it without simulating, then check.""",
    [
        "$\\phi(t) = 0.8\\,t$; the run stops where $|\\cos\\phi|$ reaches the event margin "
        "`nh.simulation.DEFAULT_EVENT_MARGIN` ($10^{-3}$), not at $\\phi = \\pi/2$ exactly."
    ],
    kind="a time in seconds",
    solution="answer = np.arccos(nh.simulation.DEFAULT_EVENT_MARGIN) / 0.8",
    mistakes=((np.pi / 2 / 0.8, "event margin"), (np.pi / 2, "steering rate")),
)
def _car_stop(answer) -> Feedback:
    from ...sim.simulation import DEFAULT_EVENT_MARGIN

    value = as_number(answer, "a time in seconds")
    truth = np.arccos(DEFAULT_EVENT_MARGIN) / 0.8
    return _verdict(
        value,
        (
            truth,
            f"t = arccos(1e-3)/0.8 = {truth:.5f} s: the simulation stops at the event |cos(phi)| = 1e-3, "
            "just before the front wheel is perpendicular to the body.",
        ),
        (
            np.pi / 2 / 0.8,
            f"pi/2/0.8 = {np.pi / 1.6:.5f} s is when phi would reach pi/2; the run stops earlier, at the event "
            "margin |cos(phi)| = 1e-3 (arccos(1e-3) = pi/2 - asin(1e-3)).",
        ),
        (
            _near(np.pi / 2, rtol=1e-4),
            "pi/2 is the angle, not the time: divide by the steering rate 0.8 rad/s (and mind the margin).",
        ),
        otherwise=f"{_relative(value, truth)} s; phi(t) = 0.8 t and the run stops where |cos(phi)| = 1e-3.",
        rtol=1e-5,
    )


@exercise(
    "02.01-2",
    "the loop in the other order",
    r"""Run the loop *turn, drive, turn back, drive back* (each leg for $\varepsilon = 0.1$ s at unit input) on the
unicycle from $q_0 = (0, 0, 0.3)$. Give its **sideways** displacement, i.e. the component of the net
$(x, y)$ displacement along the left normal $(-\sin\theta_0, \cos\theta_0)$ (a number, in m).""",
    [
        "`nh.simulation.bracket_motion(uni, i, j, eps, q0)` runs $g_i, g_j, -g_i, -g_j$ (0-based indices).",
        "Compare with $\\varepsilon^2[g_2, g_1] = -\\varepsilon^2[g_1, g_2]$.",
    ],
    stub="unicycle = nh.models.unicycle()\nq_loop = np.array([0.0, 0.0, 0.3])  # q0 of the exercise",
    kind="a number in metres",
    solution="""uni = nh.models.unicycle()
q0 = np.array([0.0, 0.0, 0.3])
d = nh.simulation.bracket_motion(uni, 1, 0, 0.1, q0)
answer = d[:2] @ np.array([-np.sin(0.3), np.cos(0.3)])""",
    mistakes=((-0.1 * np.sin(0.1), "sign"), (0.01, "exactly")),
)
def _loop_order(answer) -> Feedback:
    from ...models import unicycle
    from ...sim.simulation import bracket_motion

    q0 = np.array([0.0, 0.0, 0.3])
    d = bracket_motion(unicycle(), 1, 0, 0.1, q0)
    truth = float(d[:2] @ np.array([-np.sin(0.3), np.cos(0.3)]))
    value = as_number(answer, "a number in metres")
    return _verdict(
        value,
        (
            truth,
            f"sideways {truth:+.6f} m = +eps sin(eps): the opposite of the drive-first loop, as "
            "[g2, g1] = -[g1, g2] predicts.",
        ),
        (
            -truth,
            "the sign is that of the drive-first loop; turning first reverses it: [g2, g1] = -[g1, g2].",
        ),
        (
            _near(0.01, rtol=1e-3),
            "eps^2 = 0.01 is the leading term only; the sideways displacement is exactly eps sin(eps) for "
            "this loop (simulate it).",
        ),
        otherwise=f"{_relative(value, truth)} m; project the net (x, y) displacement on (-sin 0.3, cos 0.3).",
        atol=1e-12,
    )


@exercise(
    "02.01-3",
    "a holonomic constraint has a potential",
    r"""The disk on a rail obeys $C(q)\dot q = 0$ with $C = (0, 1, -r)$ in $q = (x, y, \theta)$. Give a function
$h(x, y, \theta)$ (sympy expression, may contain `r`) whose differential is a multiple of $C$, so that
$h(q(t))$ is constant along every motion.""",
    ["Integrate $\\dot y - r\\dot\\theta = 0$ once.", "Any $f(h)$ with $f' \\ne 0$ works too."],
    kind="a sympy expression in x, y, theta, r",
    stub="x, y, theta = nh.models.unicycle().states\nr = sp.Symbol('r', positive=True)",
    solution="""x, y, theta = nh.models.unicycle().states
r = sp.Symbol("r", positive=True)
answer = y - r * theta""",
    mistakes=(("x - r*theta", "not a multiple"), ("5", "constant")),
)
def _holonomic(answer) -> Feedback:
    from ...models import unicycle

    x, y, theta = unicycle().states
    r = sp.Symbol("r", positive=True)
    h = as_expression(answer, (x, y, theta, r), "a sympy expression in x, y, theta, r", scalar=True)
    grad = sp.Matrix([[sp.diff(h, s) for s in (x, y, theta)]])
    if all(sp.simplify(g) == 0 for g in grad):
        return fail(
            "a constant h is conserved by every system; it says nothing about the rail. Give a non-constant h."
        )
    C = sp.Matrix([[0, 1, -r]])
    minor = sp.Matrix.vstack(grad, C)
    if all(sp.simplify(minor[:, [i, j]].det()) == 0 for i, j in ((0, 1), (0, 2), (1, 2))):
        return ok(
            f"dh = {sp.sstr(grad)} is a multiple of C: h stays constant, the motion lives on the level set "
            "h(q) = h(q0) of dimension 2, and the constraint is holonomic (is_involutive says so too)."
        )
    return fail(
        f"dh = {sp.sstr(grad)} is not a multiple of C = (0, 1, -r): along an admissible motion dh q' does not "
        "vanish, so h changes."
    )


# ================================================================================ 02.02
@exercise(
    "02.02-1",
    "the car's first bracket",
    r"""Compute the first Lie bracket $[g_1, g_2]$ of the kinematic car with the seed's convention (2.10),
$[f, g] = \frac{\partial g}{\partial q}f - \frac{\partial f}{\partial q}g$ (a 4 x 1 sympy Matrix in the car's
states and the wheelbase `l`).""",
    [
        "`car = nh.models.kinematic_car(); g1, g2 = car.fields`.",
        "`nh.lie.bracket(g1, g2, car.states)`, or by hand with `.jacobian(car.states)`.",
    ],
    stub="car = nh.models.kinematic_car()\ng1, g2 = car.fields",
    kind="a 4 x 1 sympy Matrix",
    solution="""car = nh.models.kinematic_car()
g1, g2 = car.fields
answer = g2.jacobian(car.states) * g1 - g1.jacobian(car.states) * g2""",
    mistakes=(("[0, 0, 1/(l*cos(phi)**2), 0]", "opposite sign"), ("[0, 0, 1, 0]", "steering")),
)
def _car_bracket(answer) -> Feedback:
    from ...core.lie import bracket
    from ...models import kinematic_car

    car = kinematic_car()
    g1, g2 = car.fields
    l = next(iter(car.parameters))
    truth = bracket(g1, g2, car.states)
    value = as_expression(answer, (*car.states, l), "a 4 x 1 sympy Matrix")
    value = sp.Matrix(value)
    if value.shape not in ((4, 1), (1, 4)):
        return fail(f"the bracket of two fields on 4 states is a 4 x 1 column; got shape {value.shape}.")
    value = value.reshape(4, 1)
    if all(sp.simplify(e) == 0 for e in value - truth):
        return ok(
            "[g1, g2] = -1/(l cos^2 phi) d/dtheta: driving and steering in a loop turns the car; the "
            "sideways direction needs one more bracket."
        )
    if all(sp.simplify(e) == 0 for e in value + truth):
        return fail("that is [g2, g1], the opposite sign: with (2.10) the first term is (dg2/dq) g1.")
    return fail(
        f"{sp.sstr(value.T)} is not [g1, g2]: compute (dg2/dq) g1 - (dg1/dq) g2 with the car's fields "
        "(the second field is the steering rate)."
    )


@exercise(
    "02.02-2",
    "growth vector of a longer chain",
    r"""Build the one-chain chained form with five states, $\dot x_1 = u_1$, $\dot x_2 = u_2$,
$\dot x_3 = x_2u_1$, $\dot x_4 = x_3u_1$, $\dot x_5 = x_4u_1$ (`nh.forms.chained_form((4,))`), and give its growth
vector (a tuple of integers).""",
    [
        "`nh.controllability.accessibility(system).growth_vector`.",
        "Each bracket $\\mathrm{ad}_{g_1}^k g_2$ reaches one level further down the chain.",
    ],
    kind="a tuple of integers",
    solution="""chain5 = nh.forms.chained_form((4,))
answer = nh.controllability.accessibility(chain5).growth_vector""",
    mistakes=(((2, 3, 4), "one level short"), ((2, 5), "one bracket at a time")),
)
def _growth(answer) -> Feedback:
    if answer is Ellipsis or answer is None:
        as_number(answer, "a tuple of integers")
    try:
        value = tuple(int(v) for v in answer)
    except (TypeError, ValueError):
        return fail("give the growth vector as a tuple of integers, for example (2, 3).")
    truth = (2, 3, 4, 5)
    if value == truth:
        return ok(
            "(2, 3, 4, 5): each level of the filtration adds exactly one direction, ad_g1^k g2, down to x5; "
            "degree of nonholonomy 4, and the chained form is nilpotent."
        )
    if value == truth[:-1]:
        return fail(
            "one level short: with five states the filtration must reach dimension 5 (the LARC holds)."
        )
    if len(value) < len(truth) and value[-1] == 5:
        return fail(
            "the dimensions grow one bracket at a time here: list dim Delta_1, dim Delta_2, ... until 5."
        )
    return fail(f"{value} is not it: list the dimensions of Delta_1, Delta_2, ... (2 fields first).")


@exercise(
    "02.02-3",
    "the eps^2 law, measured",
    r"""For the unicycle at $q_0 = (0, 0, \pi/6)$, run the loop $g_1, g_2, -g_1, -g_2$ with $\varepsilon = 0.01$ s
and give the net displacement divided by $\varepsilon^2$ (a 3-vector). Which bracket is it close to?""",
    [
        "`nh.simulation.bracket_motion(uni, 0, 1, 0.01, q0) / 0.01**2`.",
        "Evaluate $[g_1, g_2](q_0) = (\\sin\\theta_0, -\\cos\\theta_0, 0)$ and compare.",
    ],
    kind="a 3-vector",
    solution="""uni = nh.models.unicycle()
q0 = np.array([0.0, 0.0, np.pi / 6])
answer = nh.simulation.bracket_motion(uni, 0, 1, 0.01, q0) / 0.01**2""",
    mistakes=(
        (np.array([-0.5, np.sqrt(3) / 2, 0.0]), "opposite"),
        (np.array([5e-5, -8.66e-5, 0.0]), "divide"),
    ),
)
def _eps_law(answer) -> Feedback:
    value = as_vector(answer, 3, "a 3-vector")
    theta = np.pi / 6
    bracket_value = np.array([np.sin(theta), -np.cos(theta), 0.0])
    if np.linalg.norm(value - bracket_value) < 0.02:
        return ok(
            f"{np.round(value, 4)} is within O(eps) = 0.01 of [g1, g2](q0) = {np.round(bracket_value, 4)}: "
            "the loop moves the wheel sideways by eps^2 [g1, g2]."
        )
    if np.linalg.norm(value + bracket_value) < 0.02:
        return fail(
            "opposite direction: the loop g1, g2, -g1, -g2 nets +eps^2 [g1, g2], the sideways direction "
            "(sin theta0, -cos theta0, 0) with the seed's convention."
        )
    if np.linalg.norm(value) < 0.01:
        return fail("this looks like the displacement itself; divide it by eps^2 = 1e-4.")
    return fail(
        f"{np.round(value, 5)} is not close to [g1, g2](q0) = {np.round(bracket_value, 4)}; divide the net "
        "displacement by eps^2."
    )


# ================================================================================ 02.03
@exercise(
    "02.03-1",
    "gains for a slow reference",
    r"""Along the straight line $q_d = (v_r t, 0, 0)$ with $v_r = 0.2$ m/s, the unicycle's linearization is
time-invariant. Give a gain matrix $K$ (2 x 3) that places the eigenvalues of $A - BK$ at $-1, -1.5, -2$.""",
    [
        "`A, B = uni.linearize([0, 0, 0], [0.2, 0])`, then `place(A, B, [-1, -1.5, -2])` after `from control import place`.",
        "Any $K$ with these eigenvalues is accepted (with two inputs $K$ is not unique).",
    ],
    stub="uni = nh.models.unicycle()",
    kind="a 2 x 3 array",
    solution="""from control import place

uni = nh.models.unicycle()
A, B = uni.linearize(np.zeros(3), np.array([0.2, 0.0]))
answer = place(A, B, [-1.0, -1.5, -2.0])""",
    mistakes=((np.zeros((2, 3)), "eigenvalues"), (-np.array([[1.0, 0, 0], [0, 5.0, 2.0]]), "unstable")),
)
def _slow_gains(answer) -> Feedback:
    from ...models import unicycle

    K = as_vector(answer, (2, 3), "a 2 x 3 array")
    A, B = unicycle().linearize(np.zeros(3), np.array([0.2, 0.0]))
    eig = np.sort(np.linalg.eigvals(A - B @ K))
    target = np.array([-2.0, -1.5, -1.0])
    if np.all(np.abs(eig.imag) < 1e-6) and close(np.sort(eig.real), target, rtol=1e-5, atol=1e-6):
        return ok(
            f"eig(A - BK) = {np.round(eig.real, 6)}; |K| = {np.linalg.norm(K):.3g}, larger than at v_r = 1: "
            "the lateral gain grows like 1/v_r, the price of a slow reference."
        )
    if np.any(eig.real >= 0):
        return fail(
            f"A - BK has eigenvalues {np.round(eig, 4)}, not all in the left half-plane: the closed loop would be "
            "unstable (mind the sign convention v = v_d - K (q - q_d))."
        )
    return fail(f"A - BK has eigenvalues {np.round(eig, 4)}, not -1, -1.5, -2.")


@exercise(
    "02.03-2",
    "the Gramian of a straight line",
    r"""For the unicycle along the straight line ($A$ constant and nilpotent) give $\det W(0, T)$ of the
controllability Gramian as a sympy expression in `v` and `T`.""",
    [
        "$\\Phi(0, s) = e^{-As}$; integrate $\\Phi B B^T \\Phi^T$ from 0 to T with `sp.integrate`.",
        "The result vanishes only at $v = 0$.",
    ],
    stub="v, T = sp.symbols('v T', positive=True)",
    kind="a sympy expression in v and T",
    solution="""uni = nh.models.unicycle()
v, T, s = sp.symbols("v T s", positive=True)
A_sym, B_sym = uni.linearization_matrices()
theta = uni.states[2]
A = A_sym.subs({theta: 0, uni.input_symbols[0]: v, uni.input_symbols[1]: 0})
B = B_sym.subs(theta, 0)
Phi = (-A * s).exp()
answer = sp.factor(sp.integrate(Phi * B * B.T * Phi.T, (s, 0, T)).det())""",
    mistakes=(("v**2*T**3/12", "power of T"), ("T**5/12", "speed")),
)
def _gramian(answer) -> Feedback:
    v, T = sp.symbols("v T", positive=True)
    value = as_expression(answer, (v, T), "a sympy expression in v and T", scalar=True)
    truth = v**2 * T**5 / 12
    if sp.simplify(value - truth) == 0:
        return ok(
            "det W = v^2 T^5 / 12: nonzero for every v != 0 and T > 0, and it vanishes quadratically as the "
            "reference slows down."
        )
    ratio = sp.simplify(value / truth)
    if ratio.free_symbols == {T}:
        return fail(
            f"the dependence on the horizon is off (ratio to the truth: {sp.sstr(ratio)}); check the power of T."
        )
    if ratio.free_symbols == {v}:
        return fail(
            f"the dependence on the speed is off (ratio to the truth: {sp.sstr(ratio)}); the lateral direction "
            "is reached through the heading with a lever arm v."
        )
    return fail(f"{sp.sstr(value)} is not det W(0, T); integrate Phi B B^T Phi^T with Phi = exp(-A s).")


# ================================================================================ 03.01
@exercise(
    "03.01-1",
    "when does the pitch-up stop?",
    r"""From a level start, the AUV pitches up at the constant rate $\omega_y = 0.3$ rad/s (with $v = 1$ m/s).
At what time (s) does the simulation stop at gimbal lock?""",
    [
        "$\\theta(t) = 0.3\\,t$ while $\\phi = 0$.",
        "The event fires at $|\\cos\\theta| = 10^{-3}$: $\\theta = \\pi/2 - \\arcsin 10^{-3}$.",
    ],
    kind="a time in seconds",
    solution="answer = (np.pi / 2 - np.arcsin(nh.simulation.DEFAULT_EVENT_MARGIN)) / 0.3",
    mistakes=((np.pi / 2 / 0.3, "margin"), ((np.pi / 2 - 1e-3) / 0.5, "0.3 t")),
)
def _pitch_stop(answer) -> Feedback:
    from ...sim.simulation import DEFAULT_EVENT_MARGIN

    value = as_number(answer, "a time in seconds")
    truth = (np.pi / 2 - np.arcsin(DEFAULT_EVENT_MARGIN)) / 0.3
    return _verdict(
        value,
        (
            truth,
            f"t = {truth:.5f} s: the run stops where |cos theta| = 1e-3, a chart singularity (the vehicle "
            "itself could go on pitching).",
        ),
        (
            np.pi / 2 / 0.3,
            "that is when theta would reach pi/2; the simulation stops earlier, at the event margin "
            "|cos theta| = 1e-3.",
        ),
        otherwise=f"{_relative(value, truth)} s; theta = 0.3 t and the run stops at theta = pi/2 - asin(1e-3).",
        rtol=1e-5,
    )


@exercise(
    "03.01-2",
    "the entry the seed leaves out",
    r"""Give $r_{13}$, the $x$ component of the body $z$ axis $a$ (the entry missing from seed eq. (3.2)), as a sympy
expression in `phi`, `theta`, `psi`.""",
    ["Multiply out $R_z(\\psi)R_y(\\theta)R_x(\\phi)$, or read `nh.models.rotation_matrix()`."],
    stub="phi, theta, psi = nh.models.auv().states[3:]",
    kind="a sympy expression",
    solution="""phi, theta, psi = nh.models.auv().states[3:]
answer = nh.models.rotation_matrix()[0, 2]""",
    mistakes=(
        ("sin(psi)*sin(theta)*cos(phi) - sin(psi)*sin(phi)", "second constraint"),
        ("cos(psi)*sin(theta)*cos(phi) - sin(psi)*sin(phi)", "sign"),
    ),
)
def _r13(answer) -> Feedback:
    from ...models import auv, rotation_matrix

    phi, theta, psi = auv().states[3:]
    truth = rotation_matrix()[0, 2]
    value = as_expression(answer, (phi, theta, psi), "a sympy expression", scalar=True)
    if sp.simplify(sp.expand_trig(value - truth)) == 0:
        return ok(
            "r13 = cos(psi) sin(theta) cos(phi) + sin(psi) sin(phi): with it, a^T p' = 0 holds along the model."
        )
    seed_row = sp.sin(psi) * sp.sin(theta) * sp.cos(phi) - sp.sin(psi) * sp.sin(phi)
    if sp.simplify(value - seed_row) == 0:
        return fail(
            "that is the coefficient the seed prints in its expanded second constraint, and it is wrong "
            "(erratum 3.9-a-row): the first factor is cos(psi), and the second term has a plus sign."
        )
    if sp.simplify(value - (truth - 2 * sp.sin(psi) * sp.sin(phi))) == 0:
        return fail("one sign is wrong: the term sin(psi) sin(phi) enters with a plus sign.")
    return fail(f"{sp.sstr(value)} is not r13 = (Rz Ry Rx)[0, 2].")


@exercise(
    "03.01-3",
    "why a rolled vehicle pitches when it yaws",
    r"""At $\phi = \pi/2$, $\theta = 0$, apply only the body yaw rate $\omega_z$. Give $\dot\theta/\omega_z$ from the
model (a number).""",
    [
        "The column of $J_2$ for $\\omega_z$ is $(\\cos\\phi\\tan\\theta, -\\sin\\phi, \\cos\\phi/\\cos\\theta)$.",
        "`nh.models.auv().rhs(q, [0, 0, 0, 1])` gives the rates for $\\omega_z = 1$.",
    ],
    kind="a number",
    solution="""auv = nh.models.auv()
answer = auv.rhs(np.array([0, 0, 0, np.pi / 2, 0, 0]), np.array([0.0, 0.0, 0.0, 1.0]))[4]""",
    mistakes=((1.0, "sign"), (0.0, "rolled")),
)
def _rolled_yaw(answer) -> Feedback:
    from ...models import auv

    truth = float(auv().rhs(np.array([0, 0, 0, np.pi / 2, 0, 0]), np.array([0.0, 0.0, 0.0, 1.0]))[4])
    value = as_number(answer, "a number")
    return _verdict(
        value,
        (
            truth,
            "theta' = -omega_z: rolled by 90 degrees, the body z axis lies horizontal, and turning about it "
            "moves the nose up or down; the Euler angles call that pitch.",
        ),
        (-truth, "the magnitude is right, the sign is not: theta' = -sin(phi) omega_z."),
        (
            _tiny(1e-9),
            "at phi = 0 a yaw rate would not change theta; the vehicle is rolled by pi/2 here, so it does.",
        ),
        otherwise=f"{_relative(value, truth)}; read the theta row of J2 at phi = pi/2, theta = 0.",
    )


# ================================================================================ 03.02
@exercise(
    "03.02-1",
    "surge and roll commute",
    r"""Compute the bracket $[g_1, g_2]$ of the AUV (surge and roll rate) as a 6 x 1 sympy Matrix. What does the result
say about a loop of surging and rolling?""",
    ["`auv = nh.models.auv(); nh.lie.bracket(auv.fields[0], auv.fields[1], auv.states)`."],
    kind="a 6 x 1 sympy Matrix",
    solution="""auv = nh.models.auv()
answer = nh.lie.bracket(auv.fields[0], auv.fields[1], auv.states)""",
    mistakes=(("[0, 0, 0, 1, 0, 0]", "not zero"),),
)
def _surge_roll(answer) -> Feedback:
    from ...models import auv

    vehicle = auv()
    value = sp.Matrix(as_expression(answer, vehicle.states, "a 6 x 1 sympy Matrix"))
    if value.shape not in ((6, 1), (1, 6)):
        return fail(f"a bracket on the six states is a 6 x 1 column; got shape {value.shape}.")
    if all(sp.simplify(e) == 0 for e in value):
        return ok(
            "[g1, g2] = 0: rolling does not change the surge direction n, so a surge-roll loop nets nothing; "
            "the brackets that matter are [g1, g3] (heave, a) and [g1, g4] (minus sway, -s)."
        )
    return fail(
        f"{sp.sstr(value.reshape(1, value.rows * value.cols))} is not zero: g1 = (n, 0) does not depend on "
        "phi, and g2 = d/dphi is constant, so both terms of the bracket vanish."
    )


@exercise(
    "03.02-2",
    "a reference that stops surging",
    r"""Freeze the AUV's linearization at $q_d = (0, 0, 1, 0.2, 0.3, -0.4)$ with the reference input
$v_d = (0, 0.5, 0.2, 0.3)$ (no surge) and give the rank of its Kalman matrix (an integer).""",
    [
        "`A, B = auv.linearize(q_d, v_d)`, then `nh.controllability.kalman_rank(A, B)`.",
        "The frozen rank is 6 iff $v_{d1} \\ne 0$.",
    ],
    kind="an integer",
    solution="""auv = nh.models.auv()
A, B = auv.linearize(np.array([0, 0, 1, 0.2, 0.3, -0.4]), np.array([0.0, 0.5, 0.2, 0.3]))
answer = nh.controllability.kalman_rank(A, B)""",
    mistakes=((6, "v_d1"), (5, "position rows")),
)
def _frozen_rank(answer) -> Feedback:
    from ...analysis.controllability import kalman_rank
    from ...models import auv

    A, B = auv().linearize(np.array([0, 0, 1, 0.2, 0.3, -0.4]), np.array([0.0, 0.5, 0.2, 0.3]))
    truth = kalman_rank(A, B)
    value = as_integer(answer, "an integer")
    if value == truth:
        return ok(
            "rank 4: without surge the block A1 (attitude error -> position) vanishes, and no column beyond B "
            "reaches the position rows. (Over a window the Gramian can still be nonsingular: notebook §3.2.)"
        )
    if value == 6:
        return fail(
            "rank 6 needs v_d1 != 0 (the frozen minor is v_d1^2 / cos(theta_d)); here the reference does not "
            "surge."
        )
    return fail(
        f"rank {value} is not it: with v_d1 = 0 the first three columns of A vanish and A1 = 0, so the position "
        "rows of [B, AB, ...] are those of B alone."
    )


@exercise(
    "03.02-3",
    "the determinant of C_c",
    r"""Give $\det C_c$, the determinant of $[g_1, g_2, g_3, g_4, [g_1, g_3], [g_1, g_4]]$ for the AUV, as a sympy
expression. Where does the rank condition fail?""",
    [
        "`acc = nh.controllability.accessibility(auv); acc.singular_set.determinant`.",
        "Or: the columns $(n, J_2, a, -s)$ give $\\det[n, a, -s]\\cdot\\det J_2$.",
    ],
    kind="a sympy expression",
    solution="""auv = nh.models.auv()
answer = nh.controllability.accessibility(auv).singular_set.determinant""",
    mistakes=(("cos(theta)", "inverse"), ("1", "J2")),
)
def _detCc(answer) -> Feedback:
    from ...models import auv

    theta = auv().states[4]
    value = as_expression(answer, auv().states, "a sympy expression", scalar=True)
    truth = 1 / sp.cos(theta)
    if sp.simplify(value - truth) == 0:
        return ok(
            "det C_c = 1/cos(theta): never zero, so the rank never drops; C_c is undefined at cos(theta) = 0, "
            "the gimbal lock of the chart (both theta = +-pi/2)."
        )
    if sp.simplify(value - 1 / truth) == 0:
        return fail("that is det W, the inverse: det J2 = 1/cos(theta) (J2 = W^{-1}), and det[n, a, -s] = 1.")
    if sp.simplify(value - 1) == 0:
        return fail("det[n, a, -s] = 1 is right, but J2 contributes det J2 = 1/cos(theta).")
    return fail(f"{sp.sstr(value)} is not det C_c.")


# ================================================================================ 03.03
@exercise(
    "03.03-1",
    "the Gibbs parameter of a pure roll",
    r"""Hold $\theta = \psi = 0$. Give the chained coordinate $x_6$ of the AUV as a function of the roll $\phi$ (a sympy
expression in `phi`).""",
    [
        "`T = nh.forms.auv_chained(); T.map[5]` is $x_6(q)$; substitute $\\theta = \\psi = 0$.",
        "Simplify with `sp.simplify`; the half-angle tangent appears.",
    ],
    stub="phi, theta, psi = nh.models.auv().states[3:]",
    kind="a sympy expression in phi",
    solution="""T = nh.forms.auv_chained()
phi, theta, psi = T.states[3:]
answer = sp.simplify(T.map[5].subs({theta: 0, psi: 0}))""",
    mistakes=(("phi/2", "tangent"), ("tan(phi)", "half")),
)
def _gibbs(answer) -> Feedback:
    from ...models import auv

    phi = auv().states[3]
    value = as_expression(answer, (phi,), "a sympy expression in phi", scalar=True)
    samples = np.linspace(-2.5, 2.5, 11)
    f = sp.lambdify(phi, value, "numpy")
    got = np.array([float(f(a)) for a in samples])
    truth = np.tan(samples / 2)
    if close(got, truth, rtol=1e-9, atol=1e-12):
        return ok(
            "x6 = tan(phi/2) = sin(phi)/(1 + cos(phi)): the first Gibbs parameter of a rotation by phi about x; "
            "it blows up at phi = pi, where 1 + trace R = 0."
        )
    if close(got, samples / 2, rtol=1e-9):
        return fail("phi/2 is only the small-angle approximation of x6; x6 is a tangent.")
    if close(got, np.tan(samples), rtol=1e-9):
        return fail("tan(phi) is off by a factor 2 inside: x6 is the half-angle tangent.")
    return fail("this is not x6(phi) at theta = psi = 0: substitute into (r32 - r23)/(1 + trace R).")


@exercise(
    "03.03-2",
    "the power coordinates of order 3",
    r"""The power coordinate of a chain at depth $k$ is $z^k = \sum_{n=0}^{k} c_n\,x_1^{k-n}x_j^n$. Give the
coefficients $(c_0, c_1, c_2, c_3)$ for $k = 3$ (numbers or sympy rationals), derived from (4.35) or by solving
$\dot z^3 = x_1^3 u_j / 3!$ along the chained form.""",
    ["Seed (4.35): $c_n = (-1)^n/(k-n)!$ for $n < k$.", "`nh.forms.power_coefficients(3)` checks you."],
    kind="a tuple of four numbers",
    solution="answer = tuple(sp.Integer(-1) ** n / sp.factorial(3 - n) for n in range(4))",
    mistakes=(((1, 1, 1, 1), "c_0"), ((sp.Rational(1, 6), sp.Rational(1, 2), 1, 1), "alternate")),
)
def _power_coefficients(answer) -> Feedback:
    from ...forms import power_coefficients

    value = as_vector(
        [complex(sp.N(v)).real if isinstance(v, sp.Basic) else v for v in answer]
        if isinstance(answer, (tuple, list))
        else answer,
        4,
        "a tuple of four numbers",
    )
    truth = np.array([float(c) for c in power_coefficients(3)])
    if close(value, truth, rtol=1e-12):
        return ok(
            "(1/6, -1/2, 1, -1): the alternating convolution with 1/(k-n)!; the inverse map has the same shape."
        )
    wrong = [n for n in range(4) if not np.isclose(value[n], truth[n])]
    if np.allclose(np.abs(value), np.abs(truth)):
        return fail(f"the magnitudes are right; the signs alternate, (-1)^n (wrong at n = {wrong}).")
    return fail(f"c_n for n = {wrong} are off: c_0 = 1/3! = 1/6 multiplies x1^3, and c_n = (-1)^n/(3-n)!.")


@exercise(
    "03.03-3",
    "chained coordinates of a state",
    r"""Give the chained coordinates $x = \Phi(q)$ of $q = (1, 2, 3, 0.3, -0.2, 0.4)$ (a 6-vector).""",
    [
        "`nh.forms.auv_chained().to_chained(q)`; or by hand: $x = (x, \\tan\\psi, y, -\\tan\\theta\\sec\\psi, z, x_6)$."
    ],
    kind="a 6-vector",
    solution="answer = nh.forms.auv_chained().to_chained(np.array([1.0, 2.0, 3.0, 0.3, -0.2, 0.4]))",
    mistakes=((np.array([1.0, 2.0, 3.0, 0.3, -0.2, 0.4]), "x2 = tan"),),
)
def _to_chained(answer) -> Feedback:
    from ...forms import auv_chained

    q = np.array([1.0, 2.0, 3.0, 0.3, -0.2, 0.4])
    truth = auv_chained().to_chained(q)
    value = as_vector(answer, 6, "a 6-vector")
    if close(value, truth, rtol=1e-8, atol=1e-10):
        return ok(
            f"x = {np.round(truth, 4)}: position in x1, x3, x5; slopes of the nose in x2, x4; the Gibbs "
            "parameter in x6."
        )
    wrong = [f"x{k + 1}" for k in range(6) if not np.isclose(value[k], truth[k], rtol=1e-8, atol=1e-10)]
    names = {
        "x1": "x",
        "x2": "tan(psi)",
        "x3": "y",
        "x4": "-tan(theta) sec(psi)",
        "x5": "z",
        "x6": "(r32 - r23)/(1 + trace R)",
    }
    return fail(
        "wrong entries: " + ", ".join(f"{w} = {names[w]}" for w in wrong) + " (the order is "
        "x1 | x2, x3 | x4, x5 | x6, with x2 = tan psi before x3 = y)."
    )


# ================================================================================ 04.01
@exercise(
    "04.01-1",
    "where a reference stops being admissible",
    r"""The reference $x_{d1} = t^3 - 3t$ (the other flat outputs as in the sinusoid) is refused by `check_horizon` for
long horizons. Give the first instant $t > 0$ (s) at which the chained form cannot represent it.""",
    [
        "The generator must keep moving: $\\dot x_{d1} \\ne 0$.",
        "Solve $3t^2 - 3 = 0$; `FlatReference(...).check_horizon(2.0)` names the instant.",
    ],
    kind="a time in seconds",
    solution="""t = nh.trajectories.TIME
answer = min(s for s in sp.solve(sp.diff(t**3 - 3 * t, t), t) if s > 0)""",
    mistakes=((np.sqrt(3), "x_d1 itself"), (0.0, "t > 0")),
)
def _horizon(answer) -> Feedback:
    value = as_number(answer, "a time in seconds")
    return _verdict(
        value,
        (
            1.0,
            "t = 1 s: there x_d1' = 3t^2 - 3 = 0, the slopes x_d2 = x_d3'/x_d1' blow up (the vehicle would "
            "point perpendicular to x, cos psi = 0), and check_horizon refuses any horizon beyond it.",
        ),
        (np.sqrt(3), "sqrt(3) is where x_d1 itself is zero; the trouble is where its *rate* x_d1' vanishes."),
        (
            _tiny(1e-9),
            "at t = 0 the rate is -3: the reference moves (backwards); look for t > 0 where x_d1' = 0.",
        ),
        otherwise=f"{value:g} s is not where x_d1' = 3t^2 - 3 vanishes.",
    )


@exercise(
    "04.01-2",
    "pitch of a descending sinusoid",
    r"""Give the sinusoid ($a = 1$, $\omega = \pi$) a depth ramp, $x_{d5} = 1 + 0.2t$. What is the reference pitch
$\theta_d(0)$ (rad)?""",
    [
        "Build it with `nh.trajectories.FlatReference(t, sp.sin(sp.pi * t), 1 + t / 5, sp.Integer(0))` and read "
        "`original_states(0.0)`.",
        "By hand: $x_{d4} = \\dot x_{d5}/\\dot x_{d1} = 0.2$ and $\\theta_d = -\\arctan(x_{d4}\\cos\\psi_d)$ with "
        "$\\psi_d = \\arctan(a\\omega)$.",
    ],
    stub="t = nh.trajectories.TIME",
    kind="an angle in radians",
    solution="""t = nh.trajectories.TIME
ramp = nh.trajectories.FlatReference(t, sp.sin(sp.pi * t), 1 + t / 5, sp.Integer(0))
answer = ramp.original_states(0.0)[0, 4]""",
    mistakes=((np.arctan(0.2 * np.cos(np.arctan(np.pi))), "sign"), (-np.arctan(0.2), "cos")),
)
def _ramp_pitch(answer) -> Feedback:
    value = as_number(answer, "an angle in radians")
    truth = -np.arctan(0.2 * np.cos(np.arctan(np.pi)))
    return _verdict(
        value,
        (
            truth,
            f"theta_d(0) = {truth:.5f} rad: nose down (z grows downwards), less than atan(0.2) because the "
            "vehicle is yawed by atan(pi) and the descent is seen along x only.",
        ),
        (
            -truth,
            "the sign: z is the depth, a descent has z' > 0, and with z' = -v sin(theta) that is theta < 0.",
        ),
        (
            -np.arctan(0.2),
            "-atan(0.2) forgets the yaw: theta_d = -atan(x_d4 cos(psi_d)) with psi_d = atan(a omega) at t = 0.",
        ),
        otherwise=f"{_relative(value, truth)} rad; theta_d = -atan(x_d4 cos psi_d).",
    )


@exercise(
    "04.01-3",
    "a reference driven backwards",
    r"""For the backward reference of §3.2 ($x_{d1} = -t$, $x_{d3} = \sin(t)/2$, $x_{d5} = 0.3\sin(0.7t)$, $x_{d6} = 0$),
give the reference surge $v_{d1}(0)$ (m/s) that drives the vehicle along it.""",
    [
        "`backward.original_inputs(0.0)[0, 0]`.",
        "$v_{d1} = u_{d1}/r_{11}$; the square root of the seed's (4.5) only gives $|v_{d1}|$.",
    ],
    stub="t = nh.trajectories.TIME",
    kind="a speed in m/s",
    solution="""t = nh.trajectories.TIME
backward = nh.trajectories.FlatReference(-t, sp.sin(t) / 2, sp.Rational(3, 10) * sp.sin(sp.Rational(7, 10) * t),
                                         sp.Integer(0))
answer = backward.original_inputs(0.0)[0, 0]""",
    mistakes=((np.sqrt(1 + 0.25 + 0.21**2), "magnitude"),),
)
def _backward(answer) -> Feedback:
    from ...control.trajectories import TIME, FlatReference

    t = TIME
    ref = FlatReference(-t, sp.sin(t) / 2, sp.Rational(3, 10) * sp.sin(sp.Rational(7, 10) * t), sp.Integer(0))
    truth = float(ref.original_inputs(0.0)[0, 0])
    value = as_number(answer, "a speed in m/s")
    return _verdict(
        value,
        (
            truth,
            f"v_d1(0) = {truth:.5f} m/s < 0: on the chart the nose points towards +x, so a reference moving "
            "towards -x is followed in reverse.",
        ),
        (
            -truth,
            "that is the speed's magnitude (the seed's square root); the surge is negative here: "
            "v_d1 = u_d1/r11 with u_d1 = -1.",
        ),
        otherwise=f"{_relative(value, truth)} m/s; v_d1 = u_d1 sqrt(1 + x_d2^2 + x_d4^2).",
    )


# ================================================================================ 04.02
@exercise(
    "04.02-1",
    "gains from mixed poles",
    r"""Give the gains $(k_1, \dots, k_6)$ of the approximate linearization for the poles
$[-1 \mid -1 \pm 1j \mid -2, -3 \mid -0.5]$ (in the order $x_1 \mid x_2, x_3 \mid x_4, x_5 \mid x_6$).""",
    [
        "Each chain's polynomial: $s + k_1$, $s^2 + k_2 s + k_3$, $s^2 + k_4 s + k_5$, $s + k_6$.",
        "`nh.controllers.ApproximateLinearization(poles=...).gains` checks you.",
    ],
    kind="six numbers",
    solution="""answer = nh.controllers.ApproximateLinearization(poles=[-1, -1 + 1j, -1 - 1j, -2, -3, -0.5]).gains""",
    mistakes=((np.array([1, 2, 2, 5, 6, 0.5]) * -1, "positive"), (np.array([1, 2, 2, 6, 5, 0.5]), "chain 3")),
)
def _mixed_gains(answer) -> Feedback:
    from ...control.controllers import ApproximateLinearization

    truth = ApproximateLinearization(poles=[-1, -1 + 1j, -1 - 1j, -2, -3, -0.5]).gains
    value = as_vector(answer, 6, "six numbers")
    if close(value, truth, rtol=1e-9):
        return ok(
            f"k = {truth.tolist()}: (s + 1), (s^2 + 2s + 2), (s^2 + 5s + 6), (s + 0.5) - the polynomial of "
            "A - BK for every reference with u_d1 != 0."
        )
    if np.all(value <= 0):
        return fail(
            "gains of a Hurwitz polynomial are positive: s^2 + k2 s + k3 = (s - p1)(s - p2) gives "
            "k2 = -(p1 + p2), k3 = p1 p2."
        )
    chains = {
        "chain 1 (k1)": [0],
        "chain 2 (k2, k3)": [1, 2],
        "chain 3 (k4, k5)": [3, 4],
        "chain 4 (k6)": [5],
    }
    wrong = [name for name, idx in chains.items() if not np.allclose(value[idx], truth[idx])]
    return fail("wrong in " + ", ".join(wrong) + ": for a pair p1, p2 the gains are -(p1 + p2) and p1 p2.")


@exercise(
    "04.02-2",
    "the seed's (4.19) is unstable",
    r"""Evaluate the closed-loop matrix **as the seed prints it** (`chapter4_tracking.seed_closed_loop_matrix()`, after `from nonholonomic.book.errata import chapter4_tracking`)
with the seed's gains $k = (2, 4, 4, 4, 4, 2)$ and $u_{d1} = 1$, $x_{d2} = 0.5$, $x_{d4} = -0.3$. Give the largest real
part of its eigenvalues (a number).""",
    [
        "Substitute the symbols `k1..k6` and `ud1, xd2, xd4` (from `nh.controllers.base.SIGNALS`) with `xreplace`, "
        "then `np.linalg.eigvals`."
    ],
    kind="a number",
    solution="""from nonholonomic.book.errata import chapter4_tracking

M = chapter4_tracking.seed_closed_loop_matrix()
S = nh.controllers.base.SIGNALS
values = {**dict(zip(sp.symbols("k1:7", real=True), [2, 4, 4, 4, 4, 2])), S["ud1"]: 1, S["xd2"]: 0.5, S["xd4"]: -0.3}
answer = np.max(np.linalg.eigvals(np.array(M.xreplace(values), dtype=float)).real)""",
    mistakes=((-2.0, "printed"), (0.0, "eigvals")),
)
def _seed_419(answer) -> Feedback:
    from ...control.controllers.base import SIGNALS
    from ..errata.chapter4_tracking import seed_closed_loop_matrix

    values = {
        **dict(zip(sp.symbols("k1:7", real=True), [2, 4, 4, 4, 4, 2])),
        SIGNALS["ud1"]: 1,
        SIGNALS["xd2"]: 0.5,
        SIGNALS["xd4"]: -0.3,
    }
    M = np.array(seed_closed_loop_matrix().xreplace(values), dtype=float)
    truth = float(np.max(np.linalg.eigvals(M).real))
    value = as_number(answer, "a number")
    return _verdict(
        value,
        (
            truth,
            f"max Re = {truth:+.3g}: the printed matrix has eigenvalues +k1 and +k6 (its signs of k1, x_d2 k1, "
            "x_d4 k1 and k6 are flipped), so it is unstable, against the seed's own sentence (erratum 4.19-signs).",
        ),
        (
            -2.0,
            "-2 is what the corrected A - BK gives; the exercise asks for the matrix as printed in the seed.",
        ),
        otherwise=f"{_relative(value, truth)}; substitute the gains and the reference values, then take eigvals.",
        atol=1e-6,
    )


@exercise(
    "04.02-3",
    "how far ahead before the vehicle backs up",
    r"""With all six poles at $-1$ and the seed's reference ($u_{d1} = 1$), how far ahead of the reference along $x_1$
(m) can the plant start before the commanded forward rate $u_1 = u_{d1} - k_1 x_{e1}$ changes sign?""",
    [
        "$x_{e1}(t) = x_{e1}(0)e^{-k_1 t}$, so $u_1(0) = u_{d1} - k_1x_{e1}(0)$ is the most negative.",
        "`ApproximateLinearization(poles=[-1] * 6).gains[0]` is $k_1$.",
    ],
    kind="a distance in m",
    solution="""k1 = nh.controllers.ApproximateLinearization(poles=[-1.0] * 6).gains[0]
answer = 1.0 / k1""",
    mistakes=((0.5, "k1 = 1"), (2.0, "the pole of the first chain")),
)
def _reverse_threshold(answer) -> Feedback:
    value = as_number(answer, "a distance in m")
    return _verdict(
        value,
        (
            1.0,
            "x_e1(0) = u_d1/k1 = 1 m: beyond it u1 < 0 for a while, the vehicle backs up, and the lateral "
            "coupling x_e3' = u1 x_e2 has the wrong sign during that time.",
        ),
        (0.5, "0.5 m is u_d1/k1 for the seed's poles at -2 (k1 = 2); with poles at -1, k1 = 1."),
        otherwise=f"{value:g} m is not u_d1/k1 with k1 = 1 (the pole of the first chain).",
    )


# ================================================================================ 04.03
@exercise(
    "04.03-1",
    "the largest safe offset ahead",
    r"""With all eight poles of the dynamic extension at $-3$ and $\zeta_1(0) = u_{d1} = 1$, what is the largest
along-track offset $e_1(0) = d$ (m) for which $\zeta_1$ never reaches 0?""",
    [
        "$e_1 = d(1 + pt)e^{-pt}$ for a double pole at $-p$ with $\\dot e_1(0) = 0$, and $\\zeta_1 = 1 + \\dot e_1$.",
        "Minimize $\\zeta_1(t)$ over $t$ (at $t = 1/p$) and set the minimum to 0.",
    ],
    kind="a distance in m",
    solution="""t, p, d = sp.symbols("t p d", positive=True)
e1 = d * (1 + p * t) * sp.exp(-p * t)
zeta1 = 1 + sp.diff(e1, t)
zeta1_min = sp.simplify(zeta1.subs(t, 1 / p))
answer = float(sp.solve(sp.Eq(zeta1_min, 0), d)[0].subs(p, 3))""",
    mistakes=((np.e / 2, "poles at -2"), (1 / 3, "e")),
)
def _safe_offset(answer) -> Feedback:
    value = as_number(answer, "a distance in m")
    truth = np.e / 3
    return _verdict(
        value,
        (
            truth,
            f"d* = e u_d1 / p = e/3 = {truth:.4f} m: faster poles brake harder, and the region ahead of the "
            "reference that the dynamic extension survives shrinks.",
        ),
        (np.e / 2, "e/2 is the threshold for the seed's poles at -2; with poles at -3 it is e/3."),
        (1 / 3, "1/p is when zeta1 is smallest; the threshold on d is e/p (zeta1_min = 1 - p d / e)."),
        otherwise=f"{_relative(value, truth)} m; zeta1 = 1 - p^2 d t exp(-p t) has its minimum 1 - p d/e at t = 1/p.",
        rtol=1e-4,
    )


@exercise(
    "04.03-2",
    "how low zeta1 dips",
    r"""Poles at $-2$ (the seed's $k_v = k_p = 4$), $\zeta_1(0) = 1$ and an offset $e_1(0) = 1$ m: give
$\min_t \zeta_1(t)$ (m/s).""",
    ["$\\zeta_1 = 1 - 4dt\\,e^{-2t}$ (notebook §4), or `nh.controllers.extension.predicted_zeta1`."],
    kind="a speed in m/s",
    solution="""t = np.linspace(0, 5, 50001)
from nonholonomic.control.controllers import extension

answer = extension.predicted_zeta1(t, 1.0, 0.0, 4.0, 4.0).min()""",
    mistakes=((1 - 1 / np.e, "factor 2"), (0.0, "stays positive")),
)
def _zeta_dip(answer) -> Feedback:
    value = as_number(answer, "a speed in m/s")
    truth = 1 - 2 / np.e
    return _verdict(
        value,
        (
            truth,
            f"min zeta1 = 1 - 2/e = {truth:.4f} m/s at t = 0.5 s: the plant slows to a quarter of the "
            "reference's speed while the reference catches up, and the slopes x2 = z2'/zeta1 peak then.",
        ),
        (
            1 - 1 / np.e,
            "a factor 2 is missing: zeta1 = 1 - 4 d t exp(-2t) is smallest at t = 1/2, where it is 1 - 2d/e.",
        ),
        (
            _tiny(1e-6),
            "zeta1 reaches 0 only for d >= e/2 = 1.36 m; with d = 1 m it stays positive.",
        ),
        otherwise=f"{_relative(value, truth)} m/s; minimize 1 - 4 t exp(-2t).",
        rtol=1e-4,
    )


@exercise(
    "04.03-3",
    "other outputs, other rank",
    r"""Replace the linearizing outputs by $(x_1, x_2, x_5, x_6)$. Give the rank of their static decoupling matrix
$\partial\dot z/\partial u$ along the chained form (an integer).""",
    [
        "`chained = nh.forms.chained_form((2, 2, 1)); x = chained.states`, then "
        "`(z.jacobian(x) * chained.G).rank()`."
    ],
    kind="an integer",
    solution="""chained = nh.forms.chained_form((2, 2, 1))
x = chained.states
z = sp.Matrix([x[0], x[1], x[4], x[5]])
answer = (z.jacobian(x) * chained.G).rank()""",
    mistakes=((4, "u3"), (2, "u2")),
)
def _other_outputs(answer) -> Feedback:
    from ...forms import chained_form

    chained = chained_form((2, 2, 1))
    x = chained.states
    z = sp.Matrix([x[0], x[1], x[4], x[5]])
    truth = (z.jacobian(x) * chained.G).rank()
    value = as_integer(answer, "an integer")
    if value == truth:
        return ok(
            "rank 3: x2' = u2 brings u2 in, but x5' = x4 u1 is parallel to x1' = u1, and u3 never appears: "
            "static feedback still cannot decouple these outputs."
        )
    if value == 4:
        return fail(
            "rank 4 would need u3 to appear in z'; it does not (u3 drives x4, which is not an output)."
        )
    return fail(
        f"rank {value}: write z' = (u1, u2, x4 u1, u4) and count independent rows of its matrix in u."
    )


# ================================================================================ 04.04
@exercise(
    "04.04-1",
    "a faster saturated drift",
    r"""In the saturated phase, $|z_2|$ falls at the constant averaged rate $c_2\delta_\rho\delta_{z_2}/4$. Give the
rate (m/s) for $c_2 = 2$, $\delta_\rho = 0.26$ and the bound raised to $\delta_{z_2} = 1$.""",
    ["The averaged $\\dot z_2 = -c_2\\sigma(\\rho)\\sigma(z_2)/4$ with both saturations at their bounds."],
    kind="a rate in m/s",
    solution="answer = 2 * 0.26 * 1.0 / 4",
    mistakes=((2 * 0.26 * 0.1 / 4, "bound"), (2 * 0.26 * 1.0, "averaging")),
)
def _drift_rate(answer) -> Feedback:
    value = abs(as_number(answer, "a rate in m/s"))
    truth = 2 * 0.26 * 1.0 / 4
    return _verdict(
        value,
        (
            truth,
            "0.13 m/s, ten times the seed's 0.013 m/s: z2 returns ten times faster while saturated (the "
            "oscillation it drives grows accordingly).",
        ),
        (0.013, "0.013 m/s is the rate with the seed's bound 0.1; raise delta_z2 to 1."),
        (
            4 * truth,
            "the factor 1/4 of the averaging is missing (1/2 from y2's phase, 1/2 from the mean of cos^2).",
        ),
        otherwise=f"{_relative(value, truth)} m/s; c2 delta_rho delta_z2 / 4.",
    )


@exercise(
    "04.04-2",
    "the printed law's escape time",
    r"""For the smooth law **as printed** (averaged $\dot z = +c\rho z/4$, $c_1 = c_2 = 2$), starting from
$|z_0| = 0.2$ m with $y_4 = 0$: after how many seconds does the averaged $|z|$ escape to infinity?""",
    ["$\\frac{d}{dt}|z|^2 = \\frac{c}{2}|z|^4$, so $1/|z|^2 = 1/|z_0|^2 - \\frac{c}{2}t$."],
    kind="a time in seconds",
    solution="answer = 2 / (2 * 0.2**2)",
    mistakes=((1 / (2 * 0.2**2), "factor"), (np.inf, "finite")),
)
def _escape(answer) -> Feedback:
    if isinstance(answer, (int, float)) and np.isinf(answer):
        return fail("the escape is in finite time: 1/|z|^2 reaches 0 at t* = 2/(c |z0|^2).")
    value = as_number(answer, "a time in seconds")
    truth = 2 / (2 * 0.2**2)
    factor_two = "off by a factor 2: d|z|^2/dt = 2 z.z' = (c/2)|z|^4 with c = 2."
    return _verdict(
        value,
        (
            truth,
            "t* = 2/(c |z0|^2) = 25 s: every z0 != 0, however small, escapes under the printed phase "
            "(erratum 4.39-phase), only later.",
        ),
        (truth / 2, factor_two),
        (truth * 2, factor_two),
        otherwise=f"{_relative(value, truth)} s; solve 1/|z|^2 = 1/|z0|^2 - (c/2) t = 0.",
    )


@exercise(
    "04.04-3",
    "another phase in u2",
    r"""Replace $\cos t$ by $\sin t$ in $u_2$ of the printed law: $u_2 = -y_2 + c_1 z_1\sin t$, with
$u_1 = -y_1 + \rho(\cos t - \sin t)$. Redo the averaging of §4 and give $k$ in $\overline{\dot z_1} = k\,c_1\rho z_1$
(a number).""",
    [
        "For $\\dot y = -y + a\\cos t + b\\sin t$ the periodic solution is $y = \\frac{a - b}{2}\\cos t + "
        "\\frac{a + b}{2}\\sin t$.",
        "Average $y_1\\dot y_2$ over one period with `sp.integrate(..., (t, 0, 2*sp.pi)) / (2*sp.pi)`.",
    ],
    kind="a number",
    solution="""t, rho, c1, z1 = sp.symbols("t rho c1 z1", positive=True)
y1 = (rho - (-rho)) / 2 * sp.cos(t) + (rho + (-rho)) / 2 * sp.sin(t)   # a = rho, b = -rho
y2 = (0 - c1 * z1) / 2 * sp.cos(t) + (0 + c1 * z1) / 2 * sp.sin(t)       # a = 0, b = c1 z1
u2 = sp.diff(y2, t)
answer = sp.simplify(sp.integrate(y1 * u2, (t, 0, 2 * sp.pi)) / (2 * sp.pi) / (c1 * rho * z1))""",
    mistakes=((-0.25, "sign"), (0.5, "average")),
)
def _phase_u2(answer) -> Feedback:
    t, rho, c1, z1 = sp.symbols("t rho c1 z1", positive=True)
    y1 = rho * sp.cos(t)  # periodic solution of y1' = -y1 + rho (cos t - sin t)
    y2 = c1 * z1 * (sp.sin(t) - sp.cos(t)) / 2  # of y2' = -y2 + c1 z1 sin t
    truth = float(sp.integrate(y1 * sp.diff(y2, t), (t, 0, 2 * sp.pi)) / (2 * sp.pi) / (c1 * rho * z1))
    value = as_number(answer, "a number")
    return _verdict(
        value,
        (
            truth,
            f"k = {truth:+g}: still positive, the origin still repels on average; the sign that matters is "
            "that of the sin t term in u1 (the library's corrected variant flips it).",
        ),
        (
            _near(-truth, rtol=1e-9),
            "the sign: with y1 = rho cos t and u2 = y2' = c1 z1 (cos t + sin t)/2, the mean of y1 u2 is "
            "+c1 rho z1 / 4.",
        ),
        otherwise=f"{_relative(value, truth)}; average y1 * y2' over one period with the periodic solutions.",
        rtol=1e-9,
        atol=1e-12,
    )


# ================================================================================ 05.01
@exercise(
    "05.01-1",
    "the pole at which the dynamic extension starts to fail",
    r"""A plant starts $e_1(0) = 1.2$ m ahead of the seed's reference ($u_{d1} = 1$, $\zeta_1(0) = 1$). Give the
double pole magnitude $p^*$ (1/s) above which $\zeta_1$ reaches zero.""",
    ["The boundary of §2.1: $e_1(0) < e\\,u_{d1}/p$."],
    kind="a rate in 1/s",
    solution="answer = np.e * 1.0 / 1.2",
    mistakes=((1.2 / np.e, "inverted"), (-np.e / 1.2, "magnitude")),
)
def _critical_pole(answer) -> Feedback:
    value = as_number(answer, "a rate in 1/s")
    truth = np.e / 1.2
    return _verdict(
        value,
        (
            truth,
            f"p* = e u_d1 / e1(0) = {truth:.4f} 1/s: faster poles than that make the plant brake through "
            "zeta1 = 0; slower ones keep it moving forward.",
        ),
        (-truth, "give the magnitude p (the poles are at -p)."),
        (1 / truth, "inverted: the condition is e1(0) < e u_d1 / p, so p* = e u_d1 / e1(0)."),
        otherwise=f"{_relative(value, truth)} 1/s; solve e1(0) = e u_d1 / p for p.",
    )


@exercise(
    "05.01-2",
    "a faster algebraic rate",
    r"""Near the origin the point stabilizer's averaged dynamics give $1/|z|^2 = 1/|z_0|^2 + \frac{c}{2}t$. With
$c_1 = c_2 = 4$, what is the slope (1/(m² s)) of $1/|z|^2$ against $t$?""",
    ["Double the seed's gains: the slope is $c/2$."],
    kind="a slope",
    solution="answer = 4 / 2",
    mistakes=((1.0, "seed's"), (4.0, "c/2")),
)
def _algebraic_rate(answer) -> Feedback:
    value = as_number(answer, "a slope")
    return _verdict(
        value,
        (
            2.0,
            "slope c/2 = 2: doubling the gains doubles the slope of 1/|z|^2, but |z| still decays only like "
            "t^(-1/2): no smooth time-varying law makes it exponential.",
        ),
        (1.0, "1 is the slope for the seed's c = 2; with c = 4 it doubles."),
        (4.0, "the slope is c/2, not c: d|z|^2/dt = -(c/2)|z|^4."),
        otherwise=f"{value:g} is not c/2 for c = 4.",
    )


# ------------------------------------------------------------------------------------------- 05.02
@exercise(
    "05.02-1",
    "the amplitude of the parking sinusoids",
    r"""The car parks 1 m to the left in $T = 12$ s by one Murray-Sastry step: $u_1 = a\sin\omega t$,
$u_2 = b\cos 2\omega t$ with $\omega = 2\pi/T$ move $x_4 = y$ by $b\,(a/2\omega)^2\,(2\pi/\omega)/2!$. With $a = b$
(the planner's balanced choice), what amplitude $a$ does it take?""",
    [
        "Set $a^3 (1/2\\omega)^2 (2\\pi/\\omega)/2 = 1$ and solve for $a$; `planning.sinusoid_gain(2, 1.0, omega)` is "
        "the factor multiplying $a^2 b$.",
    ],
    kind="an amplitude",
    solution=(
        "import nonholonomic.planning as planning\n\nomega = 2 * np.pi / 12.0\n"
        "answer = (1.0 / planning.sinusoid_gain(2, 1.0, omega)) ** (1 / 3)"
    ),
    mistakes=(
        ((1.0 / ((1 / (2 * np.pi / 12.0)) ** 2 * 12.0 / 2)) ** (1 / 3), "2 omega"),
        ((1.0 / ((1 / (2 * 2 * np.pi / 12.0)) ** 2 * 12.0)) ** (1 / 3), "2!"),
    ),
)
def _parking_amplitude(answer) -> Feedback:
    from nonholonomic.planning import sinusoid_gain

    value = as_number(answer, "an amplitude")
    omega = 2 * np.pi / 12.0
    truth = (1.0 / sinusoid_gain(2, 1.0, omega)) ** (1 / 3)
    return _verdict(
        value,
        (
            truth,
            f"a = b = {truth:.4f}: the chained inputs peak at {truth:.2f}, the car's steering rate in the table of "
            "section 2 (0.57 rad/s).",
        ),
        (
            (1.0 / ((1 / omega) ** 2 * 12.0 / 2)) ** (1 / 3),
            "the factor is (a / 2 omega)^2: the product of two sines halves the frequency scale.",
        ),
        (
            (1.0 / ((1 / (2 * omega)) ** 2 * 12.0)) ** (1 / 3),
            "divide by 2! = 2 for the second level: the factor is (a / 2 omega)^k (2 pi / omega) / k!.",
        ),
        otherwise=f"{_relative(value, truth)}; solve a^3 (1/(2 omega))^2 (2 pi/omega) / 2 = 1.",
    )


@exercise(
    "05.02-2",
    "a chained coordinate of the unicycle",
    r"""`nh.forms.chained_transform(nh.models.unicycle())` gives $x_1 = \theta$, $x_2 = x\cos\theta + y\sin\theta$,
$x_3 = x\sin\theta - y\cos\theta$. What is $x_2$ at $q = (x, y, \theta) = (1, 2, 0.3)$?""",
    ["$x_2$ is the position along the heading: project $(x, y)$ on $(\\cos\\theta, \\sin\\theta)$."],
    kind="a number",
    solution="x, y, theta = 1.0, 2.0, 0.3\nanswer = x * np.cos(theta) + y * np.sin(theta)",
    mistakes=((1.0 * np.sin(0.3) - 2.0 * np.cos(0.3), "x3"), (0.3, "x1")),
)
def _unicycle_chained(answer) -> Feedback:
    from nonholonomic.forms import chained_transform
    from nonholonomic.models import unicycle

    value = as_number(answer, "a number")
    x = chained_transform(unicycle()).to_chained([1.0, 2.0, 0.3])
    return _verdict(
        value,
        (x[1], f"x2 = {x[1]:.4f}: the distance travelled along the heading, driven by u2 = v + x3 omega."),
        (x[2], "that is x3 = x sin(theta) - y cos(theta), the sideways coordinate; x2 uses cos and sin."),
        (x[0], "that is x1 = theta, the generator."),
        otherwise=f"{_relative(value, x[1])}; x2 = x cos(theta) + y sin(theta).",
        rtol=1e-9,
    )


# ------------------------------------------------------------------------------------------- 05.03
@exercise(
    "05.03-1",
    "the averaged rate of the homogeneous law",
    r"""The homogeneous law of §3 drives $y_1$ and $y_2$ through the same filter $1/(s + k)$ with forcings
$a\rho\sin\omega t$ and $c_1 (z_1/\rho)\cos\omega t$, so that over one period $\dot z_1 \approx -\lambda z_1$. For
$k = 1$, $a = 1$, $c_1 = c_2 = 2$ and $\omega = 2$ rad/s, what is the averaged rate $\lambda$ (1/s) of $z$?""",
    [
        "Each forcing of amplitude $F$ and frequency $\\omega$ gives $y_i$ the amplitude $F/\\sqrt{k^2 + \\omega^2}$; "
        "the two keep a quarter period between them, and $\\langle y_1 \\dot y_2\\rangle = A_1 A_2 \\omega/2$.",
        "`nh.controllers.HomogeneousStabilizer(omega=2.0).averaged_rate()` computes it.",
    ],
    kind="a rate in 1/s",
    solution="k, a, c, omega = 1.0, 1.0, 2.0, 2.0\nanswer = a * c * omega / (2 * (k**2 + omega**2))",
    mistakes=((0.5, "omega = 1"), (0.2, "half"), (0.8, "2 (k^2 + omega^2)")),
)
def _homogeneous_rate(answer) -> Feedback:
    from nonholonomic.control.controllers import HomogeneousStabilizer

    value = as_number(answer, "a rate in 1/s")
    truth = HomogeneousStabilizer(k=1.0, a=1.0, c1=2.0, c2=2.0, omega=2.0).averaged_rate()
    return _verdict(
        value,
        (
            truth,
            f"lambda = {truth:g} 1/s for z, so rho (of degree 1 where z has degree 2) decays at {truth / 2:g} 1/s: "
            "the same at every scale, which is what homogeneity buys.",
        ),
        (
            HomogeneousStabilizer().averaged_rate(),
            "0.5 1/s is the rate for omega = 1 (the default); here omega = 2.",
        ),
        (truth / 2, "that is rho's rate, half of z's (z has weight 2); the question asks for z's rate."),
        (
            2 * truth,
            "the average of sin x cos x products brings a 1/2: lambda = a c omega / (2 (k^2 + omega^2)).",
        ),
        otherwise=f"{_relative(value, truth)}; lambda = a c omega / (2 (k^2 + omega^2)).",
    )


@exercise(
    "05.03-2",
    "the gains of the sigma-process",
    r"""On $x_1 \neq 0$ Astolfi's $\sigma$-process $\xi_3 = x_3/x_1$ turns the chain $(x_2, x_3)$ under
$u_1 = -k x_1$ into $\dot x_2 = u_2$, $\dot\xi_3 = -k x_2 + k\xi_3$. With $u_2 = -g_1 x_2 - g_2 \xi_3$, $k = 2$ and
closed-loop poles $-1$ and $-2$, what is $g_1$?""",
    [
        "The closed-loop matrix is $\\begin{pmatrix}-g_1 & -g_2\\\\ -k & k\\end{pmatrix}$: its trace is the sum of the "
        "poles.",
        "`nh.controllers.discontinuous.sigma_gains(2.0, (-1.0, -2.0))` returns $(g_1, g_2)$.",
    ],
    kind="a gain",
    solution="k, poles = 2.0, (-1.0, -2.0)\nanswer = k - sum(poles)  # trace: k - g1 = p1 + p2",
    mistakes=((3.0, "trace"), (1.0, "trace"), (-5.0, "sign")),
)
def _sigma_gain(answer) -> Feedback:
    from nonholonomic.control.controllers.discontinuous import sigma_gains

    value = as_number(answer, "a gain")
    g1, g2 = sigma_gains(2.0, (-1.0, -2.0))
    return _verdict(
        value,
        (
            g1,
            f"g1 = {g1:g} (and g2 = {g2:g}): the open loop's unstable k xi3 term must be beaten as well as the "
            "poles placed, so g1 exceeds the poles' sum by k.",
        ),
        (3.0, "3 = -(p1 + p2) ignores the +k on the diagonal: the trace is k - g1 = p1 + p2."),
        (1.0, "the trace of [[-g1, -g2], [-k, k]] is k - g1; set it to p1 + p2 = -3."),
        (-g1, "a sign: u2 = -g1 x2 - g2 xi3, so a positive g1 damps x2."),
        otherwise=f"{_relative(value, g1)}; match the trace k - g1 to the poles' sum.",
        rtol=1e-9,
    )


@exercise(
    "05.03-3",
    "how old is the state behind a held input",
    r"""A digital controller samples every $h = 0.01$ s and reads a measurement delayed by $d = 3$ samples: the input it
holds over $[t_k, t_k + h)$ is computed from the state at $t_{k-3}$. Just before $t_{k+1}$, how old (in seconds) is the
state from which the input being applied was computed? (This worst-case age sets the ultimate bound of a tracker, as
the robustness laboratory's sampling-and-delay figure shows.)""",
    [
        "The state was measured at $t_{k-d} = t_k - dh$; the input is still applied at $t_k + h$ (just before).",
        "`nh.robustness.Perturbation(period=0.01, delay=3)` holds $h$ and $d$.",
    ],
    kind="a time in s",
    solution="h, d = 0.01, 3\nanswer = (d + 1) * h",
    mistakes=((0.03, "hold"), (0.035, "average"), (0.01, "delay")),
)
def _held_input_age(answer) -> Feedback:
    from nonholonomic.robustness import Perturbation

    value = as_number(answer, "a time in s")
    p = Perturbation(period=0.01, delay=3)
    truth = (p.delay + 1) * p.period
    return _verdict(
        value,
        (
            truth,
            f"{truth:g} s: d h for the delay plus one whole period for the hold; with d = 0 the worst age is h, "
            "which is why the hold alone gives a bound proportional to h.",
        ),
        (
            p.delay * p.period,
            "d h counts the delay only: the hold adds up to one more period before the next sample.",
        ),
        (
            (p.delay + 0.5) * p.period,
            "(d + 1/2) h is the average age over the interval; the question asks for the worst, just before "
            "the next sample.",
        ),
        (
            p.period,
            "h is the hold alone: add the delay, the measurement is d = 3 samples old when the input is computed.",
        ),
        otherwise=f"{_relative(value, truth)}; add the delay d h and the hold h.",
        rtol=1e-9,
    )


@exercise(
    "05.03-4",
    "the homogeneous law's noise exponent",
    r"""The homogeneous norm $\rho = (\sum y_i^4 + z_1^2 + z_2^2)^{1/4}$ weighs $z$ with the dilation weight 2. A
measurement error of size $\sigma$ in $z_1$ alone (the rest of the state at zero) has $\rho = \sigma^p$. What is $p$?
(The laboratory measures the homogeneous law's ultimate bound growing like $\sigma^p$ for this reason.)""",
    [
        "Evaluate $\\rho$ at $y = 0$, $z = (\\sigma, 0)$.",
        "`nh.controllers.homogeneous.POWER_DILATION.weights` gives the weights; $p$ is one over the weight of $z$.",
    ],
    kind="an exponent",
    solution="answer = 1 / 2",
    mistakes=((2.0, "weight"), (1.0, "linear"), (0.25, "fourth")),
)
def _noise_exponent(answer) -> Feedback:
    from nonholonomic.control.controllers.homogeneous import POWER_DILATION, POWER_NORM

    value = as_number(answer, "an exponent")
    truth = 1.0 / max(POWER_DILATION.weights)
    measured = float(np.log(POWER_NORM(np.array([0, 0, 0, 0, 1e-4, 0.0]))) / np.log(1e-4))
    if close(value, truth, rtol=1e-9) and close(measured, truth, rtol=1e-9):
        return ok(
            "p = 1/2: rho = sigma^(1/2), so a small noise looks large to the homogeneous law (1e-4 in z is 1e-2 in "
            "rho), and its bound grows like the square root of the noise."
        )
    if close(value, 2.0, rtol=1e-9):
        return fail("2 is the weight of z itself; rho has degree one, so rho(z = sigma) = sigma^(1/weight).")
    if close(value, 1.0, rtol=1e-9):
        return fail(
            "1 would hold for a linear (Euclidean) norm; rho takes the square root of |z|: (z1^2)^(1/4)."
        )
    if close(value, 0.25, rtol=1e-9):
        return fail("1/4 is the fourth root alone; inside it z1 is squared: (sigma^2)^(1/4).")
    return fail(f"{_relative(value, truth)}; evaluate rho at z = (sigma, 0) and the rest zero.")


# ------------------------------------------------------------------------------------------- 05.04
@exercise(
    "05.04-1",
    "the sideslip of the steady turn",
    r"""In the reference's level turn the torpedo moves at $u = 2.5405$ m/s and $v = -0.18512$ m/s (body axes, no
current). What is its sideslip angle $\beta$, in degrees?""",
    [
        "$\\beta = \\operatorname{atan2}(v, u)$: the angle between the velocity and the body's x axis, negative when "
        "the vehicle moves towards port; `np.degrees` converts."
    ],
    kind="an angle in degrees",
    solution="answer = np.degrees(np.arctan2(-0.18512, 2.5405))",
    mistakes=(
        (np.arctan2(-0.18512, 2.5405), "radians"),
        (-np.degrees(np.arctan2(-0.18512, 2.5405)), "sign"),
    ),
)
def _torpedo_sideslip(answer) -> Feedback:
    value = as_number(answer, "an angle in degrees")
    truth = float(np.degrees(np.arctan2(-0.18512, 2.5405)))
    return _verdict(
        value,
        (
            truth,
            f"beta = {truth:.2f} deg: the vehicle moves 4 deg off its nose, which the kinematic model's constraint "
            "s^T p' = 0 forbids.",
        ),
        (np.radians(truth), "that is the angle in radians; the question asks for degrees."),
        (-truth, "the sign: v < 0 means the vehicle slips towards port, so beta is negative."),
        otherwise=f"{_relative(value, truth)}; beta = atan2(v, u).",
        rtol=1e-3,
    )


def _top_speed(thrust_deduction: bool = True) -> float:
    from scipy.optimize import brentq

    from nonholonomic.dynamics import damping, propeller_forces
    from nonholonomic.dynamics.parameters import TorpedoParameters

    share = 1.0 if thrust_deduction else 1.0 / (1.0 - TorpedoParameters().propeller.thrust_deduction)

    def surge_force(u):
        nu = np.array([u, 0.0, 0.0, 0.0, 0.0, 0.0])
        thrust = propeller_forces(u, 1525.0)[0] * share
        return thrust + damping.lift_and_drag(nu)[0] - damping.linear_damping_matrix(nu)[0, 0] * u

    return float(brentq(surge_force, 0.5, 5.0, xtol=1e-12))


@exercise(
    "05.04-2",
    "the top speed",
    r"""At 1525 rpm in still water the torpedo settles where the propeller's thrust balances the hull's drag and the
(faded) linear surge damping. Find that speed (m/s) with `nh.dynamics.propeller_forces`, `damping.lift_and_drag` and
`damping.linear_damping_matrix` (from `nonholonomic.dynamics`) and a root finder.""",
    [
        "At $\\nu = (u, 0, 0, 0, 0, 0)$ the surge force is `propeller_forces(u, 1525)[0] + lift_and_drag(nu)[0] - "
        "linear_damping_matrix(nu)[0, 0] * u`; `scipy.optimize.brentq` finds its zero between 0.5 and 5 m/s."
    ],
    kind="a speed in m/s",
    solution=(
        "from scipy.optimize import brentq\n\nfrom nonholonomic.dynamics import damping\n\n"
        "def surge_force(u):\n"
        "    nu = np.array([u, 0.0, 0.0, 0.0, 0.0, 0.0])\n"
        "    thrust = nh.dynamics.propeller_forces(u, 1525.0)[0]\n"
        "    return thrust + damping.lift_and_drag(nu)[0] - damping.linear_damping_matrix(nu)[0, 0] * u\n\n"
        "answer = brentq(surge_force, 0.5, 5.0)"
    ),
    mistakes=((2.5, "2.5"), (2.6276, "thrust deduction")),
)
def _torpedo_top_speed(answer) -> Feedback:
    value = as_number(answer, "a speed in m/s")
    truth = _top_speed()
    return _verdict(
        value,
        (
            truth,
            f"u = {truth:.4f} m/s: the speed the reference scenario settles at, and the limit that breaks tracking "
            "of a reference running faster.",
        ),
        (
            _near(2.5, rtol=1e-3),
            "2.5 m/s is the nominal figure of the vehicle's description; solve the force balance instead.",
        ),
        (
            lambda value: abs(value - _top_speed(thrust_deduction=False)) < 0.02,
            "that ignores the thrust deduction: the body feels (1 - t) X with t = 0.1, which the propeller "
            "forces already include; do not divide it out.",
        ),
        otherwise=f"{_relative(value, truth)}; find the zero of the surge force at 1525 rpm.",
        rtol=1e-4,
    )
