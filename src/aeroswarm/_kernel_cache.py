"""Where Numba keeps the compiled kernels: a folder keyed by a hash of this package's sources.

Numba's own cache notices when the file of a kernel changes, not when a kernel it
calls (in another module) changes, so after editing, say, the autopilot, the fused
quadcopter kernel would silently stay stale. Keying the cache folder on the hash of
every source file makes any edit recompile, and a new version never meets an old
cache. ``NUMBA_CACHE_DIR``, when set, is respected.

The folders of other versions are deleted once unused for :data:`STALE_AFTER_S` (a
day: two checkouts used in turn keep theirs); a cache file that fails to load is
deleted and its kernel compiled again (``core.kernel.SelfHealingCache``). A kernel that
misses the cache is compiled under a lock file next to its cache files, so that two
processes never compile the same kernel at once: the second one waits and loads what
the first one cached (:func:`claim_compilation`).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import time
from collections.abc import Callable
from pathlib import Path

try:
    import fcntl
except ImportError:  # Windows: kernels compile without the lock between processes
    fcntl = None

STALE_AFTER_S = 86400.0


def source_hash(package_dir: Path) -> str:
    digest = hashlib.sha1()
    for path in sorted(package_dir.rglob("*.py")):
        digest.update(path.relative_to(package_dir).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def configure_kernel_cache() -> None:
    """Point Numba's cache at ``<user cache>/aeroswarm/kernels-<source hash>``."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    import numba

    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "aeroswarm"
    folder = base / f"kernels-{source_hash(Path(__file__).parent)}"
    numba.config.CACHE_DIR = str(folder)
    prune_stale_caches(folder)


def prune_stale_caches(current: Path) -> None:
    """Mark ``current`` as used now and delete its siblings unused for a day."""
    with contextlib.suppress(OSError):
        current.mkdir(parents=True, exist_ok=True)
        os.utime(current)
    for folder in current.parent.glob("kernels-*"):
        with contextlib.suppress(OSError):
            if folder != current and time.time() - folder.stat().st_mtime > STALE_AFTER_S:
                shutil.rmtree(folder, ignore_errors=True)


COMPILE_WAIT_S = 600.0
"""How long a process waits for another one compiling the same kernel before compiling
it itself (the other may hang; a process that dies releases its lock at once)."""

_held: dict[str, int] = {}  # lock file → descriptor, for the kernels this process compiles


def claim_compilation(
    cache_path: str, filename_base: str, on_wait: Callable[[], contextlib.AbstractContextManager]
) -> bool:
    """Called when a kernel missed the cache: take the kernel's compile lock, waiting (in
    the context ``on_wait()`` returns) while another process holds it. True once this
    process holds the lock: it then loads the kernel (which the other process may have
    cached meanwhile) or compiles it, and calls :func:`release_compilation`. False
    without a lock (no ``fcntl``, a cache folder it cannot write): compile as usual.

    Processes that need the same kernels (the two processes of a first ``aeroswarm
    run``, test workers) so compile each kernel once. A kernel compiles the kernels it
    calls while holding its own lock, and calls form no cycle, so no two processes wait
    for each other.
    """
    path = os.path.join(cache_path, f"{filename_base}.lock")
    if path in _held:
        return True
    if fcntl is None:
        return False
    try:
        os.makedirs(cache_path, exist_ok=True)
        descriptor = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError:
        return False
    if not _try_lock(descriptor):
        deadline = time.monotonic() + COMPILE_WAIT_S
        with on_wait():
            while not _try_lock(descriptor) and time.monotonic() < deadline:
                time.sleep(0.05)
    _held[path] = descriptor  # locked, or waited for in vain: this process compiles it
    return True


def _try_lock(descriptor: int) -> bool:
    try:
        fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    return True


def release_compilation(cache_path: str, filename_base: str) -> None:
    """Release the lock :func:`claim_compilation` took, if this process holds it."""
    descriptor = _held.pop(os.path.join(cache_path, f"{filename_base}.lock"), None)
    if descriptor is not None:
        os.close(descriptor)  # closing the descriptor releases its lock
