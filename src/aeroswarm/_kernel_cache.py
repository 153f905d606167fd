"""Where Numba keeps the compiled kernels: a folder keyed by a hash of this package's sources.

Numba's own cache notices when the file of a kernel changes, not when a kernel it
calls (in another module) changes, so after editing, say, the autopilot, the fused
quadcopter kernel would silently stay stale. Keying the cache folder on the hash of
every source file makes any edit recompile, and a new version never meets an old
cache. ``NUMBA_CACHE_DIR``, when set, is respected.

The folders of other versions are deleted once unused for :data:`STALE_AFTER_S` (a
day: two checkouts used in turn keep theirs); a cache file that fails to load is
deleted and its kernel compiled again (``core.kernel.SelfHealingCache``).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import time
from pathlib import Path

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
