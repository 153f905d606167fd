"""The life of `aeroswarm run`: Ctrl-C and SIGTERM at every phase, the compilation, the
recording's size, and a numerical blow-up, through real processes and real signals."""

import json
import math
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np
import pytest

CLI = [sys.executable, "-m", "aeroswarm"]
EXIT_CODES = {signal.SIGINT: 130, signal.SIGTERM: 143}


def start(*args: str, cwd: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [*CLI, "run", *args], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def wait_for(condition: Callable[[], bool], process: subprocess.Popen, timeout: float = 300):
    deadline = time.monotonic() + timeout
    while not condition():
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "the phase was never reached"
        time.sleep(0.05)


def signal_and_wait(process: subprocess.Popen, signum: int) -> tuple[float, str]:
    """Send ``signum``; the seconds until the process ended, and its stderr."""
    sent = time.monotonic()
    process.send_signal(signum)
    _, stderr = process.communicate(timeout=60)
    return time.monotonic() - sent, stderr


def handlers_installed(process: subprocess.Popen) -> bool:
    """Whether the process catches SIGTERM (Python does not by default): the CLI's own
    handlers are in place."""
    status = Path(f"/proc/{process.pid}/status").read_text()
    caught = int(
        next(line for line in status.splitlines() if line.startswith("SigCgt")).split()[1], 16
    )
    return bool(caught & (1 << (signal.SIGTERM - 1)))


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads /proc")
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_at_start_up_ends_at_once_and_writes_nothing(tmp_path, signum):
    out = tmp_path / "run"
    process = start("controller", "-q", "-o", str(out), cwd=tmp_path)
    wait_for(lambda: handlers_installed(process), process, timeout=60)
    seconds, stderr = signal_and_wait(process, signum)
    assert process.returncode == EXIT_CODES[signum], stderr
    assert seconds < 2.0
    assert "Traceback" not in stderr
    assert stderr.strip().splitlines()[-1] == "interrupted before the run started; nothing written"
    assert not out.exists()


def _python_start_up() -> float:
    """Seconds until a new interpreter has imported ``aeroswarm`` (the longest of three):
    before that, a Ctrl-C is Python's own."""
    walls = []
    for _ in range(3):
        started = time.monotonic()
        subprocess.run([sys.executable, "-c", "import aeroswarm"], check=True)
        walls.append(time.monotonic() - started)
    return max(walls)


@pytest.mark.parametrize("after", [0.1, 0.4])
def test_ctrl_c_in_the_first_instants_ends_quietly(tmp_path, after):
    """Once the interpreter has started aeroswarm, before any command's handler exists
    (its imports): exit 130, no traceback."""
    delay = 3.0 * _python_start_up() + after  # generous: a later one meets the run's handlers
    process = start("controller", "-q", "-o", str(tmp_path / "run"), cwd=tmp_path)
    time.sleep(delay)
    seconds, stderr = signal_and_wait(process, signal.SIGINT)
    assert process.returncode == 130, stderr
    assert "Traceback" not in stderr and seconds < 2.0


def interrupted_summary(out: Path) -> dict:
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True
    assert not (out / "plots").exists()
    with h5py.File(out / "recording.h5") as file:
        assert file["time"].shape[0] >= 1
        assert np.isfinite(file["quadcopters/position_ned"][()]).all()
    return summary


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_while_simulating_stops_the_run_and_keeps_what_was_simulated(tmp_path, signum):
    out = tmp_path / "run"
    process = start("controller", "-q", "-o", str(out), "--set", "duration=600", cwd=tmp_path)
    recording = out / "recording.h5"
    wait_for(lambda: recording.exists() and recording.stat().st_size > 200_000, process)
    seconds, stderr = signal_and_wait(process, signum)
    assert process.returncode == EXIT_CODES[signum], stderr
    assert seconds < 2.0
    assert "Traceback" not in stderr
    assert "plots and the GIF skipped" in stderr
    summary = interrupted_summary(out)
    assert 0 < summary["sim_time_s"] < 600


def test_ctrl_c_while_making_the_gif_ends_at_once(tmp_path):
    out = tmp_path / "run"
    process = start("flocking", "-q", "-o", str(out), "--set", "duration=3", cwd=tmp_path)
    wait_for(lambda: (out / "plots" / "swarm.png").exists(), process)  # the GIF comes next
    seconds, stderr = signal_and_wait(process, signal.SIGINT)
    assert process.returncode == 130, stderr
    assert seconds < 2.0
    assert "Traceback" not in stderr
    assert "plots and the GIF skipped" in stderr
    assert interrupted_summary(out)["sim_time_s"] == 3.0


def test_ctrl_c_while_compiling_ends_at_once(tmp_path):
    """A fresh kernel cache: the run compiles, says so, and a Ctrl-C ends it then."""
    out = tmp_path / "run"
    log = tmp_path / "stderr.txt"
    with log.open("w") as stderr:
        process = subprocess.Popen(
            [*CLI, "run", "controller", "-q", "-o", str(out)],
            cwd=tmp_path,
            stderr=stderr,
            env={**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")},
        )
        wait_for(lambda: "compiling kernels (first run only)" in log.read_text(), process)
        time.sleep(0.5)
        seconds, _ = signal_and_wait(process, signal.SIGINT)
    assert process.returncode == 130, log.read_text()
    assert seconds < 2.0
    assert "Traceback" not in log.read_text()
    assert interrupted_summary(out)["sim_time_s"] == 0.0


def test_the_summary_reports_compilation_apart(tmp_path):
    out = tmp_path / "run"
    process = start("controller", "-q", "-o", str(out), "--set", "duration=0.5", cwd=tmp_path)
    _, stderr = process.communicate(timeout=600)
    assert process.returncode == 0, stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["compile_s"] >= 0.0 and summary["interrupted"] is False
    assert math.isclose(summary["real_time_factor"], 0.5 / summary["wall_time_s"])


def test_the_recording_size_is_estimated_before_the_run(tmp_path):
    from aeroswarm.scenarios.loading import load_scenario
    from aeroswarm.scenarios.run_folder import plan_run, run_to_folder

    config = load_scenario("controller", sets=["duration=2", "drones=3", "plots=false"])
    planned = plan_run(config, name="controller", out=tmp_path / "run")
    run_to_folder(planned)
    with h5py.File(tmp_path / "run" / "recording.h5") as file:
        written = []
        file.visititems(
            lambda name, item: (
                written.append(item.nbytes)
                if isinstance(item, h5py.Dataset) and not name.startswith("static")
                else None
            )
        )
    assert sum(written) <= planned.recording_bytes <= 1.01 * sum(written)


def test_a_recording_larger_than_the_free_disk_is_refused(tmp_path):
    out = tmp_path / "run"
    args = ("controller", "-q", "-o", str(out), "--set", "drones=1000", "--set", "duration=1e7")
    process = start(*args, cwd=tmp_path)
    _, stderr = process.communicate(timeout=300)
    assert process.returncode == 2
    (line,) = stderr.strip().splitlines()
    assert line.startswith("error: duration: the recording would take") and "GB free" in line
    assert not out.exists()


def test_a_recording_over_a_gigabyte_is_announced(tmp_path):
    out = tmp_path / "run"
    process = start("controller", "-o", str(out), "--set", "duration=1e6", cwd=tmp_path)
    wait_for(lambda: (out / "recording.h5").exists(), process)
    _, stderr = signal_and_wait(process, signal.SIGINT)
    assert process.returncode == 130
    assert "warning: the recording will take" in stderr and " GB " in stderr


def test_a_numerical_blow_up_is_diverged_with_its_cause_and_nothing_absurd_is_recorded(tmp_path):
    out = tmp_path / "run"
    args = ("controller", "-q", "-o", str(out), "--set", "quadcopter.mass=1e-6")
    process = start(*args, "--set", "duration=1", "--set", "plots=false", cwd=tmp_path)
    _, stderr = process.communicate(timeout=600)
    assert process.returncode == 0, stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["diverged"] == 1 and summary["crashed"] == 0
    (event,) = summary["events"]
    assert event["status"] == "diverged" and event["time"] < 0.1
    assert "numerical blow-up" in event["cause"]
    with h5py.File(out / "recording.h5") as file:
        for name in ("position_ned", "velocity_ned"):
            values = file[f"quadcopters/{name}"][()]
            assert np.isfinite(values).all()
        assert np.abs(file["quadcopters/position_ned"][()]).max() < 1e6
        assert np.abs(file["quadcopters/velocity_ned"][()]).max() < 1e4
