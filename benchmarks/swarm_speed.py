"""Speed of one swarm tick: neighbour search + flocking rule + limits, for N agents.

    python benchmarks/swarm_speed.py                 # Olfati-Saber, 3D, N = 1e3, 1e4, 1e5
    python benchmarks/swarm_speed.py --agents 1000000 --rule vicsek --json

The agents are spread uniformly at the density of Olfati-Saber's α-lattice (3D: one
agent per d³/√2, about 10 neighbours within r = 1.2 d; 2D: one per (√3/2) d²), with
random velocities and a migration objective. Every case is called once to compile (or
load) the kernels, then timed ``--repeats`` times; the median and the fastest call are
reported. An agent-step is one agent's command computed once; at a 20 Hz swarm rate,
real time needs one call in at most 50 ms. A pairwise rule (Olfati-Saber) keeps its
Verlet lists between ticks: the step column reuses them (agents that do not move), the
"new lists" column builds them as a rebuild tick does. Numba uses all the cores it sees
(NUMBA_NUM_THREADS). The search and rule columns time those parts alone, on arrays
already in the controller's spatial order.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time

import numba
import numpy as np

from aeroswarm.swarm import (
    Objective,
    OlfatiSaber,
    Reynolds,
    SwarmController,
    Vasarhelyi,
    Vicsek,
    find_neighbors,
)
from aeroswarm.swarm.neighbors import sort_spatially
from aeroswarm.swarm.rule import SwarmContext

# Ranges near Olfati-Saber's r = 8.4 m, for the same ~10 neighbours: with SwarmLab's 150 m,
# some 58,000 agents would be in range of each at this density, capped to 10 or not.
RULES = {
    "olfati-saber": OlfatiSaber,
    "vasarhelyi": lambda: Vasarhelyi(neighbor_range=12.0),
    "vicsek": lambda: Vicsek(speed=5.0, radius=8.4),
    "reynolds": lambda: Reynolds(alignment_radius=8.4, cohesion_radius=8.4, separation_radius=7.0),
}
SWARM_PERIOD = 0.05  # s, a 20 Hz swarm stage


def _time(call, repeats: int) -> tuple[float, float]:
    call()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return statistics.median(times), min(times)


def bench(rule_name: str, n: int, dims: int, repeats: int) -> dict:
    rng = np.random.default_rng(0)
    side = (n * 7.0**3 / math.sqrt(2)) ** (1 / dims) if dims == 3 else math.sqrt(n * 42.4)
    positions = np.zeros((n, 3))
    positions[:, :dims] = rng.uniform(0.0, side, (n, dims))
    positions[:, 2] -= 50.0 if dims == 2 else side + 50.0
    velocities = rng.normal(0.0, 1.0, (n, 3))
    if dims == 2:
        velocities[:, 2] = 0.0
    rule = RULES[rule_name]()
    objective = Objective(migration_velocity=(3.0, 0.0, 0.0))

    def new_controller() -> SwarmController:
        return SwarmController(
            rule,
            dt=SWARM_PERIOD,
            dims=dims,
            speed_max=10.0,
            acceleration_max=10.0,
            objective=objective,
            rng=np.random.default_rng(1),
        )

    controller = new_controller()
    step, step_min = _time(lambda: controller.step(positions, velocities), repeats)
    rebuilt, _ = _time(lambda: new_controller().step(positions, velocities), repeats)
    order, sorted_positions = sort_spatially(positions, rule.neighbor_radius, dims)
    sorted_velocities = velocities[order]
    search, _ = _time(
        lambda: find_neighbors(
            sorted_positions, rule.neighbor_radius, max_neighbors=rule.max_neighbors, dims=dims
        ),
        repeats,
    )
    neighbors = find_neighbors(
        sorted_positions, rule.neighbor_radius, max_neighbors=rule.max_neighbors, dims=dims
    )
    context = SwarmContext(
        SWARM_PERIOD, dims=dims, objective=objective, rng=np.random.default_rng(2)
    )
    command, _ = _time(
        lambda: rule.command(sorted_positions, sorted_velocities, neighbors, context), repeats
    )
    return {
        "rule": rule_name,
        "agents": n,
        "dims": dims,
        "threads": numba.get_num_threads(),
        "neighbors_mean": float(neighbors.counts.mean()),
        "step_ms_median": 1e3 * step,
        "step_ms_min": 1e3 * step_min,
        "step_new_lists_ms": 1e3 * rebuilt,
        "search_ms": 1e3 * search,
        "rule_ms": 1e3 * command,
        "agent_steps_per_s": n / step,
        "real_time_at_20_hz": SWARM_PERIOD / step,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rule", choices=sorted(RULES), default="olfati-saber")
    parser.add_argument("--agents", type=int, nargs="+", default=[1_000, 10_000, 100_000])
    parser.add_argument("--dims", type=int, choices=(2, 3), default=3)
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--json", action="store_true", help="one JSON object per line")
    arguments = parser.parse_args()
    if not arguments.json:
        print(
            f"{'rule':<13}{'N':>9}  {'step ms (min)':>15}  {'new lists':>9}  {'search':>7}  "
            f"{'rule':>7}  "
            f"{'agent-steps/s':>14}  {'× real time @20 Hz':>19}"
        )
    for n in arguments.agents:
        row = bench(arguments.rule, n, arguments.dims, arguments.repeats)
        if arguments.json:
            print(json.dumps(row))
            continue
        step = f"{row['step_ms_median']:>7.2f} ({row['step_ms_min']:>5.2f})"
        parts = (
            f"{row['step_new_lists_ms']:>9.2f}  {row['search_ms']:>7.2f}  {row['rule_ms']:>7.2f}"
        )
        rates = f"{row['agent_steps_per_s']:>14,.0f}  {row['real_time_at_20_hz']:>19.1f}"
        print(f"{row['rule']:<13}{n:>9,}  {step}  {parts}  {rates}")


if __name__ == "__main__":
    main()
