"""The torpedo under a *digital* outer loop: noisy measurements, zero-order hold, delay.

:func:`simulate_kinematic_control` with a :class:`~nonholonomic.robustness.Perturbation` runs the loop of
:mod:`nonholonomic.sim.sampled` on the torpedo: at the sample instants ``t_k = k h`` the outer kinematic
law (the ``command`` kernel of :mod:`~nonholonomic.dynamics.kinematic_loop`, the same generated code as
the continuous loop's) reads the measured pose ``eta(t_{k-d}) + n_{k-d}`` (seeded Gaussian noise of
standard deviation ``sigma``, ``d`` samples of delay) and its compensator, and its commanded
``(v, omega_x, omega_y, omega_z)``, after the perturbation's actuator gain and limit, is held until the
next sample.  The inner loop keeps running continuously on the vehicle's own rate and speed sensors
(which the perturbation leaves exact): the plant integrated between samples is the torpedo with its
inner loop, :func:`held_rhs`, a library kernel compiled once whatever the outer law.

State of the sampled plant: the torpedo's 17 states, then the inner loop's 4 integrators; the
compensator (if any) follows, advanced by forward Euler at the samples.  Its parameter vector is the
torpedo's, the inner loop's, then the held command at :data:`HELD`.
"""

from __future__ import annotations

import numba
import numpy as np

from ..sim.codegen import KERNEL_SIGNATURE
from .inner_loop import inner_commands
from .kinematic_loop import INNER_OFFSET, OUTER_OFFSET
from .rhs import CURRENT, N_STATES, torpedo_model

__all__ = ["HELD", "N_PLANT", "held_observations", "held_rhs"]

#: States of the sampled plant: the torpedo's and the inner loop's integrators.
N_PLANT = N_STATES + 4
#: Offset of the held command in the sampled plant's parameter vector.
HELD = OUTER_OFFSET

_OPTIONS = {"cache": True, "nogil": True, "error_model": "numpy", "fastmath": False}


@numba.njit(KERNEL_SIGNATURE, **_OPTIONS)
def held_rhs(t, y, p, out):
    """The torpedo and its inner loop for the command held in ``p[HELD:HELD + 4]``."""
    z = N_STATES
    k = inner_commands(
        y, p, INNER_OFFSET, p[HELD], p[HELD + 1], p[HELD + 2], p[HELD + 3], y[z], y[z + 1], y[z + 2], y[z + 3]
    )  # fmt: skip
    torpedo_model(y, p, k[0], k[1], k[2], k[3], k[4], out)
    out[z], out[z + 1], out[z + 2], out[z + 3] = k[5], k[6], k[7], k[8]


@numba.njit(**_OPTIONS)
def held_observations(Y, W, p, out):
    """Per sample ``i``: ``out[i, 0:4] = W[i]`` (the held command), ``out[i, 4:10]`` the inner loop's fin and
    rpm commands and saturation flags for it at the sampled plant's state ``Y[i]``."""
    z = N_STATES
    for i in range(Y.shape[0]):
        y = Y[i]
        c0, c1, c2, c3 = W[i, 0], W[i, 1], W[i, 2], W[i, 3]
        k = inner_commands(y, p, INNER_OFFSET, c0, c1, c2, c3, y[z], y[z + 1], y[z + 2], y[z + 3])
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = c0, c1, c2, c3
        out[i, 4], out[i, 5], out[i, 6], out[i, 7], out[i, 8], out[i, 9] = k[0], k[1], k[2], k[3], k[4], k[9]


def _sample_indices(timepts, h: float, K: int, where: str) -> np.ndarray:
    """The sample indices of the output times ``timepts`` (each must be a sample instant ``k h``)."""
    from ..core.errors import ArgumentError

    if timepts is None:
        stride = max(1, int(round(0.1 / h)))
        index = np.arange(0, K + 1, stride)
        return index if index[-1] == K else np.append(index, K)
    t = np.asarray(timepts, dtype=float)
    index = np.rint(t / h).astype(np.int64)
    if np.any(np.abs(index * h - t) > 1e-9 * np.maximum(1.0, np.abs(t))) or np.any(index > K):
        raise ArgumentError(
            where, "timepts", f"sample instants k h of the period h = {h:g} s (with a perturbation)", timepts
        )
    return index


def run_sampled(loop, p, y0, perturbation, seed, t_final, timepts, *, rtol, atol, margin, bound, max_steps,
                where):  # fmt: skip
    """One seeded sampled-data run of the compiled loop ``loop`` from the continuous loop's state ``y0``.

    ``p`` is the continuous loop's parameter vector (the law reads it as it is; the plant's is its
    torpedo and inner-loop part with the perturbation's current added).  Returns
    ``(times, states, observations, code, t_stop, event)``: the output samples, the states in the
    continuous loop's layout (eta, nu, actuators, compensator, integrators) and its observations with the
    *held* command, and the stop code of :mod:`nonholonomic.sim.sampled`.
    """
    from ..sim.dop853 import evaluate_along
    from ..sim.sampled import sampled_batch
    from .kinematic_loop import OBSERVATION_NAMES

    h = perturbation.period
    K = perturbation.samples(t_final, where=where)
    index = _sample_indices(timepts, h, K, where)
    nx = loop.n_compensator
    S0 = np.concatenate([y0[:N_STATES], y0[N_STATES + nx :], y0[N_STATES : N_STATES + nx]])[None, :]
    plant_p = np.concatenate([p[:OUTER_OFFSET], np.zeros(4)])
    plant_p[CURRENT : CURRENT + 3] += perturbation.current_vector()
    rng = np.random.default_rng(seed)
    gains = perturbation.random_gains(rng, 1)
    noise = np.zeros((1, K, N_STATES))
    noise[:, :, :6] = rng.standard_normal((1, K, 6)) * perturbation.noise_vector(6)
    level = perturbation.saturation_vector()[None, :]
    n = N_PLANT + nx
    Y = np.empty((1, K + 1, n))
    W = np.empty((1, K, 4))
    code = np.empty(1, dtype=np.int64)
    done = np.empty(1, dtype=np.int64)
    t_stop = np.empty(1)
    event = np.empty(1, dtype=np.int64)
    sampled_batch(
        loop.command, loop.events, loop.n_events, _HELD_RHS, _EVENTS, 1, N_PLANT, N_STATES,
        np.ascontiguousarray(S0), np.ascontiguousarray(p[None, :]), plant_p[None, :], HELD, noise,
        np.ascontiguousarray(gains), np.ascontiguousarray(level), float(h), int(perturbation.delay),
        float(rtol), float(atol), np.ones((1, 1)), float(margin), float(bound), int(max_steps),
        Y, W, code, done, t_stop, event,
    )  # fmt: skip
    index = index[index <= done[0]]
    Ys = np.ascontiguousarray(Y[0, index])
    Ws = np.ascontiguousarray(W[0, np.minimum(index, K - 1)])
    times = np.ascontiguousarray(index * h)
    # the continuous loop's layout: the torpedo, the compensator, the integrators
    states = np.concatenate([Ys[:, :N_STATES], Ys[:, N_PLANT:], Ys[:, N_STATES:N_PLANT]], axis=1)
    states = np.ascontiguousarray(states)
    obs = np.empty((index.size, len(OBSERVATION_NAMES)))
    evaluate_along(loop.observe, times, states, p, obs)  # the reference's columns
    held_observations(Ys, Ws, plant_p, obs)
    return times, states, obs, int(code[0]), float(t_stop[0]), int(event[0])


def _kernels():
    from ..sim.dop853 import Kernel
    from . import rhs as model

    return Kernel(held_rhs), Kernel(model.events)


_HELD_RHS, _EVENTS = _kernels()
