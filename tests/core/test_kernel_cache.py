"""The kernel cache heals itself: a broken cache file is deleted and its kernel compiled
again; the folders of other versions are pruned once unused for a day."""

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from aeroswarm._kernel_cache import STALE_AFTER_S, prune_stale_caches

SCRIPT = """
from aeroswarm.core.kernel import kernel

@kernel
def scaled(x, k):
    return x * k

print(scaled(3.0, 2.0))
"""


def run_script(path: Path, cache: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    return subprocess.run(
        [sys.executable, str(path)], capture_output=True, text=True, env=env, timeout=300
    )


@pytest.mark.parametrize(
    ("suffix", "damage"),
    [(".nbi", lambda data: data[: len(data) // 2]), (".nbc", lambda data: b"garbage" * 50)],
    ids=["truncated index", "garbage data"],
)
def test_a_broken_cache_file_is_deleted_and_the_kernel_compiled_again(tmp_path, suffix, damage):
    script, cache = tmp_path / "script.py", tmp_path / "cache"
    script.write_text(SCRIPT)
    first = run_script(script, cache)
    assert first.returncode == 0 and first.stdout.strip() == "6.0", first.stderr
    (cached,) = cache.rglob(f"*{suffix}")
    cached.write_bytes(damage(cached.read_bytes()))

    healed = run_script(script, cache)
    assert healed.returncode == 0 and healed.stdout.strip() == "6.0", healed.stderr
    assert "Traceback" not in healed.stderr
    (line,) = healed.stderr.strip().splitlines()
    assert "kernel cache of scaled could not be loaded" in line and "compiling" in line

    again = run_script(script, cache)  # cached anew: loads without a word
    assert again.returncode == 0 and again.stdout.strip() == "6.0" and again.stderr == ""


def test_the_folders_of_other_versions_are_pruned_once_unused_for_a_day(tmp_path):
    current, recent, old = (tmp_path / f"kernels-{name}" for name in ("now", "recent", "old"))
    for folder in (current, recent, old):
        (folder / "sub").mkdir(parents=True)
        (folder / "sub" / "f.nbi").write_bytes(b"x")
    day_ago = time.time() - STALE_AFTER_S - 60
    os.utime(old, (day_ago, day_ago))
    os.utime(current, (day_ago, day_ago))  # the one in use is never pruned, and marked used
    other = tmp_path / "not-a-kernel-cache"
    other.mkdir()
    os.utime(other, (day_ago, day_ago))

    prune_stale_caches(current)

    assert current.exists() and recent.exists() and other.exists()
    assert not old.exists()
    assert time.time() - current.stat().st_mtime < 60
