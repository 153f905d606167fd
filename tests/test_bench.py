"""`aeroswarm bench` runs and prints the promised JSON (speed itself is not asserted here)."""

import json
import subprocess
import sys

import pytest


@pytest.mark.slow
def test_bench_json_has_every_case(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "aeroswarm", "bench", "--quick", "--json"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert result.returncode == 0, result.stderr
    rows = json.loads(result.stdout)
    assert {"case", "n", "drone_steps_per_s", "real_time_factor", "peak_rss_mb"} <= set(rows[0])
    assert [row["n"] for row in rows[:3]] == [1, 100, 1000]
    assert any(row["case"].startswith("fixed-wing") for row in rows)
    assert [row["n"] for row in rows if row["case"].startswith("RL:")] == [1, 64, 1024, 16384]
    engine = [row for row in rows if not row["case"].startswith("command:")]
    commands = [row for row in rows if row["case"].startswith("command:")]
    assert all(row["real_time_factor"] > 0 and row["drone_steps_per_s"] > 0 for row in engine)
    assert all(row["drone_steps_per_s"] is None and row["wall_s"] > 0 for row in commands)
    assert all(row["peak_rss_mb"] > 10 for row in commands)
    main_job = next(row for row in commands if "main job" in row["case"])
    assert main_job["disk_mb"] > 0 and main_job["real_time_factor"] > 0
