"""A first run compiles in two processes: the vehicles' tick kernels in a second one.

A scenario's kernels compile one after the other as the first tick reaches them: the
stages' (a flock's neighbour search and rule, its metrics), then each group's tick
kernel, the largest (a quadcopter's autopilot, rotors and RK4 inlined: about half of a
first run). :class:`CompileAhead` starts, at the first kernel its process compiles,
``python -m aeroswarm.scenarios.compile_ahead``, which builds the same simulation from
the configuration and compiles each group's tick kernel, then the stages' kernels from
the last stage back, while the run compiles its stages from the first. Each kernel is
compiled under a lock shared by every process (``aeroswarm._kernel_cache``): whichever
process reaches a kernel first compiles it, the other waits for it (the "compiling"
status stays on) and loads it from the cache, so no kernel is compiled twice and the
two cores share the work. A run whose kernels are cached compiles nothing and starts
no second process.

The second process is a helper only: it writes nothing but the kernel cache, its
errors (a vehicle kind registered in the first process alone, say) end it quietly, and
the run ends it when it ends (it has finished long before, as a rule).
"""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
import sys

from numba.core import event

from aeroswarm.scenarios.schema import ScenarioConfig


class CompileAhead(event.Listener):
    """``with CompileAhead(config):`` around building and running ``config``: the first
    kernel compiled inside starts the second process (:data:`process`)."""

    def __init__(self, config: ScenarioConfig) -> None:
        self.config = config
        self.process: subprocess.Popen | None = None
        self._started = False

    def on_start(self, event: event.Event) -> None:
        if not self._started:
            self._started = True
            self.process = start([self.config])

    def on_end(self, event: event.Event) -> None:
        pass

    def __enter__(self) -> CompileAhead:
        event.register("numba:compile", self)
        return self

    def __exit__(self, *exc: object) -> None:
        event.unregister("numba:compile", self)
        stop(self.process)


def start(configs: list[ScenarioConfig]) -> subprocess.Popen | None:
    """Start the second process, which compiles the kernels of ``configs`` one after the
    other (:func:`compile_kernels`); None if it cannot."""
    text = json.dumps([config.model_dump(mode="json") for config in configs])
    try:
        process = subprocess.Popen(
            [sys.executable, "-m", "aeroswarm.scenarios.compile_ahead"],
            stdin=subprocess.PIPE,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            env={**os.environ, "PYTHONWARNINGS": "ignore"},
        )
        process.stdin.write(text.encode())
        process.stdin.close()
    except OSError:
        return None
    return process


def stop(process: subprocess.Popen | None) -> None:
    """End the second process if it still runs (its kernels are no longer needed)."""
    if process is None:
        return
    if process.poll() is None:
        process.terminate()  # a cache file is written whole or not at all
    with contextlib.suppress(subprocess.TimeoutExpired):
        process.wait(timeout=5)


def compile_kernels(config: ScenarioConfig) -> None:
    """Compile (or load) the kernels of ``config``'s simulation: each group's tick, then
    the stages from the last one back, each on its own (a stage that fails is skipped)."""
    from aeroswarm.scenarios.simulation import Simulation

    sim = Simulation.from_config(config, record=False)
    for group in sim.groups.values():
        with contextlib.suppress(Exception):
            group.advance(0, 1, sim.dt)
    for name in reversed(sim.stages):
        with contextlib.suppress(Exception):
            sim.stage(name)(sim)


def main() -> None:
    """The second process: a JSON list of configurations on stdin."""
    from aeroswarm.scenarios.loading import validate

    for data in json.loads(sys.stdin.read()):
        with contextlib.suppress(Exception):
            compile_kernels(validate(data))


if __name__ == "__main__":
    main()
