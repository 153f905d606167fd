"""``aeroswarm replay``: a run folder in the viewer, or as one standalone HTML file."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from typer.testing import CliRunner

from aeroswarm.cli import app
from aeroswarm.gui.access import open_server
from aeroswarm.gui.replay import ReplayViewer, load_run
from aeroswarm.gui.scene import to_view


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    folder = tmp_path_factory.mktemp("replay") / "run"
    sets = ["fidelity=fast", "drones=9", "duration=4", "video=false", "plots=false"]
    args = ["run", "flocking", *[x for s in sets for x in ("--set", s)], "--out", str(folder)]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    return folder


def test_html_replay_holds_the_tracks_in_the_view_frame(run_dir, tmp_path):
    out = tmp_path / "flight.html"
    result = CliRunner().invoke(app, ["replay", str(run_dir), "--html", str(out)])
    assert result.exit_code == 0, result.output
    text = out.read_text()
    data = json.loads(re.search(r"const D = (\{.*?\});\n", text, re.S).group(1))
    recording = load_run(run_dir)
    first = np.array(data["groups"][0]["frames"][0])
    expected = to_view(recording.group()["position_ned"][0])
    np.testing.assert_allclose(first, expected, atol=0.006)  # to the centimetre
    assert data["time"][-1] == pytest.approx(recording.time[-1], abs=1e-3)
    assert len(data["spheres"]) == 2  # the squeeze obstacles


def test_replay_of_a_folder_without_recording_is_a_clear_error(tmp_path):
    result = CliRunner().invoke(app, ["replay", str(tmp_path), "--html", "x.html"])
    assert result.exit_code == 2
    assert "not a run folder" in result.output


def test_viewer_moves_the_drones_to_the_chosen_sample(run_dir):
    server, _ = open_server("127.0.0.1", 0, label="test")
    recording = load_run(run_dir)
    viewer = ReplayViewer(server, recording, "test")
    try:
        viewer.playing.value = False
        middle = recording.time.size // 2
        viewer.slider.value = middle  # as the page's slider does
        viewer.show(middle)
        handle = viewer.view.drones["point_masses"]
        expected = to_view(recording.group()["position_ned"][middle])
        np.testing.assert_allclose(handle.batched_positions, expected, atol=1e-4)
    finally:
        viewer.close()
        server.stop()


def test_replay_on_a_busy_port_is_an_error_naming_the_port(run_dir):
    from .test_access import busy_port_error

    result, port = busy_port_error("replay", str(run_dir))
    assert result.returncode == 2
    assert result.stderr.splitlines() == [
        f"error: --port {port}: 127.0.0.1:{port} is already in use "
        "(choose another port, or --port 0 for a free one)"
    ]
