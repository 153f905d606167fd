"""Recordings at scale through the command line: 10,000 realistic quadcopters and a
million fast agents (a few physics steps each). By default the first 1,000 drones are
recorded, with the whole swarm's aggregates, and the run says so in one line."""

import subprocess
import sys

import h5py
import numpy as np
import pytest

from aeroswarm.core.status import Status
from aeroswarm.io.recorder import AUTO_DRONES, Recording


def run_flocking(out, *sets: str) -> str:
    """Run ``aeroswarm run flocking`` without plots or obstacles; its stderr."""
    args = ["plots=false", "video=false", "obstacles=none", *sets]
    command = [sys.executable, "-m", "aeroswarm", "run", "flocking", "-q", "-o", str(out)]
    for each in args:
        command += ["--set", each]
    process = subprocess.run(command, capture_output=True, text=True, timeout=900)
    assert process.returncode == 0, process.stderr
    return process.stderr


def check_recording(out, group: str, drones: int, samples: int, dtype) -> Recording:
    with h5py.File(out / "recording.h5") as file:
        node = file[group]
        assert node.attrs["drones"] == drones and node.attrs["recorded_drones"] == AUTO_DRONES
        assert node["position_ned"].shape == (samples, AUTO_DRONES, 3)
        assert node["position_ned"].dtype == dtype and node["status"].dtype == np.int8
        assert node["position_ned"].compression == "lzf"
        assert node["aggregate/centroid_ned"].shape == (samples, 3)
    recording = Recording.load(out / "recording.h5")
    counts = recording.group(group)["aggregate/status_counts"]
    assert counts.shape == (samples, len(Status)) and np.all(counts.sum(axis=1) == drones)
    assert np.all(np.isfinite(recording.group(group)["aggregate/centroid_ned"]))
    return recording


def one_notice(stderr: str, drones: int, group: str) -> None:
    lines = [line for line in stderr.splitlines() if line.startswith("recording the first")]
    assert lines == [
        f"recording the first {AUTO_DRONES:,} of {drones:,} {group} and the aggregates of "
        "every drone; recording.drones: all records everyone"
    ]


@pytest.mark.slow
def test_ten_thousand_quadcopters(tmp_path):
    out = tmp_path / "run"
    stderr = run_flocking(out, "drones=10000", "duration=0.1", "rates.metrics_hz=1")
    one_notice(stderr, 10_000, "quadcopters")
    recording = check_recording(out, "quadcopters", 10_000, 2, np.float64)
    rotor_max_speed = recording.attributes["quadcopters"]["rotor_max_speed"]
    assert rotor_max_speed.shape == (10_000,) and np.all(rotor_max_speed > 0)
    assert recording.group("quadcopters")["rotor_speed"].shape == (2, AUTO_DRONES, 4)


@pytest.mark.slow
def test_a_million_fast_agents_in_float32(tmp_path):
    out = tmp_path / "run"
    rates = ["rates.physics_hz=10", "rates.swarm_hz=10", "rates.record_hz=10"]
    sets = ["drones=1000000", "fidelity=fast", "duration=0.2", "rates.metrics_hz=5", *rates]
    stderr = run_flocking(out, *sets, "recording.dtype=float32")
    one_notice(stderr, 1_000_000, "point_masses")
    recording = check_recording(out, "point_masses", 1_000_000, 3, np.float32)
    assert recording.attributes["point_masses"]["kind"] == "point-mass"
    assert (out / "recording.h5").stat().st_size < 5e6
