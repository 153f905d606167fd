"""What the flock's plots show: every line within its axes, start and end on the map."""

from __future__ import annotations

from pathlib import Path

import matplotlib.figure
import numpy as np
import pytest

from aeroswarm import load_scenario
from aeroswarm.io.flock_plots import swarm_plot
from aeroswarm.io.maps import map_plots
from aeroswarm.io.recorder import Recording
from aeroswarm.scenarios.run_folder import run_to_folder


@pytest.fixture(scope="module")
def flock_run(tmp_path_factory) -> Path:
    """A fast flock through the gap between the spheres (the obstacles start far away)."""
    config = load_scenario("flocking", sets=["fidelity=fast", "duration=30", "video=false",
                                             "plots=false"])  # fmt: skip
    return run_to_folder(config, name="flocking", out=tmp_path_factory.mktemp("run") / "r").folder


@pytest.fixture
def saved_figures(monkeypatch) -> list:
    """The figures the plots save, kept for inspection."""
    figures, save = [], matplotlib.figure.Figure.savefig

    def keep(figure, *args, **kwargs):
        figures.append(figure)
        return save(figure, *args, **kwargs)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", keep)
    return figures


def test_every_line_of_the_swarm_plot_stays_within_its_axes(flock_run, saved_figures, tmp_path):
    recording = Recording.load(flock_run / "recording.h5")
    swarm_plot(flock_run / "metrics.csv", recording, tmp_path / "swarm.png")
    (figure,) = saved_figures
    labels = set()
    for axis in figure.axes:
        bottom, top = axis.get_ylim()
        for line in axis.get_lines():
            values = np.asarray(line.get_ydata(), dtype=float)
            values = values[np.isfinite(values)]
            labels.add(line.get_label())
            assert np.all((values >= bottom) & (values <= top)), line.get_label()
    assert {"nearest obstacle (right)", "union", "safety"} <= labels


def test_the_map_marks_where_the_drones_start_and_end(flock_run, saved_figures, tmp_path):
    recording = Recording.load(flock_run / "recording.h5")
    map_plots(recording, tmp_path)
    top = saved_figures[0].axes[0]
    handles, labels = top.get_legend_handles_labels()
    assert {"start", "end"} <= set(labels)
    ends = dict(zip(labels, handles, strict=True))["end"]
    final = recording.group()["position_ned"][-1]
    north = np.asarray(ends.get_ydata(), dtype=float)
    assert np.allclose(north, final[: north.size, 0])


def test_the_map_legend_sits_where_no_track_passes(flock_run, saved_figures, tmp_path):
    recording = Recording.load(flock_run / "recording.h5")
    map_plots(recording, tmp_path)
    top = saved_figures[0].axes[0]
    box = top.get_legend().get_window_extent()
    positions = recording.group()["position_ned"][:, :25]
    points = top.transData.transform(positions[:, :, [1, 0]].reshape(-1, 2))
    inside = (
        (points[:, 0] > box.x0)
        & (points[:, 0] < box.x1)
        & (points[:, 1] > box.y0)
        & (points[:, 1] < box.y1)
    )
    assert not inside.any()
