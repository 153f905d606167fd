"""Recordings: the HDF5 layout, memory and file agree, and an interrupted run keeps its data."""

import json
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
import yaml

from aeroswarm import Simulation
from aeroswarm.io.recorder import Recording
from aeroswarm.scenarios.loading import load_scenario
from aeroswarm.scenarios.run_folder import run_to_folder


def test_memory_and_file_recordings_are_identical(tmp_path):
    in_memory = Simulation.from_scenario("controller", duration=6.0, drones=3)
    in_memory.run()
    to_file = Simulation.from_scenario(
        "controller", duration=6.0, drones=3, record=tmp_path / "r.h5"
    )
    to_file.run()
    to_file.close()
    a, b = in_memory.recording, Recording.load(tmp_path / "r.h5")
    assert np.array_equal(a.time, b.time) and a.time.size == 601
    assert set(a.group()) == set(b.group())
    for key in a.group():
        assert np.array_equal(a.group()[key], b.group()[key], equal_nan=True), key
    config = yaml.safe_load(b.attributes["/"]["config"])
    assert config["drones"] == 3 and b.attributes["quadcopters"]["autopilot"] == "velocity"


def test_recording_only_the_first_drones(tmp_path):
    sim = Simulation.from_scenario("controller", duration=1.0, drones=10, recording={"drones": 4})
    sim.run()
    assert sim.recording.group()["position_ned"].shape == (101, 4, 3)


def test_an_interrupted_run_keeps_what_it_simulated(tmp_path):
    class Interrupt:
        name, rate_hz = "interrupt", 10.0

        def __call__(self, sim):
            if sim.time >= 3.0:
                raise KeyboardInterrupt

    config = load_scenario("controller", overrides={"duration": 10.0})
    from aeroswarm.scenarios.run_folder import plan_run

    planned = plan_run(config, name="controller", out=tmp_path / "run")
    planned.sim.add_stage(Interrupt())
    run_to_folder(planned)
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["sim_time_s"] == 3.0
    recording = Recording.load(tmp_path / "run" / "recording.h5")
    assert recording.time[-1] == 3.0 and recording.time.size == 301
    assert not (tmp_path / "run" / "plots").exists()  # an interrupted run ends at once


@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM])
def test_ctrl_c_or_sigterm_on_the_command_line(tmp_path, stop):
    out = tmp_path / "run"
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "aeroswarm",
            "run",
            "controller",
            "-q",
            "--out",
            str(out),
            "--set",
            "duration=100000",
            "--set",
            "drones=2",
            "--set",
            "plots=false",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN),  # as a background job
    )
    try:
        deadline = time.time() + 120
        while not (out / "recording.h5").exists() and time.time() < deadline:
            time.sleep(0.2)
        time.sleep(1.5)
        process.send_signal(stop)
        _, stderr = process.communicate(timeout=120)
    finally:
        process.kill()
    assert process.returncode == 128 + stop, stderr  # 130 for SIGINT, 143 for SIGTERM
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["sim_time_s"] > 0
    with h5py.File(out / "recording.h5") as file:
        assert file["time"].shape[0] >= 1
        assert file["quadcopters/position_ned"].shape[1:] == (2, 3)
