"""Sweeps: identical tables on both backends, failures recorded, resume, the command line."""

import contextlib
import csv
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
import yaml

from aeroswarm.sweep import SweepSpec, run_sweep
from aeroswarm.sweep.runner import TIMING_COLUMNS

SPEC = SweepSpec(
    scenario="flocking",
    sets=["fidelity=fast", "duration=15", "drones=20", "obstacles=none", "video=false"],
    grid={"swarm.olfati_saber.distance": [5.0, 7.0, 9.0]},
    seeds=4,
)


def _comparable(rows):
    return [{k: v for k, v in row.items() if k not in TIMING_COLUMNS} for row in rows]


@pytest.mark.slow
def test_local_and_ray_give_the_same_table(tmp_path):
    local = run_sweep(SPEC, tmp_path / "local", backend="local", workers=2)
    ray_rows = run_sweep(SPEC, tmp_path / "ray", backend="ray", workers=2)
    assert len(local) == 12 and all(row["status"] == "ok" for row in local)
    assert _comparable(local) == _comparable(ray_rows)
    table = pq.read_table(tmp_path / "local" / "results.parquet").to_pylist()
    assert [row["index"] for row in table] == list(range(12))
    assert table[0]["swarm.olfati_saber.distance"] == 5.0 and table[0]["seed"] == 0
    # The flock keeps the distance it is given: the sweep measures what it should.
    for row in local:
        distance = row["swarm.olfati_saber.distance"]
        assert row["final_metrics.mean_distance_m"] == pytest.approx(distance, rel=0.1)
    assert len({row["final_metrics.min_distance_m"] for row in local}) == 12  # seeds differ


def test_failures_are_rows_and_a_rerun_resumes(tmp_path):
    spec = SweepSpec(
        scenario="controller",
        sets=["duration=1"],
        grid={"quadcopter.mass": [0.3, 1e-300], "drones": [1, 0]},
        seeds=2,
    )
    stop = threading.Event()
    seen = []

    def interrupt_after_three(row, finished, total):
        seen.append(row["run_id"])
        if len(seen) == 3:
            stop.set()

    first = run_sweep(spec, tmp_path, workers=1, progress=interrupt_after_three, stop=stop)
    with (tmp_path / "results.csv").open() as file:
        assert len(list(csv.DictReader(file))) == len(first) >= 3
    assert len(first) < 8  # the interrupt stopped it early, the table is consistent

    resumed = []
    rows = run_sweep(spec, tmp_path, workers=2, progress=lambda row, *_: resumed.append(row))
    assert len(resumed) == 8 - len(first)  # only the missing runs ran
    assert not {row["run_id"] for row in resumed} & {row["run_id"] for row in first}
    assert [row["index"] for row in rows] == list(range(8))
    by_point = {(row["quadcopter.mass"], row["drones"]): row for row in rows}
    assert by_point[(0.3, 1)]["status"] == "ok"
    assert by_point[(1e-300, 1)]["status"] == "diverged"
    assert "NaN" in by_point[(1e-300, 1)]["error"]
    assert by_point[(0.3, 0)]["status"] == "error"
    assert by_point[(0.3, 0)]["error"].startswith("drones: must be ≥ 1")


def test_a_different_sweep_into_the_same_folder_is_refused(tmp_path):
    from aeroswarm import ConfigError

    run_sweep(SweepSpec(scenario="controller", sets=["duration=0.2"]), tmp_path, workers=1)
    with pytest.raises(ConfigError, match="holds a different sweep"):
        run_sweep(SweepSpec(scenario="controller", sets=["duration=0.3"]), tmp_path, workers=1)


def test_random_samples_are_reproducible():
    spec = SweepSpec(
        scenario="controller",
        sample={
            "drones": {"low": 1, "high": 9, "integer": True},
            "gains.velocity_horizontal": {"low": 1.0, "high": 4.0, "log": True},
        },
        samples=5,
        seeds=2,
    )
    runs = spec.runs()
    assert len(runs) == 10 and runs == spec.runs()
    assert all(1 <= run.parameters["drones"] <= 9 for run in runs)
    assert all(1.0 <= run.parameters["gains.velocity_horizontal"] <= 4.0 for run in runs)


def test_the_command_line(tmp_path):
    command = [
        sys.executable,
        "-m",
        "aeroswarm",
        "sweep",
        "controller",
        "--grid",
        "preset=swarmlab,crazyflie",
        "--seeds",
        "2",
        "--set",
        "duration=1",
        "--workers",
        "2",
        "--out",
        str(tmp_path / "s"),
    ]
    result = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    assert "4 runs" in result.stdout and "ok 4" in result.stdout
    assert (tmp_path / "s" / "plots" / "preset.png").exists()
    bad = subprocess.run(
        [*command[:5], "--grid", "nosuchkey=1,2", "--out", str(tmp_path / "b")],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert bad.returncode == 2 and "nosuchkey: unknown key" in bad.stderr
    twice = subprocess.run(
        [*command[:5], "--grid", "drones=5,5", "--out", str(tmp_path / "t")],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert twice.returncode == 2 and "drones: each value once (repeated: 5)" in twice.stderr
    assert not (tmp_path / "t").exists()
    sweep_file = tmp_path / "sweep.yaml"
    sweep_file.write_text(
        yaml.safe_dump(
            {
                "sweep": {
                    "scenario": "controller",
                    "sets": ["duration=1"],
                    "grid": {"drones": [1, 2]},
                }
            }
        )
    )
    result = subprocess.run(
        [*command[:4], str(sweep_file), "--out", str(tmp_path / "f")],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode == 0, result.stderr
    assert "2 runs" in result.stdout


def _sweep_command(out, *args):
    return [sys.executable, "-m", "aeroswarm", "sweep", "controller", "--out", str(out), *args]


def _children(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (Linux: read from /proc)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        with contextlib.suppress(OSError):
            fields = stat.read_text().rsplit(")", 1)[1].split()
            if int(fields[1]) == pid and fields[0] != "Z":
                found.append(int(stat.parent.name))
    return found


def _alive(pid: int) -> bool:
    """True unless ``pid`` has ended (a zombie nobody reaped counts as ended)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _wait_for(condition, seconds: float) -> bool:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.1)
    return condition()


linux_only = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")


def _ray_task_process() -> list[int]:
    """The Ray worker process busy with a run (Ray titles it after the task)."""
    found = []
    for cmdline in Path("/proc").glob("[0-9]*/cmdline"):
        with contextlib.suppress(OSError):
            if cmdline.read_bytes().startswith(b"ray::_run_one_on_ray"):
                found.append(int(cmdline.parent.name))
    return found


@linux_only
@pytest.mark.parametrize(
    ("backend", "worker_of", "cause"),
    [
        ("local", _children, "signal 9"),
        pytest.param(
            "ray",
            lambda sweep: _ray_task_process(),
            "the Ray worker process crashed or was killed",
            marks=pytest.mark.slow,
        ),
    ],
)
def test_a_killed_worker_is_an_error_row_and_the_sweep_goes_on(tmp_path, backend, worker_of, cause):
    out = tmp_path / "s"
    sweep = subprocess.Popen(
        _sweep_command(
            out, "--grid", "duration=0.5,600,0.7", "--workers", "1", "--backend", backend
        ),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    journal = out / "runs.jsonl"
    try:
        assert _wait_for(lambda: journal.exists() and journal.read_text().count("\n") == 1, 300)
        time.sleep(1.0)  # the worker is flying the 600 s run now
        (worker,) = worker_of(sweep.pid)
        os.kill(worker, signal.SIGKILL)  # as the OOM killer would
        stdout, stderr = sweep.communicate(timeout=300)
    finally:
        sweep.kill()
    assert sweep.returncode == 0, stderr
    assert "Traceback" not in stderr
    assert "3 runs" in stdout and "ok 2" in stdout and "error 1" in stdout
    with (out / "results.csv").open() as file:
        rows = list(csv.DictReader(file))
    assert [(row["duration"], row["status"]) for row in rows] == [
        ("0.5", "ok"), ("600", "error"), ("0.7", "ok")
    ]  # fmt: skip
    assert rows[1]["error"] == f"worker died: {cause}"


@linux_only
def test_workers_end_with_a_killed_sweep(tmp_path):
    sweep = subprocess.Popen(
        _sweep_command(tmp_path / "s", "--grid", "duration=600,601", "--workers", "2"),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    workers: list[int] = []
    try:
        assert _wait_for(lambda: len(_children(sweep.pid)) == 2, 300)
        workers[:] = _children(sweep.pid)
        time.sleep(1.0)  # both are flying their run
        sweep.kill()
        sweep.wait(timeout=10)
        assert _wait_for(lambda: not any(_alive(pid) for pid in workers), 5.0)
    finally:
        sweep.kill()
        for pid in workers:
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)


def test_a_torn_last_journal_line_is_run_again(tmp_path):
    spec = SweepSpec(scenario="controller", sets=["duration=0.2"], grid={"drones": [1, 2, 3]})
    run_sweep(spec, tmp_path, workers=1)
    journal = tmp_path / "runs.jsonl"
    lines = journal.read_text().splitlines(keepends=True)
    journal.write_text("".join(lines[:2]) + lines[2][:25])  # killed while writing the third
    again = []
    rows = run_sweep(spec, tmp_path, workers=1, progress=lambda row, *_: again.append(row))
    assert [row["drones"] for row in again] == [3]
    assert [row["drones"] for row in rows] == [1, 2, 3]
    assert [json.loads(line)["drones"] for line in journal.read_text().splitlines()] == [1, 2, 3]


def test_repeated_points_and_unusable_out_folders_are_refused(tmp_path):
    a_file = tmp_path / "a_file"
    a_file.write_text("mine\n")
    other = tmp_path / "other_run"
    other.mkdir()
    (other / "summary.json").write_text("{}\n")
    earlier = tmp_path / "earlier"
    run_sweep(SweepSpec(scenario="controller", sets=["duration=0.2"]), earlier, workers=1)
    cases = {
        "draws": (tmp_path / "d", "--sample", "drones=1:2:int", "--samples", "5"),
        "both": (
            tmp_path / "g",
            "--grid",
            "drones=1,2",
            "--sample",
            "drones=1:3",
            "--samples",
            "2",
        ),
        "grid twice": (tmp_path / "t", "--grid", "drones=1,2", "--grid", "drones=3"),
        "a run folder": (other, "--set", "duration=0.2"),
        "a file": (a_file, "--set", "duration=0.2"),
        "another sweep": (earlier, "--set", "duration=0.3"),
        "under a file": (a_file / "sub", "--set", "duration=0.2"),
        "/proc": (Path("/proc/aeroswarm-sweep"), "--set", "duration=0.2"),
        "/sys": (Path("/sys/aeroswarm-sweep"), "--set", "duration=0.2"),
    }
    expected = {
        "draws": "--samples 5: two draws give the same point (drones=",
        "both": "--sample drones: also a --grid key",
        "grid twice": "--grid drones: given twice",
        "a run folder": f"--out {other}: is not empty and holds no sweep",
        "a file": f"--out {a_file}: is a file, not a folder",
        "another sweep": f"--out {earlier}: holds a different sweep",
        "under a file": f"--out {a_file / 'sub'}: cannot create this folder (Not a directory)",
        "/proc": "--out /proc/aeroswarm-sweep: cannot create this folder",
        "/sys": "--out /sys/aeroswarm-sweep: cannot create this folder",
    }
    before = {path.name: sorted(p.name for p in path.iterdir()) for path in (other, earlier)}
    for case, (out, *args) in cases.items():
        result = subprocess.run(
            _sweep_command(out, *args), capture_output=True, text=True, timeout=600
        )
        assert result.returncode == 2, (case, result.stderr)
        assert result.stderr.startswith(f"error: {expected[case]}"), (case, result.stderr)
        assert result.stderr.count("\n") == 1, (case, result.stderr)
    assert a_file.read_text() == "mine\n"
    assert before == {
        path.name: sorted(p.name for p in path.iterdir()) for path in (other, earlier)
    }
    assert not any((tmp_path / name).exists() for name in ("d", "g", "t"))
    assert not Path("/proc/aeroswarm-sweep").exists() and not Path("/sys/aeroswarm-sweep").exists()


def test_sweep_help_documents_every_sample_form():
    result = subprocess.run(
        [sys.executable, "-m", "aeroswarm", "sweep", "--help"],
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "COLUMNS": "200"},
    )
    assert "KEY=LOW:HIGH[:log|:int]" in result.stdout
    assert "LOW:HIGH:log" in result.stdout and "LOW:HIGH:int" in result.stdout


def test_sweep_plots_draw_categories_in_order_with_units_and_no_parameter_as_a_metric():
    from aeroswarm.sweep.plots import sweep_figures

    grid = {"preset": ["swarmlab", "crazyflie"], "swarm.olfati_saber.distance": [9.0, 5.0, 7.0],
            "drones": [10, 20]}  # fmt: skip
    spec = SweepSpec(scenario="flocking", grid=grid)
    rows = [
        {"status": "ok", "preset": preset, "swarm.olfati_saber.distance": distance,
         "drones": drones, "groups.quadcopters.drones": drones,
         "final_metrics.min_distance_m": distance * (0.5 + 0.01 * drones) + (preset == "crazyflie")}
        for preset in grid["preset"] for distance in grid["swarm.olfati_saber.distance"]
        for drones in grid["drones"]
    ]  # fmt: skip
    figures = dict(sweep_figures(spec, rows))
    assert list(figures) == ["preset", "swarm.olfati_saber.distance", "drones"]

    def titles(parameter):
        return [axis.get_title() for axis in figures[parameter].axes if axis.get_visible()]

    preset = figures["preset"].axes[0]
    assert [label.get_text() for label in preset.get_xticklabels()] == ["swarmlab", "crazyflie"]
    assert all(line.get_linestyle() == "None" for line in preset.get_lines())  # points, no line
    distance = figures["swarm.olfati_saber.distance"].axes[0]
    assert distance.get_xlabel() == "swarm.olfati_saber.distance [m]"
    assert list(distance.get_lines()[0].get_xdata()) == [5.0, 7.0, 9.0]
    assert figures["drones"].axes[0].get_xlabel() == "drones"
    for parameter in figures:  # groups.quadcopters.drones is the parameter drones again
        assert titles(parameter) == ["final_metrics.min_distance_m"]


@linux_only
@pytest.mark.parametrize(("signum", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_ends_the_runs_in_flight_and_says_how_to_resume(tmp_path, signum, code):
    out = tmp_path / "s"
    command = _sweep_command(out, "--grid", "duration=0.5,600", "--workers", "1", "--no-plots")
    sweep = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    journal = out / "runs.jsonl"
    try:
        assert _wait_for(lambda: journal.exists() and journal.read_text().count("\n") == 1, 300)
        time.sleep(1.0)  # the worker is flying the 600 s run now
        (worker,) = _children(sweep.pid)
        sent = time.monotonic()
        sweep.send_signal(signum)
        stdout, stderr = sweep.communicate(timeout=60)
        seconds = time.monotonic() - sent
    finally:
        sweep.kill()
    assert sweep.returncode == code, stderr
    assert seconds < 10.0  # not the 600 s run's end
    assert "Traceback" not in stderr
    assert "1 runs" in stdout and "1 not run" in stdout
    assert "run the same command again to finish the 1 missing runs" in stderr
    assert _wait_for(lambda: not _alive(worker), 5)
    assert journal.read_text().count("\n") == 1  # the killed run is not a row
