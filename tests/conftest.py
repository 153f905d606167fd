"""Shared helpers: quadcopter groups and controller runs without any I/O; and a guard
that the suite writes nothing into the repository."""

from __future__ import annotations

import contextlib
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

from aeroswarm.control.autopilots import flown_group
from aeroswarm.vehicles.quadcopter.group import QuadcopterGroup

PRESETS = ("swarmlab", "crazyflie")


def make_group(
    preset: str = "swarmlab",
    n: int = 1,
    mode: str = "velocity",
    altitude: float = 20.0,
    parameters=None,
    **setup,
) -> QuadcopterGroup:
    """A hovering group of ``n`` drones of a preset (or of ``parameters``) flown by the
    autopilot ``mode``, spaced 5 m apart at ``altitude``."""
    sections = {"quadcopter": parameters} if parameters is not None else {}
    group = flown_group("quadcopter", n, autopilot=mode, preset=preset, sections=sections, **setup)
    positions = np.zeros((n, 3))
    positions[:, 1] = 5.0 * np.arange(n)
    positions[:, 2] = -altitude
    group.place(positions)
    return group


def fly(group: QuadcopterGroup, seconds: float, dt: float = 0.002, tick: int = 10):
    """Advance ``group`` for ``seconds``; returns time (T,) and positions (T, N, 3) per tick."""
    times, positions = [0.0], [group.position_ned.copy()]
    step = 0
    for _ in range(round(seconds / (dt * tick))):
        group.advance(step, tick, dt)
        step += tick
        times.append(step * dt)
        positions.append(group.position_ned.copy())
    return np.array(times), np.array(positions)


@pytest.fixture(params=PRESETS)
def preset(request) -> str:
    return request.param


REPOSITORY = Path(__file__).resolve().parents[1]


# What Python and pytest themselves leave behind, not the tests.
_INTERPRETER_LITTER = ("__pycache__/", ".pytest_cache/")


def _git_status(*flags: str) -> list[str]:
    return subprocess.run(
        ["git", "status", "--porcelain", *flags],
        cwd=REPOSITORY,
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    ).stdout.splitlines()


def _tree_status() -> set[str] | None:
    """What ``git status`` lists in the repository: every changed or new file, and the
    ignored files and folders (a run folder, a cache); None outside a git checkout."""
    try:
        listed = _git_status("--untracked-files=all") + _git_status("--ignored")
    except (OSError, subprocess.SubprocessError):
        return None
    return {line for line in listed if not line.endswith(_INTERPRETER_LITTER)}


def pytest_configure(config: pytest.Config) -> None:
    """Hypothesis keeps its caches in a temporary folder, not in the repository."""
    with contextlib.suppress(ImportError):
        from hypothesis.configuration import set_hypothesis_home_dir

        set_hypothesis_home_dir(tempfile.mkdtemp(prefix="aeroswarm-hypothesis-"))


def pytest_sessionstart(session: pytest.Session) -> None:
    session.config.stash[_TREE] = _tree_status()


# What the slowest first tests compile (a flock, the controller scenario with the default,
# LQR and fixed-wing autopilots), compiled in a second process while the first tests run:
# every kernel compiles once, in whichever process reaches it first (the other waits).
WARM_UP = (("flocking", []), ("controller", []), ("controller", ["autopilot=lqr"]),
           ("controller", ["vehicle=fixed-wing"]))  # fmt: skip
WARM_UP_FROM_TESTS = 200  # a run of fewer tests compiles only what it needs


def pytest_collection_finish(session: pytest.Session) -> None:
    """Start compiling the kernels of :data:`WARM_UP` in a second process, for a long run."""
    if len(session.items) < WARM_UP_FROM_TESTS:
        return
    from aeroswarm.scenarios.compile_ahead import start
    from aeroswarm.scenarios.loading import load_scenario

    configs = [load_scenario(name, sets=sets) for name, sets in WARM_UP]
    session.config.stash[_WARMER] = start(configs)


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    """Fail the run if the tests changed the working tree, ignored files included."""
    from aeroswarm.scenarios.compile_ahead import stop

    stop(session.config.stash.get(_WARMER, None))
    before, after = session.config.stash.get(_TREE, None), _tree_status()
    if before is None or after is None or after == before:
        return
    changed = sorted(after ^ before)
    print(f"\nthe tests changed the repository's working tree: {changed[:10]}")
    session.exitstatus = pytest.ExitCode.TESTS_FAILED


_TREE = pytest.StashKey[set[str] | None]()
_WARMER = pytest.StashKey[subprocess.Popen | None]()
