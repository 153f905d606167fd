"""examples/train_hover.py runs with a tiny budget (skipped without stable-baselines3)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")

EXAMPLE = Path(__file__).parents[2] / "examples" / "train_hover.py"


def test_train_hover_runs_with_a_tiny_budget(tmp_path):
    result = subprocess.run(
        [sys.executable, str(EXAMPLE), "--steps", "512", "--envs", "8", "--out", str(tmp_path)],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "mean position error" in result.stdout
    assert (tmp_path / "policy.zip").exists() and (tmp_path / "learning_curve.png").exists()
