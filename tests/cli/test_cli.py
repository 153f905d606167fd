"""The `aeroswarm` command as a user runs it: run folders, listings, and bad input."""

import json
import subprocess
import sys
from pathlib import Path

import h5py
import pytest

CLI = [sys.executable, "-m", "aeroswarm"]


def aeroswarm(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([*CLI, *args], cwd=cwd, capture_output=True, text=True, timeout=600)


def test_run_controller_writes_the_run_folder(tmp_path):
    result = aeroswarm("run", "controller", "--quiet", "--set", "duration=8", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    (folder,) = (tmp_path / "runs").iterdir()
    assert folder.name.startswith("controller-")
    assert (tmp_path / result.stdout.strip()).resolve() == folder.resolve()
    assert {p.name for p in folder.iterdir()} == {
        "config.yaml",
        "recording.h5",
        "summary.json",
        "plots",
    }
    assert (folder / "plots" / "states.png").stat().st_size > 20_000

    summary = json.loads((folder / "summary.json").read_text())
    for key in ("scenario", "drones", "sim_time_s", "wall_time_s", "real_time_factor", "crashed"):
        assert key in summary
    assert summary["sim_time_s"] == 8.0 and summary["crashed"] == 0
    velocity_e = summary["tracking"]["velocity_e"]
    assert velocity_e["rise_time_s"] < 1.6 and velocity_e["overshoot_pct"] < 10
    assert set(velocity_e["worst"]) == {"rise_time_s", "overshoot_pct", "rms_error"}

    with h5py.File(folder / "recording.h5") as file:
        assert file["time"].shape == (801,)
        group = file["quadcopters"]
        for name in ("position_ned", "velocity_ned", "attitude_euler"):
            assert group[name].shape == (801, 1, 3)
        assert group["command/velocity_ned"].shape == (801, 1, 3)
        assert group["rotor_command"].shape == (801, 1, 4)
        assert group["rotor_speed"].shape == (801, 1, 4)


def test_run_many_drones_into_a_chosen_folder(tmp_path):
    out = tmp_path / "mine"
    result = aeroswarm(
        "run",
        "controller",
        "-q",
        "--out",
        str(out),
        "--set",
        "drones=25",
        "--set",
        "duration=2",
        "--set",
        "plots=false",
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["drones"] == 25
    assert summary["tracking"]["velocity_e"]["worst"]["rms_error"] >= 0
    assert not (out / "plots").exists()


def test_progress_bar_and_result_table(tmp_path):
    result = aeroswarm("run", "controller", "--set", "duration=1", cwd=tmp_path)
    assert result.returncode == 0
    assert "real time" in result.stderr  # the progress bar
    assert "velocity_e" in result.stdout and "run folder" in result.stdout


def test_the_result_table_of_a_one_drone_flock(tmp_path):
    """One agent has no order (no neighbour to align with): the table leaves it out."""
    result = aeroswarm("run", "flocking", "--set", "fidelity=fast", "--set", "drones=1",
                       "--set", "duration=1", cwd=tmp_path)  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "union 1, safety 1" in result.stdout and "order" not in result.stdout


@pytest.mark.parametrize(("duration", "goal"), [("60", "reached at t = "), ("5", "NOT reached")])
def test_the_result_table_of_a_guidance_run_says_whether_the_goal_was_reached(
    tmp_path, duration, goal
):
    """The path manager's waypoints take about 27 s: in 5 s the goal is not reached."""
    result = aeroswarm("run", "path-manager", "--set", "fidelity=fast", "--set",
                       f"duration={duration}", "--set", "plots=false", cwd=tmp_path)  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert goal in result.stdout
    assert "cross-track error" in result.stdout and "planned" in result.stdout


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["nosuch"], "scenario 'nosuch' not found"),
        (["controller", "--set", "preset=banana"], "preset: must be one of"),
        (["controller", "--set", "duration=-1"], "duration: must be > 0"),
        (["controller", "--set", "autopilot=banana"], "autopilot: must be one of"),
        (["controller", "--set", "drones=0"], "drones: must be ≥ 1"),
        (["controller", "--set", "rates.command_hz=300"], "rates.command_hz: 300 Hz must divide"),
        (["controller", "--set", "duration=nan"], "duration: must be a finite number (got nan)"),
        (["controller", "--set", "groups=[]"], "groups: must have at least 1 item (got [])"),
        (
            [
                "controller",
                "--set",
                "start.scatter=[&a [1, 1, 1], &b [*a, *a, *a], " + "*b, " * 8000 + "*b]",
            ],
            "--set start.scatter: the YAML expands to more than 100,000 values",
        ),
    ],
)
def test_bad_input_exits_2_with_one_line_and_no_folder(tmp_path, args, needle):
    result = aeroswarm("run", *args, cwd=tmp_path)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("scenario: controller\nwingspan: 3\n", "wingspan: unknown key"),
        ("scenario: controller\nquadcopter:\n  mass: -1\n", "quadcopter.mass: must be > 0"),
        ("scenario: controller\nduration: [1, 2\n", "not valid YAML"),
        ("drones: 10\n", "scenario: required; it names the scenario type"),
        ("scenario: controller\nstart:\n  scatter: &a [*a]\n", "alias refers to its own anchor"),
    ],
)
def test_bad_yaml_files_exit_2(tmp_path, text, needle):
    path = tmp_path / "mine.yaml"
    path.write_text(text)
    result = aeroswarm("run", str(path), cwd=tmp_path)
    assert result.returncode == 2
    assert needle in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_a_scenario_file_that_is_not_text_exits_2(tmp_path, command):
    path = tmp_path / "binary.yaml"
    path.write_bytes(b"\xff\xfe\x00scenario")
    result = aeroswarm(command, str(path), "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.strip() == f"error: scenario file {str(path)!r}: not a text file in UTF-8"
    assert not (tmp_path / "out").exists()


def test_a_user_yaml_runs(tmp_path):
    path = tmp_path / "hover.yaml"
    path.write_text(
        "scenario: controller\nduration: 1\ndrones: 4\nautopilot: position\nplots: false\n"
    )
    result = aeroswarm("run", str(path), "-q", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    (folder,) = (tmp_path / "runs").iterdir()
    assert folder.name.startswith("hover-")


def test_list_and_show(tmp_path):
    listing = aeroswarm("list", cwd=tmp_path)
    assert listing.returncode == 0 and listing.stdout.startswith("controller")
    shown = aeroswarm("show", "controller", "--set", "preset=crazyflie", cwd=tmp_path)
    assert shown.returncode == 0
    assert "mass: 0.027  # [kg]" in shown.stdout  # Förster 2015
    assert "tilt_max_deg: 30.0  # [deg]" in shown.stdout


def test_out_folder_that_is_not_empty_is_refused(tmp_path):
    (tmp_path / "taken").mkdir()
    (tmp_path / "taken" / "keep.txt").write_text("mine")
    result = aeroswarm("run", "controller", "--out", str(tmp_path / "taken"), cwd=tmp_path)
    assert result.returncode == 2 and "not an empty folder" in result.stderr
    assert (tmp_path / "taken" / "keep.txt").read_text() == "mine"


@pytest.mark.parametrize("out", ["/proc/aeroswarm-run", "/sys/aeroswarm-run", "a_file/sub"])
def test_an_out_folder_that_cannot_be_created_exits_2_before_the_run(tmp_path, out):
    (tmp_path / "a_file").write_text("mine\n")
    result = aeroswarm("run", "controller", "--set", "duration=60", "--out", out, cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.startswith(f"error: --out {out}: cannot create this folder (")
    assert result.stderr.count("\n") == 1, result.stderr  # one line, no progress bar
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]
    assert (tmp_path / "a_file").read_text() == "mine\n"
    assert not Path(out).is_absolute() or not Path(out).exists()


def test_run_a_fixed_wing_controller(tmp_path):
    result = aeroswarm(
        "run",
        "controller",
        "-q",
        "--set",
        "vehicle=fixed-wing",
        "--set",
        "duration=30",
        "--out",
        str(tmp_path / "plane"),
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    summary = json.loads((tmp_path / "plane" / "summary.json").read_text())
    assert set(summary["tracking"]) == {"airspeed", "altitude", "course"}
    assert summary["groups"]["aircraft"]["autopilot"] == "course"
    with h5py.File(tmp_path / "plane" / "recording.h5") as file:
        assert file["aircraft/air_data"].shape == (3001, 1, 3)
        assert file["aircraft/controls"].shape == (3001, 1, 4)
        assert file["aircraft/command/course"].shape == (3001, 1)
    assert (tmp_path / "plane" / "plots" / "states.png").stat().st_size > 20_000
