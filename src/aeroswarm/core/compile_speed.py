"""Two changes to how Numba (0.68) compiles, which make a first run several times faster
without changing a compiled kernel's code; :func:`speed_up_compilation` applies them
once, when the first kernel misses the cache (``core.kernel.SelfHealingCache``).

1. **Inlining copies a function's IR once, not once per block.** ``inline="always"``
   copies the callee's IR block by block, each block with a fresh ``copy.deepcopy``
   memo, so every block copies the function's scope: all its variables. A function of
   B blocks and V variables costs B·V copies at every call site it is inlined into,
   which made the quadcopter's tick kernel (the autopilot, the rotor model and four
   RK4 stages inlined) spend most of a minute in ``deepcopy``. The blocks of one
   inlining share one memo here: the copy is the one ``deepcopy`` of all the blocks
   together would make (one scope, as in the function), in a fraction of the time.
2. **A slice assignment's shape error has a fixed message.** Numba formats both shapes
   of a failed ``a[i:j] = b`` into its message with string code that each process
   compiles with its first such kernel: 10-20 s of a first run. Numba's generic
   target's message ("cannot assign slice from input of different size") compiles
   in well under a second.

Both reach into Numba's internals, so they apply only to the Numba minor versions they
were checked against (:data:`CHECKED_NUMBA`, the golden runs passing with them on),
and either is left out when the internals differ from what it expects.
"""

from __future__ import annotations

import copy
import functools
import threading
from typing import Any

CHECKED_NUMBA = ("0.68",)
"""Numba versions (major.minor) these changes were checked with; any other compiles as is."""

_inlining = threading.local()  # .memos: scope id → deepcopy memo, inside one inlining


class _SharedMemoCopy:
    """Stands for the ``copy`` module in Numba's inliner: deep copies of the blocks of
    one inlining (one scope) share a memo."""

    def __getattr__(self, name: str) -> Any:
        return getattr(copy, name)

    @staticmethod
    def deepcopy(value: Any, memo: dict | None = None) -> Any:
        from numba.core import ir

        memos = getattr(_inlining, "memos", None)
        if memo is None and memos is not None and isinstance(value, ir.Block):
            memo = memos.setdefault(id(value.scope), {})
        return copy.deepcopy(value, memo)


def _share_inline_copies() -> None:
    from numba.core import inline_closurecall

    worker = inline_closurecall.InlineWorker
    if inline_closurecall.copy is not copy or not hasattr(worker, "inline_ir"):
        return
    inline_ir = worker.inline_ir

    @functools.wraps(inline_ir)
    def inline_ir_sharing(self: Any, *arguments: Any, **options: Any) -> Any:
        outer = getattr(_inlining, "memos", None)
        _inlining.memos = {}
        try:
            return inline_ir(self, *arguments, **options)
        finally:
            _inlining.memos = outer

    inline_closurecall.copy = _SharedMemoCopy()
    worker.inline_ir = inline_ir_sharing


def _cheap_shape_errors() -> None:
    from numba.core.registry import cpu_target
    from numba.np import arrayobj

    typing = cpu_target.typing_context
    typing.refresh()
    function = typing.resolve_value_type(arrayobj.raise_with_shape_context)
    for template in function.templates:
        if template._overload_func is arrayobj.ol_raise_with_shape_context_cpu:
            template._overload_func = staticmethod(arrayobj.ol_raise_with_shape_context_generic)


@functools.cache
def speed_up_compilation() -> None:
    """Apply both changes (once per process; before the first compilation)."""
    import numba

    if ".".join(numba.__version__.split(".")[:2]) not in CHECKED_NUMBA:
        return
    for change in (_share_inline_copies, _cheap_shape_errors):
        try:
            change()
        except (AttributeError, ImportError, TypeError):  # another Numba: left as it is
            continue
