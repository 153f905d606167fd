"""Fixed-seed runs of every built-in scenario whose results must not change.

Each case is an ``aeroswarm run`` command line (scenario and ``--set`` keys), run
through the CLI so that the recorded results and the test see the same interface a
user does. ``python -m tests.golden.record`` writes ``summaries.json`` from them;
``tests/test_golden.py`` runs them again and compares.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import h5py
import numpy as np

QUIET = ("plots=false",)
CASES: dict[str, tuple[str, ...]] = {
    "controller": ("controller", "duration=13"),
    "controller-crazyflie-position": (
        "controller",
        "preset=crazyflie",
        "autopilot=position",
        "duration=7",
    ),
    "controller-attitude": ("controller", "autopilot=attitude", "duration=7"),
    "controller-acceleration": ("controller", "autopilot=acceleration", "duration=5"),
    "controller-rotors": ("controller", "autopilot=rotors", "duration=2"),
    "controller-lqr": ("controller", "autopilot=lqr", "duration=7"),
    "controller-hinf-position": (
        "controller",
        "autopilot=hinf",
        "linear_control.mode=position",
        "duration=7",
    ),
    "controller-euler-100": ("controller", "integrator=euler", "drones=100", "duration=4"),
    "controller-reference": ("controller", "integrator=reference", "duration=0.4"),
    "controller-point-mass": ("controller", "fidelity=fast", "duration=13"),
    "controller-point-mass-position": (
        "controller",
        "vehicle=point-mass",
        "autopilot=position",
        "duration=7",
    ),
    "controller-fixed-wing": ("controller", "vehicle=fixed-wing", "duration=45"),
    "controller-fixed-wing-surfaces": (
        "controller",
        "vehicle=fixed-wing",
        "autopilot=surfaces",
        "duration=10",
    ),
    "controller-fixed-wing-fast": (
        "controller",
        "vehicle=fixed-wing",
        "fidelity=fast",
        "duration=45",
    ),
    "controller-mixed-fleet": (
        "controller",
        "duration=10",
        "groups=[{drones: 4}, {vehicle: fixed-wing, drones: 2}]",
    ),
    "controller-environment": (
        "controller",
        "duration=10",
        "wind.speed=5",
        "wind.turbulence=moderate",
        "estimation.enabled=true",
        "battery=true",
    ),
    "controller-on-estimates": ("controller", "duration=8", "use_estimates=true", "wind.speed=3"),
    "controller-fixed-wing-environment": (
        "controller",
        "vehicle=fixed-wing",
        "duration=30",
        "wind.speed=4",
        "wind.turbulence=light",
        "estimation.enabled=true",
        "battery=true",
    ),
    "flocking": ("flocking", "duration=6", "video=false"),
    "flocking-fast-vasarhelyi": (
        "flocking",
        "fidelity=fast",
        "algorithm=vasarhelyi",
        "duration=20",
        "video=false",
    ),
    "flocking-fast-vicsek-2d": (
        "flocking",
        "fidelity=fast",
        "algorithm=vicsek",
        "dims=2",
        "obstacles=none",
        "duration=20",
        "video=false",
    ),
    "flocking-fast-reynolds": (
        "flocking",
        "fidelity=fast",
        "algorithm=reynolds",
        "duration=20",
        "video=false",
    ),
    "flocking-fixed-wing": ("flocking", "vehicle=fixed-wing", "duration=20", "video=false"),
    "flocking-wind-battery": (
        "flocking",
        "duration=4",
        "video=false",
        "wind.speed=4",
        "wind.turbulence=light",
        "battery=true",
    ),
    "flocking-city": ("flocking-city", "duration=30", "video=false"),
    "path-follower": ("path-follower", "duration=20"),
    "path-follower-fixed-wing-orbit": (
        "path-follower",
        "vehicle=fixed-wing",
        "path.kind=orbit",
        "duration=40",
    ),
    "path-manager-lines": ("path-manager", "duration=30"),
    "path-manager-fillet": ("path-manager", "path_type=fillet", "duration=30"),
    "path-manager-dubins": ("path-manager", "path_type=dubins", "duration=30"),
    "path-manager-random": (
        "path-manager",
        "drones=4",
        "random_waypoints={count: 4}",
        "duration=30",
    ),
    "path-manager-fixed-wing-dubins": (
        "path-manager",
        "vehicle=fixed-wing",
        "path_type=dubins",
        "duration=100",
    ),
    "path-planner": ("path-planner", "duration=60"),
    "path-planner-fixed-wing": ("path-planner", "vehicle=fixed-wing", "duration=100"),
    "wind-robustness": ("wind-robustness", "robustness.drones_per_case=2", "duration=6"),
    "downwash": ("downwash", "duration=6", "downwash.half_length=1.0"),
    "ground-effect": ("ground-effect", "duration=3"),
}
"""Case name → scenario and ``--set`` keys (each run also gets ``plots=false``)."""

VOLATILE = {"wall_time_s", "real_time_factor", "compile_s", "aeroswarm_version"}  # vary by run


def _strip(value):
    if isinstance(value, dict):
        return {key: _strip(item) for key, item in value.items() if key not in VOLATILE}
    if isinstance(value, list):
        return [_strip(item) for item in value]
    return value


def final_state(path: Path) -> dict:
    """The last recorded sample of every group: mean and spread of the positions and
    velocities, the first drone's position, and the status counts."""
    groups = {}
    with h5py.File(path, "r") as file:
        for name, node in file.items():
            if name in ("time", "static") or not isinstance(node, h5py.Group):
                continue
            position = node["position_ned"][-1]
            velocity = node["velocity_ned"][-1]
            status = node["status"][-1]
            groups[name] = {
                "position_mean": position.mean(axis=0).tolist(),
                "position_std": position.std(axis=0).tolist(),
                "velocity_mean": velocity.mean(axis=0).tolist(),
                "first_position": position[0].tolist(),
                "status": np.bincount(status.astype(np.int64), minlength=4).tolist(),
            }
    return groups


def run_case(name: str) -> dict:
    """Run one case through the CLI; its summary (volatile keys removed) and final state."""
    scenario, *sets = CASES[name]
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "run"
        command = [sys.executable, "-m", "aeroswarm", "run", scenario, "--quiet", "--out", str(out)]
        for item in (*sets, *QUIET):
            command += ["--set", item]
        result = subprocess.run(command, capture_output=True, text=True, timeout=900)
        if result.returncode != 0:
            raise RuntimeError(f"{name}: exit {result.returncode}\n{result.stderr}")
        summary = json.loads((out / "summary.json").read_text())
        return {"summary": _strip(summary), "final": final_state(out / "recording.h5")}
