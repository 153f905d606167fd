"""The one decorator every Numba kernel uses.

``@kernel`` is ``numba.njit`` with on-disk caching and NumPy's error model (a division
by zero gives inf or NaN, which the vehicles turn into a "diverged" status, instead of
raising inside a parallel loop). Kernels release the GIL, so the GUI's view thread
(or any other Python thread) runs on another core while the simulation steps. Use
``@kernel(inline="always")`` for small hot helpers (Numba's call convention is costly
with array arguments) and ``@kernel(parallel=True)`` for loops over drones.
"""

from __future__ import annotations

import functools
import types
from collections.abc import Callable

from numba import njit

kernel = functools.partial(njit, cache=True, error_model="numpy", nogil=True)


def serial_and_parallel(loop: Callable) -> tuple[Callable, Callable]:
    """Compile a loop over drones written with ``prange`` twice: serially and in parallel.

    Small groups take the serial version (no thread start-up per call), large ones the
    parallel one. The parallel twin is a copy of the function under another name, so
    that the two never share an entry in Numba's on-disk cache.
    """
    twin = types.FunctionType(
        loop.__code__, loop.__globals__, f"{loop.__name__}_parallel", loop.__defaults__
    )
    twin.__qualname__ = f"{loop.__qualname__}_parallel"
    return kernel(loop), kernel(parallel=True)(twin)
