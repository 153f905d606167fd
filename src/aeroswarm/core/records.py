"""Named tuples of arrays that are views of one record array (:mod:`aeroswarm.core.kernel`, rule 5).

An autopilot keeps what its kernel step reads and writes at every physics step in a
record array, one record per drone, and hands the step drone ``i``'s record; Python
(stages, the recorder, the GUI) sees the same memory as a named tuple of (N,) or (N, k)
arrays, the record array's fields.
"""

from __future__ import annotations

import numpy as np


def record_views(kind: type, dtype: np.dtype, n: int, fill: float = 0.0):
    """A named tuple ``kind`` of views of a new record array (``n`` records of ``dtype``,
    every field ``fill``): the Python side sees arrays, a kernel one record per drone."""
    records = np.zeros(n, dtype=dtype)
    for name in dtype.names:
        if records[name].dtype.kind == "f":
            records[name] = fill
    return kind(*(records[name] for name in kind._fields))


def records_of(views) -> np.ndarray:
    """The record array behind a named tuple made by :func:`record_views`."""
    return views[0].base
