"""A first run's compilation: processes that need the same kernel compile it once (the
others wait for it, with the compiling status on, and load it); the changes to Numba's
compiler keep what the kernels compute; a run that compiles starts its helper process
once, a run that compiles nothing starts none."""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numba
import numpy as np
import pytest

from aeroswarm.core.kernel import CompileWatch, kernel
from aeroswarm.scenarios import compile_ahead
from aeroswarm.scenarios.compile_ahead import CompileAhead
from aeroswarm.scenarios.loading import load_scenario

SCRIPT = textwrap.dedent(
    """
    import sys, time
    from pathlib import Path
    from aeroswarm.core.kernel import CompileWatch, kernel

    @kernel(inline="always")
    def _term(x, k):
        y = 0.0
        for j in range(k):
            y += (x + j) ** 2 if j % 2 else -(x - j)
        return y

    @kernel
    def total(x):
        return _term(x, 3) + _term(x, 5) + _term(x, 7) + _term(x, 11)

    folder, me, other = Path(sys.argv[1]), sys.argv[2], sys.argv[3]
    (folder / me).touch()
    while not (folder / other).exists():  # start compiling together
        time.sleep(0.002)
    with CompileWatch() as watch:
        value = total(2.0)
    print(value, total.stats.cache_misses.get(next(iter(total.signatures)), 0), watch.seconds)
    """
)


def test_two_processes_that_need_a_kernel_compile_it_once(tmp_path):
    script = tmp_path / "script.py"
    script.write_text(SCRIPT)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    processes = [
        subprocess.Popen(
            [sys.executable, str(script), str(tmp_path), me, other],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
        )
        for me, other in (("a", "b"), ("b", "a"))
    ]
    results = []
    for process in processes:
        out, err = process.communicate(timeout=300)
        assert process.returncode == 0, err
        value, misses, seconds = out.split()
        results.append((float(value), int(misses), float(seconds)))
    expected = sum(
        sum((2.0 + j) ** 2 if j % 2 else -(2.0 - j) for j in range(k)) for k in (3, 5, 7, 11)
    )
    assert [value for value, _, _ in results] == [pytest.approx(expected)] * 2
    assert sorted(misses for _, misses, _ in results) == [0, 1]  # compiled once, loaded once
    assert all(seconds > 0 for _, _, seconds in results)  # the waiting one showed "compiling"


def test_a_slice_assignment_of_the_wrong_shape_still_raises():  # its message is Numba's short one
    @kernel
    def assign(a, b):
        a[1:4] = b
        return a

    assert assign(np.zeros(5), np.ones(3)).tolist() == [0.0, 1.0, 1.0, 1.0, 0.0]
    with pytest.raises(ValueError, match="cannot assign slice"):
        assign(np.zeros(5), np.ones(2))


def test_a_run_that_compiles_starts_the_helper_process_once(monkeypatch):
    started = []
    monkeypatch.setattr(compile_ahead, "start", lambda configs: started.extend(configs))
    config = load_scenario("flocking")

    with CompileAhead(config):
        pass  # nothing compiled (every kernel cached): no second process
    assert started == []

    fresh = numba.njit(lambda x: x + 1.0)  # not cached: compiles here
    other = numba.njit(lambda x: x * 2.0)
    with CompileAhead(config), CompileWatch() as watch:
        assert fresh(1.0) == 2.0 and other(1.0) == 2.0
    assert watch.seconds > 0 and started == [config]


@pytest.mark.slow  # compiles a flock's kernels when no test before it has
def test_the_helper_process_compiles_a_scenario_from_its_configuration():
    config = load_scenario("flocking", sets=["drones=3", "duration=0.1"])
    result = subprocess.run(
        [sys.executable, "-m", "aeroswarm.scenarios.compile_ahead"],
        input=json.dumps([config.model_dump(mode="json")]),
        capture_output=True,
        text=True,
        timeout=600,
        cwd=Path(__file__).parent,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout == ""
