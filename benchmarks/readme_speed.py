"""Rewrite the README's speed table from ``aeroswarm bench``, best of several runs.

    python benchmarks/readme_speed.py              # three runs, then README.md rewritten
    python benchmarks/readme_speed.py --runs 1 --print   # the block only, README untouched

Each run is a new ``aeroswarm bench --json`` process (so that its start-up case is a
real one); a case's best run is the one with the most drone-steps per second (the
start-up case: the shortest). The README's block between ``<!-- bench:start -->`` and
``<!-- bench:end -->`` is replaced by the date, the machine, the table and the start-up
time, so that no measured number in the README is typed by hand.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import json
import os
import platform
import re
import subprocess
import sys
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"
START, END = "<!-- bench:start -->", "<!-- bench:end -->"


def bench_once() -> list[dict]:
    """One ``aeroswarm bench --json`` in a new process."""
    command = [sys.executable, "-m", "aeroswarm", "bench", "--json"]
    return json.loads(subprocess.run(command, check=True, capture_output=True, text=True).stdout)


def best_of(runs: list[list[dict]]) -> list[dict]:
    """Per case (in the bench's order), the run with the most drone-steps per second or,
    for a case without them, the shortest wall time."""

    def score(row: dict) -> float:
        steps = row["drone_steps_per_s"]
        return steps if steps is not None else -row["wall_s"]

    return [max(rows, key=score) for rows in zip(*runs, strict=True)]


def machine() -> str:
    """The processor, cores and memory of this machine, in words."""
    model = platform.processor() or platform.machine()
    with contextlib.suppress(OSError, AttributeError, ValueError):
        text = Path("/proc/cpuinfo").read_text()
        model = re.search(r"model name\s*:\s*(.+)", text).group(1).strip()
    memory = ""
    with contextlib.suppress(OSError, AttributeError, ValueError):
        kib = int(re.search(r"MemTotal:\s*(\d+)", Path("/proc/meminfo").read_text()).group(1))
        memory = f", {kib / 2**20:.0f} GiB"
    return f"{model}, {os.cpu_count()} cores{memory}"


def block(rows: list[dict], runs: int) -> str:
    """The README's speed block for the best ``rows`` of ``runs`` runs."""
    table = ["| case | N | drone-steps/s | real-time factor |", "|---|---:|---:|---:|"]
    startup = None
    for row in rows:
        if row["drone_steps_per_s"] is None:
            startup = row
            continue
        table.append(f"| {row['case']} | {row['n']:,} | {row['drone_steps_per_s']:,.0f} | "
                     f"{row['real_time_factor']:,.1f}× |")  # fmt: skip
    date = datetime.date.today().isoformat()
    lines = [
        START,
        f"`aeroswarm bench` on {machine()}, {date}, best of {runs} runs",
        "(`python benchmarks/readme_speed.py` rewrites this block):",
        "",
        *table,
    ]
    if startup is not None:
        lines += ["", f"Start-up ({startup['case']}): {startup['wall_s']:.1f} s."]
    return "\n".join([*lines, END])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--print", action="store_true", help="print the block, leave README")
    arguments = parser.parse_args()
    text = block(best_of([bench_once() for _ in range(arguments.runs)]), arguments.runs)
    if arguments.print:
        print(text)
        return
    readme = README.read_text()
    if START not in readme or END not in readme:
        sys.exit(f"{README}: no {START} … {END} block to replace")
    head, rest = readme.split(START, 1)
    README.write_text(head + text + rest.split(END, 1)[1])
    print(f"{README}: speed block rewritten")


if __name__ == "__main__":
    main()
