"""aeroswarm beside crazyflow: drone-steps per second, measured back to back in one run.

    python benchmarks/peers.py                    # N = 1, 100, 1,000, 10,000
    python benchmarks/peers.py --drones 1 10000 --rounds 3 --json

It installs nothing: crazyflow is measured when it is importable in the same
environment (``pip install crazyflow``); otherwise only aeroswarm's column is printed.
The two sides fly comparable set-ups: crazyflow's analytical model integrated at 500 Hz
with its state (position) controller at 100 Hz, 500 physics steps per call (its own
``step(n)``, a compiled loop); aeroswarm's 6-DOF quadcopter with RK4 at 500 Hz, its
velocity autopilot (outer loop 100 Hz, inner loop 500 Hz) and its default rotor lag
and drag, 500 physics steps per ``run(1.0)``. Both are compiled and warmed up first;
each round then times both sides alternately, and the best and the median of the
rounds are reported. A drone-step is one drone advanced by one physics step with its
controller in the loop.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from collections.abc import Callable

import numpy as np

os.environ.setdefault("SCIPY_ARRAY_API", "1")  # crazyflow refuses a SciPy imported without it

PHYSICS_HZ = 500
STEPS = 500  # per timed call: one simulated second


def aeroswarm_case(n: int) -> Callable[[], float]:
    """A call that advances ``n`` quadcopters by :data:`STEPS` steps; returns its seconds."""
    from aeroswarm.scenarios.simulation import Simulation

    sim = Simulation.from_scenario("controller", drones=n, record=False, plots=False)
    sim.run(0.1)  # compile or load the kernels

    def call() -> float:
        started = time.perf_counter()
        sim.run(STEPS / PHYSICS_HZ)
        return time.perf_counter() - started

    return call


def crazyflow_case(n: int) -> Callable[[], float] | None:
    """The same for crazyflow, or None when it is not installed."""
    try:
        import jax
        from crazyflow.sim import Sim
    except ImportError:
        return None
    sim = Sim(n_worlds=n, n_drones=1, control="state", freq=PHYSICS_HZ, state_freq=100,
              device="cpu")  # fmt: skip
    sim.reset()
    size = sim.data.controls.state.staged_cmd.shape[-1]  # 13 or 16 by version
    command = np.zeros((n, 1, size), dtype=np.float32)
    command[..., 2] = 1.0  # hold 1 m above the origin (position first)
    sim.state_control(command)
    for _ in range(2):  # it compiles twice: for the data reset() made, then for its own
        sim.step(STEPS)
        jax.block_until_ready(sim.data.states.pos)

    def call() -> float:
        started = time.perf_counter()
        sim.step(STEPS)
        jax.block_until_ready(sim.data.states.pos)
        return time.perf_counter() - started

    return call


def measure(n: int, rounds: int) -> dict:
    """Both sides at ``n`` drones: best and median drone-steps per second."""
    cases = {"aeroswarm": aeroswarm_case(n), "crazyflow": crazyflow_case(n)}
    seconds: dict[str, list[float]] = {name: [] for name, call in cases.items() if call}
    for _ in range(rounds):
        for name in seconds:  # alternately, so that a noisy moment hits both
            seconds[name].append(cases[name]())
    row: dict = {"drones": n}
    for name, walls in seconds.items():
        row[f"{name}_best"] = n * STEPS / min(walls)
        row[f"{name}_median"] = n * STEPS / statistics.median(walls)
    if "crazyflow" in seconds:
        row["ratio_median"] = row["aeroswarm_median"] / row["crazyflow_median"]
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--drones", type=int, nargs="+", default=[1, 100, 1_000, 10_000])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--json", action="store_true", help="print JSON rows")
    arguments = parser.parse_args()
    rows = [measure(n, arguments.rounds) for n in arguments.drones]
    if arguments.json:
        print(json.dumps(rows, indent=2))
        return
    print(f"{platform.processor() or platform.machine()}, {arguments.rounds} rounds, "
          "drone-steps per second (best / median)")  # fmt: skip
    for row in rows:
        line = (f"N = {row['drones']:>7,}  aeroswarm {row['aeroswarm_best']:>12,.0f} / "
                f"{row['aeroswarm_median']:>12,.0f}")  # fmt: skip
        if "crazyflow_best" in row:
            line += (f"   crazyflow {row['crazyflow_best']:>12,.0f} / "
                     f"{row['crazyflow_median']:>12,.0f}")  # fmt: skip
            line += f"   ratio {row['ratio_median']:.2f}×"
        else:
            line += "   crazyflow not installed (pip install crazyflow)"
        print(line)


if __name__ == "__main__":
    main()
