"""The one decorator every Numba kernel uses, the one serial/parallel dispatcher, and the
rule at the boundary between Python and the kernels.

``@kernel`` is ``numba.njit`` with on-disk caching and NumPy's error model (a division
by zero gives inf or NaN, which the vehicles turn into a "diverged" status, instead of
raising inside a parallel loop). Kernels release the GIL, so the GUI's view thread
(or any other Python thread) runs on another core while the simulation steps. Use
``@kernel(inline="always")`` for small hot helpers (Numba's call convention is costly
with array arguments).

**The kernel boundary** (measured by ``python benchmarks/kernel_boundary.py``, and
explained in ``docs/architecture.md``):

1. Arrays cross from Python as plain arrays, flat tuples of arrays and NumPy record
   arrays (one record per drone: ``group.physics``, ``group.gains``…), never as named
   tuples: Numba unboxes a named tuple of arrays more than twice as slowly as a plain
   one, which a single drone's tick of a few microseconds would feel. A tuple that
   reaches a ``prange`` loop is flat: Numba's parallel loops refuse a tuple in a tuple
   (a controller hands its command, states and settings as one flat tuple of arrays).
2. The body of a ``prange`` loop hands the arrays it writes to a helper either one by
   one (the helper may then be inlined: the point-mass kernels) or in tuples to a
   per-drone function compiled on its own (``@kernel`` without ``inline``: the 6-DOF
   kernels, which rebuild their named tuples there). An inlined helper that writes
   through arrays taken out of a tuple, named or plain, loses writes (Numba 0.68
   privatises the tuple per thread).
3. Every loop over drones is written once with ``prange`` and compiled twice by
   :func:`drone_loop`, which picks the serial or the parallel twin by the number of
   items, ``parallel_from``: starting and joining the threads costs microseconds, so
   the parallel twin pays once the loop's serial time is well above that. Loops whose items cost
   microseconds (a 6-DOF drone's tick with its autopilot) use
   :data:`PARALLEL_FROM_HEAVY`; loops of cheap items (a point-mass step, a geometry
   query, a filter update) :data:`PARALLEL_FROM_LIGHT`.
4. Below the per-drone function, hot helpers take scalars and records and return
   scalars; the function that owns the arrays reads and writes them: every array
   handed to a helper (inlined or not, alone or in a tuple) costs a reference-count
   increment and decrement per call.
5. What an autopilot's step reads and writes at every physics step (command,
   set-points, integrators) lives in record arrays, one record per drone, and its bind
   hands the step drone ``i``'s records: a record has no reference count, while every
   array unpacked in the step costs one at every step (a step with 24 arrays in its
   bound tuple spent more than half its time on them). Python sees the records'
   fields as arrays (views). Work space is indexed, not sliced.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import inspect
import logging
import re
import time
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any

from numba import njit
from numba.core import event
from numba.core.caching import FunctionCache

from aeroswarm._kernel_cache import claim_compilation, configure_kernel_cache, release_compilation
from aeroswarm.core.compile_speed import speed_up_compilation

configure_kernel_cache()  # before the first kernel: every kernel is made by `kernel` below

_log = logging.getLogger("aeroswarm")


class SelfHealingCache(FunctionCache):
    """Numba's on-disk cache of a kernel, which deletes a file it cannot load (truncated,
    garbage, written by a crashed process) so that the kernel is compiled and cached anew,
    and which compiles a kernel missing from the cache under a lock shared by every
    process (:func:`aeroswarm._kernel_cache.claim_compilation`): a process that needs a
    kernel another one is compiling waits for it (a compilation, for :class:`CompileWatch`)
    and loads it."""

    def load_overload(self, sig, target_context):
        loaded = self._load_or_heal(sig, target_context)
        if loaded is not None:
            return loaded
        if claim_compilation(self.cache_path, self._impl.filename_base, self._waiting):
            loaded = self._load_or_heal(sig, target_context)  # cached by the one we waited for
            if loaded is not None:
                release_compilation(self.cache_path, self._impl.filename_base)
                return loaded
        speed_up_compilation()
        return None

    def save_overload(self, sig, data):
        try:
            super().save_overload(sig, data)
        finally:
            self.release()

    def release(self) -> None:
        """Release this kernel's compile lock (once cached, or when its compilation failed)."""
        release_compilation(self.cache_path, self._impl.filename_base)

    def _waiting(self) -> contextlib.AbstractContextManager:
        return event.trigger_event(WAITING, data={"py_func": self._py_func})

    def _load_or_heal(self, sig, target_context):
        try:
            return super().load_overload(sig, target_context)
        except Exception as error:
            for path in Path(self.cache_path).glob(f"{self._impl.filename_base}.*"):
                if path.suffix != ".lock":
                    path.unlink(missing_ok=True)
            _log.warning(
                "aeroswarm: the kernel cache of %s could not be loaded (%s: %s); "
                "deleted it, compiling the kernel again",
                self._py_func.__qualname__, type(error).__name__, error,
            )  # fmt: skip
            return None


WAITING = "aeroswarm:compile-wait"
"""The Numba event of a process waiting for another one that compiles a kernel it needs."""


class _ReleaseOnFailure(event.Listener):
    """Releases the compile lock of a kernel whose compilation raised (a typing error)."""

    def on_start(self, event: event.Event) -> None:
        pass

    def on_end(self, event: event.Event) -> None:
        # A compilation that succeeded added its overload (and is cached right after);
        # Numba 0.68's ``Event.is_failed`` says the opposite of its name, so not asked.
        dispatcher = event.data["dispatcher"]
        cache = getattr(dispatcher, "_cache", None)
        if (
            isinstance(cache, SelfHealingCache)
            and tuple(event.data["args"]) not in dispatcher.overloads
        ):
            cache.release()


event.register("numba:compile", _ReleaseOnFailure())


class CompileWatch(event.Listener):
    """``with CompileWatch() as watch:`` counts the seconds Numba spends compiling
    kernels (``watch.seconds``; loading one from the cache is not compiling, waiting for
    another process that compiles it is) and calls
    ``on_change(True)`` when a compilation starts, ``on_change(False)`` when it ends."""

    def __init__(self, on_change: Callable[[bool], None] | None = None) -> None:
        self.seconds = 0.0
        self._on_change = on_change
        self._depth = 0  # a kernel compiles the kernels it calls inside its own compilation
        self._started = 0.0

    @property
    def compiling(self) -> bool:
        """Whether Numba is compiling a kernel now."""
        return self._depth > 0

    def on_start(self, event: event.Event) -> None:
        self._depth += 1
        if self._depth == 1:
            self._started = time.perf_counter()
            if self._on_change is not None:
                self._on_change(True)

    def on_end(self, event: event.Event) -> None:
        self._depth -= 1
        if self._depth == 0:
            self.seconds += time.perf_counter() - self._started
            if self._on_change is not None:
                self._on_change(False)

    def __enter__(self) -> CompileWatch:
        event.register("numba:compile", self)
        event.register(WAITING, self)
        return self

    def __exit__(self, *exc: object) -> None:
        event.unregister("numba:compile", self)
        event.unregister(WAITING, self)


def kernel(function: Callable | None = None, **options: Any) -> Any:
    """``numba.njit`` with on-disk caching (a :class:`SelfHealingCache`), NumPy's error
    model and the GIL released; ``@kernel`` or ``@kernel(inline="always", …)``."""
    if function is None:
        return functools.partial(kernel, **options)
    options = {"error_model": "numpy", "nogil": True, **options}
    dispatcher = njit(**options)(function)
    dispatcher._cache = SelfHealingCache(dispatcher.py_func)  # what cache=True installs
    return dispatcher


PARALLEL_FROM_HEAVY = 64
"""Items per call from which a loop of microsecond items (6-DOF ticks) runs in parallel."""

PARALLEL_FROM_LIGHT = 2048
"""Items per call from which a loop of cheap items (tens of nanoseconds) runs in parallel."""


def twin(function: Callable, suffix: str, **bindings: Any) -> types.FunctionType:
    """A copy of ``function`` named ``<name>_<suffix>`` whose global names ``bindings``
    refer to other objects (a per-drone function, a controller's step…).

    Numba caches a compiled function under its qualified name and resolves its globals
    at compile time, so each copy is compiled and cached on its own: this is how one
    loop serves several controllers, and how a loop gets its parallel twin.
    """
    namespace = {**function.__globals__, **bindings} if bindings else function.__globals__
    copy = types.FunctionType(
        function.__code__, namespace, f"{function.__name__}_{suffix}", function.__defaults__
    )
    copy.__qualname__ = f"{function.__qualname__}_{suffix}"
    copy.__doc__ = function.__doc__
    return copy


def kernel_name(function: Callable, *more: Callable) -> str:
    """A name for the copies :func:`twin` makes with ``function`` (and the functions in
    ``more``; Numba functions or Python ones) bound in them: the first one's module and
    name, and a hash of every one's name and source file, so that two sets of functions
    never share a cache entry and an edit of a file (a controller of your own, say)
    compiles anew."""
    digest = hashlib.sha1()
    for each in (function, *more):
        python = getattr(each, "py_func", each)
        try:
            source = Path(inspect.getsourcefile(python) or "").read_bytes()
        except (OSError, TypeError):  # defined interactively: its bytecode stands for it
            source = python.__code__.co_code
        digest.update(f"{python.__module__}.{python.__qualname__}".encode() + source)
    python = getattr(function, "py_func", function)
    name = f"{python.__module__}_{python.__qualname__}_{digest.hexdigest()[:8]}"
    return re.sub(r"\W", "_", name)


class DroneLoop:
    """A loop over drones (or agents, points…) compiled serially and in parallel.

    ``loop(count, *arguments)`` runs the parallel twin when ``count ≥ parallel_from``,
    else the serial one, and returns what the loop returns.
    """

    def __init__(self, loop: Callable, parallel_from: int) -> None:
        if parallel_from < 1:
            raise ValueError(f"parallel_from: must be ≥ 1 (got {parallel_from})")
        self.parallel_from = parallel_from
        self.serial = kernel(loop)
        self.parallel = kernel(parallel=True)(twin(loop, "parallel"))
        functools.update_wrapper(self, loop)

    def __call__(self, count: int, *arguments: Any) -> Any:
        run = self.parallel if count >= self.parallel_from else self.serial
        return run(*arguments)


def drone_loop(parallel_from: int = PARALLEL_FROM_LIGHT) -> Callable[[Callable], DroneLoop]:
    """Decorator: a loop written with ``prange``, as a :class:`DroneLoop`::

    @drone_loop(PARALLEL_FROM_HEAVY)
    def _advance_all(state, …):
        for i in prange(n): …

    _advance_all(group.n, state, …)
    """
    return functools.partial(DroneLoop, parallel_from=parallel_from)
