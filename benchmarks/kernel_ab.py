"""The fused tick of an earlier revision against this checkout's, in one process.

    python benchmarks/kernel_ab.py 92035de                 # N = 2,000, one thread
    NUMBA_NUM_THREADS=2 python benchmarks/kernel_ab.py 92035de --drones 100
    python benchmarks/kernel_ab.py 465b463 --vehicle fixed-wing

``aeroswarm bench`` on a shared machine varies by more than the few per cent a refactor
may cost, so this times the kernels themselves: the revision's ``src/aeroswarm`` is
copied (``git archive``) into a temporary folder as the package ``aeroswarm_then``, both
build the same scenario (``controller``, commands at 5 Hz, quadcopters or the
``--vehicle``) and, after 0.5 s of flight, ``group.advance`` runs ``--calls`` calls of
``--steps`` physics steps on each, interleaved, ``--rounds`` times. It prints the best
process time of each and their ratio (now / then; above 1: this checkout is slower), and
the median of the rounds' ratios (the two run in alternating order). The revision must
have ``aeroswarm.Simulation.from_scenario`` and a group with ``advance(first_step,
n_steps, dt)``."""

from __future__ import annotations

import argparse
import importlib
import io
import re
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
THEN = "aeroswarm_then"


def unpack_revision(revision: str, folder: Path) -> None:
    """``src/aeroswarm`` at ``revision`` as the package ``aeroswarm_then`` in ``folder``."""
    archive = subprocess.run(
        ["git", "-C", str(ROOT), "archive", revision, "src/aeroswarm"],
        check=True, capture_output=True,
    ).stdout  # fmt: skip
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(folder, filter="data")
    package = folder / THEN
    (folder / "src" / "aeroswarm").rename(package)
    for path in package.rglob("*.py"):
        text = path.read_text()
        path.write_text(re.sub(r"\baeroswarm(?=[.\s])", THEN, text))


def best_time(group, first_step: int, calls: int, steps: int, dt: float) -> float:
    start = time.process_time()
    for call in range(calls):
        group.advance(first_step + call * steps, steps, dt)
    return time.process_time() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("revision", help="the git revision to compare with (e.g. 92035de)")
    parser.add_argument("--drones", type=int, default=2000)
    parser.add_argument("--calls", type=int, default=10)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--vehicle", default="quadcopter", help="the kind flown (fixed-wing…)")
    arguments = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        unpack_revision(arguments.revision, Path(folder))
        sys.path.insert(0, folder)
        packages = {
            "then": importlib.import_module(THEN),
            "now": importlib.import_module("aeroswarm"),
        }
        groups = {}
        for label, package in packages.items():
            sim = package.Simulation.from_scenario(
                "controller", drones=arguments.drones, record=False, plots=False,
                rates={"command_hz": 5.0}, vehicle=arguments.vehicle,
            )  # fmt: skip
            sim.run(0.5)
            groups[label] = sim.group
        dt, first = 0.002, 1000
        times: dict[str, list[float]] = {"then": [], "now": []}
        labels = list(groups)
        for round_ in range(arguments.rounds + 1):  # the first round warms up
            # Alternate which runs first: the second of a pair runs on a warmer cache.
            for label in labels if round_ % 2 else labels[::-1]:
                elapsed = best_time(groups[label], first, arguments.calls, arguments.steps, dt)
                if round_:
                    times[label].append(elapsed)
        then, now = min(times["then"]), min(times["now"])
        ratios = sorted(b / a for a, b in zip(times["then"], times["now"], strict=True))
        drone_steps = arguments.drones * arguments.calls * arguments.steps
        print(f"N = {arguments.drones}: {arguments.revision} {then:.4f} s "
              f"({drone_steps / then:,.0f} drone-steps/s), now {now:.4f} s "
              f"({drone_steps / now:,.0f}), now/then {now / then:.3f} (best), "
              f"{ratios[len(ratios) // 2]:.3f} (median of the rounds)")  # fmt: skip


if __name__ == "__main__":
    main()
