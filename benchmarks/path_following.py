"""Cross-track error of the path-manager scenario: the book's follower against L1.

    python benchmarks/path_following.py                      # print the table
    python benchmarks/path_following.py --write              # and rewrite docs/guidance.md's
    python benchmarks/path_following.py --winds 0 3 --paths dubins

Each case is one ``aeroswarm run path-manager`` (quadcopters fly the seed's waypoint
list at 5 m/s, aircraft the book's set at 25 m/s) with ``guidance.follower.law`` set to
``book`` or ``l1``, the waypoints joined as ``--paths`` (lines, fillet, dubins) and a
steady wind of ``--winds`` m/s at 10 m (from the north, the default direction); the
table gives the mean and the largest cross-track error of the first drone from its
``summary.json`` and whether it reached its goal.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path


def case(vehicle: str, path_type: str, wind: float, law: str) -> dict:
    """One run's cross-track error [m] and whether the route was flown."""
    with tempfile.TemporaryDirectory() as folder:
        command = [
            sys.executable, "-m", "aeroswarm", "run", "path-manager", "--quiet", "--out", folder,
            "--set", f"vehicle={vehicle}", "--set", f"path_type={path_type}",
            "--set", f"wind.speed={wind}", "--set", f"guidance.follower.law={law}",
            "--set", "video=false", "--set", "plots=false",
        ]  # fmt: skip
        subprocess.run(command, check=True, capture_output=True)
        summary = json.loads((Path(folder) / "summary.json").read_text())
    error = summary["cross_track_error_m"]
    return {"vehicle": vehicle, "path_type": path_type, "wind": wind, "law": law,
            "mean_m": error["mean"], "max_m": error["max"],
            "reached": summary["reached_goal"]}  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicles", nargs="+", default=["quadcopter", "fixed-wing"])
    parser.add_argument("--paths", nargs="+", default=["dubins"])
    parser.add_argument("--winds", nargs="+", type=float, default=[0.0, 3.0, 5.0])
    parser.add_argument("--json", action="store_true", help="print JSON rows")
    parser.add_argument("--write", action="store_true", help="rewrite docs/guidance.md's table")
    arguments = parser.parse_args()
    cases = [
        (vehicle, path_type, wind)
        for vehicle in arguments.vehicles
        for path_type in arguments.paths
        for wind in arguments.winds
    ]
    lines = [
        "| vehicle | paths | wind [m/s] | book mean / max [m] | l1 mean / max [m] | l1 / book |",
        "|---|---|---:|---:|---:|---:|",
    ]
    if not arguments.json:
        print("\n".join(lines), flush=True)
    rows = []
    for vehicle, path_type, wind in cases:  # a row as soon as its two runs are done
        book, l1 = (case(vehicle, path_type, wind, law) for law in ("book", "l1"))
        rows += [book, l1]
        flown = "" if book["reached"] and l1["reached"] else " (a route not flown)"
        lines.append(f"| {vehicle} | {path_type} | {wind:g} | {book['mean_m']:.2f} / "
                     f"{book['max_m']:.2f} | {l1['mean_m']:.2f} / {l1['max_m']:.2f} | "
                     f"{l1['mean_m'] / book['mean_m']:.2f}{flown} |")  # fmt: skip
        if not arguments.json:
            print(lines[-1], flush=True)
    if arguments.json:
        print(json.dumps(rows, indent=2))
    if arguments.write:
        from doc_block import DOCS, replace_block

        replace_block(DOCS / "guidance.md", "path-following", "\n".join(lines))


if __name__ == "__main__":
    main()
