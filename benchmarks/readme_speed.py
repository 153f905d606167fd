"""Rewrite the README's speed table from ``aeroswarm bench`` and ``benchmarks/peers.py``.

    python benchmarks/readme_speed.py              # three runs, then README.md rewritten
    python benchmarks/readme_speed.py --runs 1 --print   # the block only, README untouched

Each run is a new ``aeroswarm bench --json`` process (so that its command cases are
real ones); a case's best run is the one with the most drone-steps per second (the
command cases: the shortest). Then ``benchmarks/peers.py --json`` measures aeroswarm
beside crazyflow in one process, when crazyflow is installed in this environment. The
README's block between ``<!-- bench:start -->`` and ``<!-- bench:end -->`` is replaced
by the date, the machine and the three tables, so that no measured number in the
README is typed by hand.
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


def peers_once(runs: int) -> list[dict]:
    """``benchmarks/peers.py --json`` in a new process. Its JSON is the output's last
    lines from a line ``[`` on: crazyflow's MuJoCo prints warnings to the same stdout."""
    script = Path(__file__).with_name("peers.py")
    command = [sys.executable, str(script), "--json", "--rounds", str(runs)]
    lines = subprocess.run(command, check=True, capture_output=True, text=True).stdout.splitlines()
    first = max(i for i, line in enumerate(lines) if line == "[")
    return json.loads("\n".join(lines[first:]))


def _number(value: float | None, form: str) -> str:
    return "—" if value is None else format(value, form)


def block(rows: list[dict], runs: int, peers: list[dict]) -> str:
    """The README's speed block for the best ``rows`` of ``runs`` runs and the ``peers``."""
    engine = ["| case | N | drone-steps/s | real-time factor |", "|---|---:|---:|---:|"]
    commands = ["| command | N | wall [s] | real-time factor | peak memory [MB] | disk [MB] |",
                "|---|---:|---:|---:|---:|---:|"]  # fmt: skip
    for row in rows:
        if row["drone_steps_per_s"] is not None:
            engine.append(f"| {row['case']} | {row['n']:,} | {row['drone_steps_per_s']:,.0f} | "
                          f"{row['real_time_factor']:,.1f}× |")  # fmt: skip
            continue
        rate = row["real_time_factor"]
        commands.append(
            f"| {row['case'].removeprefix('command: ')} | {row['n']:,} | {row['wall_s']:.2f} | "
            f"{_number(rate, ',.1f')}{'×' if rate is not None else ''} | "
            f"{_number(row.get('peak_rss_mb'), ',.0f')} | {_number(row.get('disk_mb'), ',.1f')} |"
        )
    date = datetime.date.today().isoformat()
    lines = [
        START,
        f"`aeroswarm bench` on {machine()}, {date}, best of {runs} runs",
        "(`python benchmarks/readme_speed.py` rewrites this block):",
        "",
        *engine,
        "",
        *commands,
        "",
    ]
    if peers and "crazyflow_median" in peers[0]:
        lines += [
            f"Beside crazyflow, the same day in one process (`python benchmarks/peers.py`, "
            f"median of {runs} rounds; set-ups in its docstring):",
            "",
            "| N | aeroswarm drone-steps/s | crazyflow drone-steps/s | ratio |",
            "|---:|---:|---:|---:|",
            *(f"| {row['drones']:,} | {row['aeroswarm_median']:,.0f} | "
              f"{row['crazyflow_median']:,.0f} | {row['ratio_median']:.2f}× |" for row in peers),
        ]  # fmt: skip
    else:
        lines.append(
            "crazyflow was not installed where this ran (`pip install crazyflow`, then "
            "`python benchmarks/peers.py`); its set-up is in docs/references.md."
        )
    return "\n".join([*lines, END])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--print", action="store_true", help="print the block, leave README")
    arguments = parser.parse_args()
    rows = best_of([bench_once() for _ in range(arguments.runs)])
    text = block(rows, arguments.runs, peers_once(arguments.runs))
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
