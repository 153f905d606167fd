"""The book's coupled chapter-6 run flown with each longitudinal autopilot.

    python benchmarks/fixed_wing_longitudinal.py           # print the table
    python benchmarks/fixed_wing_longitudinal.py --write   # and rewrite docs/models.md's

``aeroswarm run controller --set vehicle=fixed-wing`` (airspeed 22 ↔ 28 m/s, altitude
80 ↔ 120 m and course 135° ↔ 225°, all switching together) with
``fixed_wing_autopilot.longitudinal`` set to ``slc`` (the book's successive loop
closure and altitude state machine) and to ``tecs`` (total energy control); the table
gives each axis's rise time, overshoot and RMS error from ``summary.json``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path


def tracking(longitudinal: str) -> dict:
    """The run's ``tracking`` section."""
    with tempfile.TemporaryDirectory() as folder:
        command = [
            sys.executable, "-m", "aeroswarm", "run", "controller", "--quiet", "--out", folder,
            "--set", "vehicle=fixed-wing", "--set", "video=false", "--set", "plots=false",
            "--set", f"fixed_wing_autopilot.longitudinal={longitudinal}",
        ]  # fmt: skip
        subprocess.run(command, check=True, capture_output=True)
        return json.loads((Path(folder) / "summary.json").read_text())["tracking"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="rewrite docs/models.md's table")
    arguments = parser.parse_args()
    lines = ["| longitudinal | axis | rise time [s] | overshoot [%] | RMS error |",
             "|---|---|---:|---:|---:|"]  # fmt: skip
    for longitudinal in ("slc", "tecs"):
        for axis, row in tracking(longitudinal).items():
            lines.append(f"| {longitudinal} | {axis} | {row['rise_time_s']:.2f} | "
                         f"{row['overshoot_pct']:.1f} | {row['rms_error']:.2f} "
                         f"{row['unit']} |")  # fmt: skip
    print("\n".join(lines))
    if arguments.write:
        from doc_block import DOCS, replace_block

        replace_block(DOCS / "models.md", "longitudinal", "\n".join(lines))


if __name__ == "__main__":
    main()
