"""Sweeps on any executor: rows split in chunks, submitted, reassembled in order.

A batch of independent rows (initial states, gains, Monte-Carlo draws) can outgrow one machine.  Any
object with ``submit(fn, *args, **kwargs)`` returning a future with ``result()`` runs the chunks: a
:class:`concurrent.futures.ProcessPoolExecutor`, a :class:`~concurrent.futures.ThreadPoolExecutor`, or a
``dask.distributed.Client`` (unchanged: its ``submit`` has that signature).  ``executor=None`` runs
everything in this process, as one chunk.

* :func:`row_slices` splits ``N`` rows into contiguous chunks;
* :func:`run_chunks` submits ``function(**shared, **rows_of_chunk)`` for every chunk and returns the
  results in row order (a library error raised in a worker is raised here with its type and message);
* :func:`concatenate_batches` joins :class:`~nonholonomic.sim.result.BatchResult` chunks;
* :func:`batch_on_executor` is :func:`nonholonomic.sim.closed_loop.simulate_batch` on an executor.

Work functions must be importable module-level functions (workers of a process pool unpickle them by
name); each worker compiles nothing it finds in the kernel cache on disk.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from itertools import pairwise

import numpy as np

__all__ = ["batch_on_executor", "concatenate_batches", "default_chunks", "row_slices", "run_chunks"]


def default_chunks(executor, n_rows: int) -> int:
    """Chunks for ``n_rows`` rows: two per worker when the executor says how many it has, else 8.

    Parameters
    ----------
    executor : Executor, dask Client or None
    n_rows : int

    Examples
    --------
    >>> default_chunks(None, 100)
    1
    >>> from concurrent.futures import ThreadPoolExecutor
    >>> with ThreadPoolExecutor(3) as pool:
    ...     default_chunks(pool, 100)
    6
    """
    if executor is None:
        return 1
    workers = getattr(executor, "_max_workers", None)
    if workers is None and hasattr(executor, "scheduler_info"):  # a dask Client
        try:
            workers = sum(w.get("nthreads", 1) for w in executor.scheduler_info()["workers"].values())
        except Exception:
            workers = None
    workers = int(workers) if workers else 4
    return max(1, min(n_rows, 2 * workers))


def row_slices(n_rows: int, chunks: int, align: int = 1) -> list[slice]:
    """``n_rows`` rows as ``chunks`` contiguous slices of nearly equal sizes.

    Parameters
    ----------
    n_rows, chunks : int
    align : int
        Every slice but the last starts and ends at a multiple of ``align`` (a batch's lockstep groups of
        rows then stay whole, so a chunked batch equals the whole one row by row).

    Examples
    --------
    >>> row_slices(5, 2)
    [slice(0, 2, None), slice(2, 5, None)]
    >>> row_slices(2, 5)
    [slice(0, 1, None), slice(1, 2, None)]
    >>> row_slices(40, 3, align=16)
    [slice(0, 16, None), slice(16, 32, None), slice(32, 40, None)]
    """
    from ..core.validation import check_integer

    n_rows = check_integer(n_rows, "n_rows", where="row_slices", minimum=0)
    chunks = check_integer(chunks, "chunks", where="row_slices", minimum=1)
    chunks = max(1, min(chunks, n_rows))
    edges = np.linspace(0, n_rows, chunks + 1).round().astype(int)
    if align > 1:
        edges = np.minimum((edges + align - 1) // align * align, n_rows)
    return [slice(int(a), int(b)) for a, b in pairwise(edges) if b > a]


def _check_executor(executor, where: str) -> None:
    from ..core.errors import ArgumentTypeError

    if executor is not None and not callable(getattr(executor, "submit", None)):
        expected = "None or an executor with submit() (concurrent.futures, dask.distributed.Client)"
        raise ArgumentTypeError(where, "executor", expected, executor)


class _Failure:
    """A library error raised in a worker, carried back by type, message and attributes."""

    def __init__(self, error: BaseException) -> None:
        self.type = type(error)
        self.message = str(error)
        self.attributes = dict(getattr(error, "__dict__", {}))

    def raise_(self):
        error = self.type.__new__(self.type)
        Exception.__init__(error, self.message)
        error.__dict__.update(self.attributes)
        raise error


def _call(function: Callable, kwargs: dict):
    from ..core.errors import NonholonomicError

    try:
        return function(**kwargs)
    except NonholonomicError as error:  # their constructors take keywords: rebuilt on the caller's side
        return _Failure(error)


def run_chunks(
    function: Callable,
    n_rows: int,
    *,
    rows: Mapping[str, object],
    shared: Mapping[str, object] | None = None,
    executor=None,
    chunks: int | None = None,
    where: str = "run_chunks",
    align: int = 1,
) -> list:
    """``function(**shared, **{k: v[chunk]})`` for every chunk of rows, results in row order.

    Parameters
    ----------
    function : callable
        A module-level function (picklable by name).
    n_rows : int
    rows : mapping
        Arguments with one entry per row (arrays or lists, sliced along their first axis).
    shared : mapping, optional
        Arguments passed whole to every chunk.
    executor : Executor or dask Client, optional
        ``None``: one chunk in this process.
    chunks : int, optional
        Number of chunks (default :func:`default_chunks`).
    where : str
        The calling function, for error messages.
    align : int
        Chunk boundaries at multiples of ``align`` (see :func:`row_slices`).

    Examples
    --------
    >>> from concurrent.futures import ThreadPoolExecutor
    >>> with ThreadPoolExecutor(2) as pool:
    ...     run_chunks(np.round, 4, rows={"a": np.arange(4) / 3}, shared={"decimals": 1}, executor=pool,
    ...                chunks=2)
    [array([0. , 0.3]), array([0.7, 1. ])]
    """
    _check_executor(executor, where)
    from ..core.validation import check_integer

    if chunks is None:
        chunks = default_chunks(executor, n_rows)
    chunks = check_integer(chunks, "chunks", where=where, minimum=1)
    tasks = [
        {**(shared or {}), **{name: value[s] for name, value in rows.items()}}
        for s in row_slices(n_rows, chunks if executor is not None else 1, align)
    ]
    if executor is None:
        results = [_call(function, kwargs) for kwargs in tasks]
    else:
        futures = [executor.submit(_call, function, kwargs) for kwargs in tasks]
        results = [f.result() for f in futures]
    for r in results:
        if isinstance(r, _Failure):
            r.raise_()
    return results


def concatenate_batches(parts: Sequence):
    """One :class:`~nonholonomic.sim.result.BatchResult` from chunks of rows (same output times).

    Parameters
    ----------
    parts : sequence of BatchResult
        Chunks in row order.

    Examples
    --------
    >>> from nonholonomic.sim.result import BatchResult, Status
    >>> part = BatchResult(time=np.arange(3.0), states=np.zeros((1, 3, 2)),
    ...                    status=np.array([Status.COMPLETED]), stop_time=np.array([np.nan]),
    ...                    chained_error=None, state_names=("a", "b"))
    >>> concatenate_batches([part, part]).states.shape
    (2, 3, 2)
    """
    from dataclasses import fields, replace

    first = parts[0]
    if len(parts) == 1:
        return first
    changes = {}
    for f in fields(first):
        value = getattr(first, f.name)
        if f.name == "time" or not isinstance(value, np.ndarray):
            continue
        changes[f.name] = np.concatenate([getattr(p, f.name) for p in parts], axis=0)
    extras = {
        key: np.concatenate([p.extras[key] for p in parts], axis=0)
        if isinstance(value, np.ndarray)
        else value
        for key, value in first.extras.items()
    }
    return replace(first, **changes, extras=extras)


def _batch_chunk(**kwargs):
    from .closed_loop import simulate_batch

    return simulate_batch(**kwargs)


def batch_on_executor(
    controller,
    plant,
    initial_states,
    t_final,
    *,
    executor,
    chunks: int | None = None,
    reference_parameters: Mapping | None = None,
    **options,
):
    """:func:`~nonholonomic.sim.closed_loop.simulate_batch` with its rows split over ``executor``.

    Rows are those of ``simulate_batch`` (initial states, controllers and per-row reference parameters,
    broadcast to a common count ``N``); each chunk is an ordinary in-process ``simulate_batch`` call, so
    the result equals the in-process one exactly, row by row, statuses included.

    Parameters
    ----------
    controller, plant, initial_states, t_final
        As for ``simulate_batch``.
    executor : Executor or dask Client
    chunks : int, optional
        Number of chunks (default :func:`default_chunks`).
    reference_parameters : mapping, optional
        Numbers, or one number per row.
    **options
        The other keywords of ``simulate_batch``.

    Examples
    --------
    >>> from concurrent.futures import ThreadPoolExecutor
    >>> from nonholonomic.control.controllers import ApproximateLinearization
    >>> from nonholonomic.control.trajectories import sinusoid
    >>> x0 = np.array([[1, np.pi, 2, 0, 3, 0], [0.5, np.pi, 0.1, 0.2, 1.5, 0.1]])
    >>> with ThreadPoolExecutor(2) as pool:
    ...     b = batch_on_executor(ApproximateLinearization(), "chained", x0, 2.0, executor=pool,
    ...                           reference=sinusoid())
    >>> b.states.shape
    (2, 101, 6)
    """
    from ..core.validation import check_keywords
    from .closed_loop import simulate_batch

    where = "simulate_batch"
    given = ("controller", "plant", "initial_states", "t_final", "executor", "chunks", "reference_parameters")
    options = check_keywords(options, simulate_batch, where=where, exclude=given)
    _check_executor(executor, where)
    controllers = list(controller) if isinstance(controller, (list, tuple)) else [controller]
    S = np.asarray(initial_states)
    S_rows = S.shape[0] if S.ndim == 2 else 1
    per_row = {k: v for k, v in (reference_parameters or {}).items() if np.ndim(v) == 1}
    sizes = [S_rows, len(controllers), *(np.size(v) for v in per_row.values())]
    N = max(sizes)
    if N == 1:
        return _batch_chunk(
            controller=controller,
            plant=plant,
            initial_states=initial_states,
            t_final=t_final,
            reference_parameters=reference_parameters,
            **options,
        )
    shared: dict[str, object] = {"plant": plant, "t_final": t_final, **options}
    rows = _row_arguments(N, controller, initial_states, reference_parameters, shared)
    from .dop853_lanes import DEFAULT_LANES

    lanes = options.get("lanes")
    align = DEFAULT_LANES if lanes is None else int(lanes)
    parts = run_chunks(
        _batch_rows, N, rows=rows, shared=shared, executor=executor, chunks=chunks, where=where, align=align
    )
    return concatenate_batches(parts)


def _row_arguments(N: int, controller, initial_states, reference_parameters, shared: dict) -> dict:
    """The arguments of a batch of N rows that are split with the rows (returned) or passed whole to every
    chunk (added to ``shared``).

    An argument with a wrong count of rows is passed whole: every chunk refuses it as simulate_batch does.
    Per-row reference parameters travel as one ``_parameters`` array (names and the scalar ones shared).
    """
    rows: dict[str, object] = {}
    S = np.asarray(initial_states)
    if S.ndim == 2 and S.shape[0] == N:
        rows["initial_states"] = S
    else:
        shared["initial_states"] = initial_states
    if isinstance(controller, (list, tuple)) and len(controller) == N:
        rows["controller"] = list(controller)
    else:
        shared["controller"] = controller
    per_row = {k: v for k, v in (reference_parameters or {}).items() if np.ndim(v) == 1}
    if per_row and all(np.size(v) == N for v in per_row.values()):
        names = list(per_row)
        rows["_parameters"] = np.column_stack([np.asarray(per_row[k], dtype=float) for k in names])
        shared["_names"] = names
        shared["_scalars"] = {k: v for k, v in reference_parameters.items() if k not in per_row}
    else:
        shared["reference_parameters"] = reference_parameters
    return rows


def _batch_rows(_parameters=None, _names=(), _scalars=None, controller=None, **kwargs):
    """One chunk of :func:`batch_on_executor` (per-row reference parameters rebuilt from their columns)."""
    if _parameters is not None:
        kwargs["reference_parameters"] = {
            **(_scalars or {}),
            **{name: _parameters[:, j] for j, name in enumerate(_names)},
        }
    if isinstance(controller, list) and len(controller) == 1:
        controller = controller[0]
    return _batch_chunk(controller=controller, **kwargs)
