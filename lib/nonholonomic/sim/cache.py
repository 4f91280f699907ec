"""The on-disk cache of generated, numba-compiled kernels.

Generated modules are written to the user's cache directory (``$NONHOLONOMIC_CACHE_DIR``, else
``$XDG_CACHE_HOME/nonholonomic``, else ``~/.cache/nonholonomic``) under the hash of their source, and numba
caches their machine code beside them (``cache=True``).  A second kernel or process that asks for the same
structure finds it through a small JSON entry keyed by a *structure key* - the library's source
fingerprint plus what determines the generated code (controller structure, plant, reference) - and loads
the compiled module without redoing any symbolic work.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import sys
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from types import ModuleType

from .codegen import source_hash

__all__ = ["CompiledKernels", "cache_dir", "library_fingerprint", "load_or_build"]


@dataclass(frozen=True)
class CompiledKernels:
    """The kernels every generated loop has, as :func:`load_kernels` fills them, and what its events mean.

    Each kernel is called as ``kernel(t, y, p, out)`` and writes its values into ``out``.  The compiled
    open loops, closed loops and the torpedo's loop extend it with their own kernels and layout.

    Attributes
    ----------
    rhs : Kernel
        The loop's right-hand side.
    events : Kernel
        Its signed singular quantities (a run stops where one reaches the event margin).
    observe : Kernel
        What a result reports besides the states.
    event_descriptions : tuple of str
        What each entry of ``events`` means.

    Examples
    --------
    >>> import numpy as np
    >>> import nonholonomic as nh
    >>> from nonholonomic.sim.open_loop import compiled_open_loop
    >>> loop = compiled_open_loop(nh.models.auv())
    >>> isinstance(loop, CompiledKernels), loop.n_events, loop.event_descriptions[0]
    (True, 1, 'cos(theta) = 0')
    >>> out = np.empty(1)
    >>> loop.events(0.0, np.zeros(6), np.zeros(4), out)  # cos(theta) at theta = 0
    >>> out
    array([1.])
    """

    rhs: object
    events: object
    observe: object
    event_descriptions: tuple[str, ...]

    @property
    def n_events(self) -> int:
        """Number of entries of ``events``."""
        return len(self.event_descriptions)


def cache_dir() -> Path:
    """Where generated kernels live (created on first use).

    Examples
    --------
    >>> cache_dir().name in ("nonholonomic", os.environ.get("NONHOLONOMIC_CACHE_DIR", "").rsplit("/", 1)[-1])
    True
    """
    explicit = os.environ.get("NONHOLONOMIC_CACHE_DIR")
    if explicit:
        root = Path(explicit)
    else:
        base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
        root = Path(base) / "nonholonomic"
    root.mkdir(parents=True, exist_ok=True)
    return root


@cache
def library_fingerprint() -> str:
    """A hash of the library's own source files: any change of a derivation invalidates the cache."""
    package = Path(__file__).resolve().parent.parent
    digest = hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        digest.update(str(path.relative_to(package)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _atomic_write(path: Path, text: str) -> None:
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=path.suffix)
    with os.fdopen(handle, "w", encoding="utf-8") as stream:
        stream.write(text)
    os.replace(temporary, path)


_LOADED: dict[str, ModuleType] = {}


def _import(path: Path) -> ModuleType:
    name = f"nonholonomic_generated_{path.stem}"
    if name in _LOADED:
        return _LOADED[name]
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    _LOADED[name] = module
    return module


def load_or_build(structure_key: str, build: Callable[[], tuple[str, dict]]) -> tuple[ModuleType, dict]:
    """The compiled module and its layout for ``structure_key``, building them with ``build`` if needed.

    ``build()`` returns ``(source, layout)``: the generated module's source and a JSON-serialisable
    description of its kernels (argument and output names).  The source is written under its own hash, so
    two structures that generate the same code share one compiled module.

    Parameters
    ----------
    structure_key : str
        What determines the generated code; combined with :func:`library_fingerprint`, so a change of the
        library's source invalidates every entry.
    build : callable
        Called with no arguments, only when no valid entry exists; returns ``(source, layout)``.  A damaged
        entry (unreadable JSON, missing module file) is rebuilt.

    Returns
    -------
    (module, dict)
        The imported generated module and its layout.

    Examples
    --------
    A toy "kernel" module; the second call finds the entry and does not call ``build``:

    >>> calls = []
    >>> def build():
    ...     calls.append(1)
    ...     return "VALUE = 42\\n", {"names": ["VALUE"]}
    >>> module, layout = load_or_build("docs-example", build)
    >>> again, _ = load_or_build("docs-example", build)
    >>> module.VALUE, layout, again is module, len(calls) <= 1
    (42, {'names': ['VALUE']}, True, True)
    """
    root = cache_dir()
    key = hashlib.sha256(f"{library_fingerprint()}|{structure_key}".encode()).hexdigest()[:24]
    entry = root / f"key-{key}.json"
    if entry.exists():
        try:
            record = json.loads(entry.read_text(encoding="utf-8"))
            path = root / record["module"]
            if path.exists():
                return _import(path), record["layout"]
        except (OSError, ValueError, KeyError):
            pass  # a damaged entry is rebuilt below
    source, layout = build()
    path = root / f"kernels_{source_hash(source)}.py"
    if not path.exists():
        _atomic_write(path, source)
    _atomic_write(entry, json.dumps({"module": path.name, "layout": layout, "key": structure_key}))
    return _import(path), layout


def load_kernels(
    structure_key: str,
    build: Callable[[], tuple[str, dict]],
    names: Sequence[str],
    *,
    lane_names: Sequence[str] = (),
) -> dict:
    """The kernels ``names`` (and lane kernels ``lane_names``) of :func:`load_or_build`'s module, wrapped,
    with the layout's entries.

    Lists of the (JSON) layout come back as tuples, so that the result can be passed as keywords to a
    frozen dataclass whose fields are the kernel names and the layout keys.
    """
    from .dop853 import Kernel

    module, layout = load_or_build(structure_key, build)
    fields = {name: Kernel(getattr(module, name)) for name in names}
    if lane_names:
        from .dop853_lanes import LaneKernel

        fields.update({name: LaneKernel(getattr(module, name)) for name in lane_names})
    fields.update({k: tuple(v) if isinstance(v, list) else v for k, v in layout.items()})
    return fields


class StructureHolder:
    """A value hashed and compared by a structure key only.

    Used as an argument of a ``functools.cache``-d builder, so that the cache is keyed by the structure
    of what is compiled (``key``), never by the identity of the objects that describe it (``value``).
    Calling the holder returns the value.
    """

    def __init__(self, key: str, value) -> None:
        self.key, self.value = key, value

    def __call__(self):
        return self.value

    def __hash__(self) -> int:
        return hash(self.key)

    def __eq__(self, other) -> bool:
        return isinstance(other, StructureHolder) and other.key == self.key
