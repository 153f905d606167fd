"""Plots of a flock: its measures over time (``swarm.png``) and the flight (``flight.gif``).

The measures come from a run folder's ``metrics.csv`` (one row per metrics sample, the
columns of :func:`aeroswarm.swarm.metrics.swarm_metrics`), the flight from the
recording (positions of every drone and the ``static/`` obstacles). The GIF's frames
are drawn straight into pixels (:mod:`aeroswarm.io.raster`): a matplotlib figure
redrawn per frame took seconds per hundred frames.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from aeroswarm.io.plots import COLORS, _matplotlib
from aeroswarm.io.raster import (
    GREY_EDGE,
    GREY_FILL,
    INK,
    TABLEAU,
    WHITE,
    TopFrame,
    axes_background,
    blend,
    grey,
    write_animation,
)
from aeroswarm.io.recorder import Recording

GIF_FRAMES = 120  # at most, spread over the run
GIF_AGENTS = 2000  # at most, drawn (the first ones)
TAIL_S = 3.0  # s of track behind each agent


def read_metrics(path: Path) -> dict[str, np.ndarray]:
    """``metrics.csv`` as columns of floats."""
    with Path(path).open(newline="") as file:
        rows = list(csv.DictReader(file))
    return {key: np.array([float(row[key]) for row in rows]) for key in rows[0]} if rows else {}


def swarm_plot(metrics_csv: Path, recording: Recording, path: Path, *, title: str = "") -> Path:
    """``swarm.png``: distances against the collision threshold, speed, order measures,
    connectivity and neighbour count over time."""
    plt = _matplotlib()
    columns = read_metrics(metrics_csv)
    time = columns["time_s"]
    radius = float(recording.static.get("collision_radius", np.nan))
    figure, axes = plt.subplots(2, 2, figsize=(12, 8), sharex=True)
    (distances, speeds), (orders, graph) = axes

    distances.plot(time, columns["distance_min"], color=COLORS[3], label="min")
    distances.plot(time, columns["distance_mean"], color=COLORS[0], label="mean")
    distances.plot(time, columns["distance_max"], color=COLORS[2], label="max (neighbours)")
    if np.isfinite(radius):
        distances.axhline(
            2 * radius, color="black", ls="--", lw=1.0, label=f"collision 2 r_c = {2 * radius:g} m"
        )
    neighbours = columns["distance_max"][np.isfinite(columns["distance_max"])]
    top = 1.5 * neighbours.max() if neighbours.size else None
    distances.set_ylim(0, max(top, 4 * radius) if top and np.isfinite(radius) else top)
    distances.set_ylabel("inter-agent distance [m]")
    distances.set_title("distances")
    handles, labels = distances.get_legend_handles_labels()
    near = columns["obstacle_distance_min"]
    if np.isfinite(near).any():  # on its own scale: obstacles may be far away
        obstacle = distances.twinx()
        obstacle.plot(time, near, color=COLORS[1], lw=1.0, label="nearest obstacle (right)")
        obstacle.set_ylim(0, 1.05 * np.nanmax(near))
        obstacle.set_ylabel("distance to the nearest obstacle [m]")
        more_handles, more_labels = obstacle.get_legend_handles_labels()
        handles, labels = handles + more_handles, labels + more_labels
    distances.legend(handles, labels, fontsize=8, loc="best")

    mean, spread = columns["speed_mean"], columns["speed_std"]
    speeds.plot(time, mean, color=COLORS[0], label="mean")
    speeds.fill_between(
        time, mean - spread, mean + spread, color=COLORS[0], alpha=0.25, label="± 1 sd"
    )
    speeds.set_ylim(bottom=0)
    speeds.set_ylabel("speed [m/s]")
    speeds.set_title("speed")

    # Union and safety often sit at 1 together: dashes and a wider line keep both seen.
    styles = (("-", 1.5), ("-", 1.5), ("-", 3.0), ("--", 1.5))
    for k, key in enumerate(("order", "polarization", "union", "safety")):
        style, width = styles[k]
        orders.plot(time, columns[key], color=COLORS[k], ls=style, lw=width, label=key)
    orders.set_ylim(-0.05, 1.05)
    orders.set_title("order, polarization, union, safety")

    graph.plot(time, columns["connectivity"], color=COLORS[0], label="connectivity λ₂/N")
    graph.set_ylabel("λ₂/N")
    count = graph.twinx()
    count.plot(time, columns["neighbors_mean"], color=COLORS[1], label="neighbours (mean)")
    count.set_ylabel("neighbours")
    count.set_ylim(bottom=0)
    graph.set_title("connectivity")
    handles, labels = graph.get_legend_handles_labels()
    more_handles, more_labels = count.get_legend_handles_labels()
    graph.legend(handles + more_handles, labels + more_labels, fontsize=8, loc="best")

    for axis in (speeds, orders):
        axis.legend(fontsize=8, loc="best")
    for axis in axes.flat:
        axis.grid(alpha=0.3)
    for axis in axes[1]:
        axis.set_xlabel("time [s]")
    figure.suptitle(title or "flock", fontsize=12)
    # Fixed margins (room for the twin axes' labels): tight_layout costs a whole draw.
    figure.subplots_adjust(left=0.055, right=0.945, bottom=0.07, top=0.92, wspace=0.3, hspace=0.12)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return path


@dataclass(frozen=True)
class Camera:
    """Where ``flight.gif`` looks: the recorded samples it shows (``frames``), the flock's
    centre at each (F, 2) north, east in m, and the half-width of the view in m."""

    frames: np.ndarray
    centres: np.ndarray
    half: float


def flight_camera(recording: Recording) -> Camera:
    """A camera that follows the flock's centre, wide enough for 95 % of it at every
    frame (strays may leave the view)."""
    time = recording.time
    frames = np.unique(np.linspace(0, time.size - 1, min(GIF_FRAMES, time.size)).astype(int))
    horizontal = np.concatenate(
        [
            recording.group(group)["position_ned"][frames, :GIF_AGENTS, :2]
            for group in recording.groups
        ],
        axis=1,
    )
    centres = np.nanmean(horizontal, axis=1)
    offsets = np.linalg.norm(horizontal - centres[:, None], axis=2)
    half = 1.3 * float(np.nanmax(np.nanpercentile(offsets, 95, axis=1))) + 10.0
    return Camera(frames, centres, half)


def _obstacles(frame: TopFrame, static: dict) -> None:
    """Buildings (shaded by height, labelled when few), spheres and cylinders from above."""
    buildings = static.get("buildings", np.zeros(0))
    if buildings.size:
        tallest = max(float(buildings["height"].max()), 1e-9)
        shades = [grey(0.25 + 0.6 * height / tallest) for height in buildings["height"]]
        round_ = buildings["radius"] > 0
        boxes = buildings[~round_]
        frame.boxes(boxes["north"], boxes["east"], boxes["half_length"], boxes["half_width"],
                    [shade for shade, r in zip(shades, round_, strict=True) if not r])  # fmt: skip
        towers = buildings[round_]
        frame.circles(towers["north"], towers["east"], towers["radius"],
                      [shade for shade, r in zip(shades, round_, strict=True) if r])  # fmt: skip
        if len(buildings) <= 80:
            for building in buildings:
                colour = WHITE if building["height"] > 0.5 * tallest else INK
                frame.label(building["north"], building["east"], f"{building['height']:.0f} m",
                            7, colour)  # fmt: skip
    shapes = [(row[0], row[1], row[3]) for row in static.get("spheres", ())]
    shapes += [(row[0], row[1], row[2]) for row in static.get("cylinders", ())]
    if shapes:
        north, east, radius = np.array(shapes, dtype=np.float64).T
        frame.circles(north, east, radius, GREY_FILL, GREY_EDGE)


def flight_frames(recording: Recording, *, title: str = "") -> list[Image.Image]:
    """The frames of ``flight.gif`` (RGB images): the flock from above, camera on its
    centre (:func:`flight_camera`), obstacles, a tail of ``TAIL_S`` behind each agent."""
    time = recording.time
    camera = flight_camera(recording)
    period = float(np.median(np.diff(time))) if time.size > 1 else 1.0
    tail = max(1, round(TAIL_S / period))
    tracks = [recording.group(group)["position_ned"][:, :GIF_AGENTS] for group in recording.groups]
    colours = [TABLEAU[COLORS[k % len(COLORS)]] for k in range(len(tracks))]
    many = max(track.shape[1] for track in tracks) > 200
    dot = 3.0 if many else 5.0  # px: matplotlib's scatter of s = 3 or 12 pt² with its edge
    legend = list(zip(recording.groups, colours, strict=True)) if len(tracks) > 1 else []
    background = axes_background("east [m]", "north [m]", title)
    frames, area = [], None
    for index, sample in enumerate(camera.frames):
        frame = TopFrame(*camera.centres[index], camera.half, area)
        area = frame.area
        _obstacles(frame, recording.static)
        for track, colour in zip(tracks, colours, strict=True):
            recent = track[max(0, sample - tail) : sample + 1]
            frame.polylines(recent[:, :, 0], recent[:, :, 1], 0.9, blend(colour, 0.6))
        for track, colour in zip(tracks, colours, strict=True):
            frame.discs(track[sample, :, 0], track[sample, :, 1], dot, colour)
        frame.legend(legend)
        frames.append(frame.image(background, f"t = {time[sample]:.1f} s"))
    return frames


def flight_gif(recording: Recording, path: Path, *, title: str = "", fps: int = 12) -> Path:
    """``flight.gif``: the flock seen from above by a camera that follows its centre, with
    the obstacles and a short tail behind each agent (:func:`flight_frames`); an MP4
    (H.264, with imageio-ffmpeg's encoder) when ``path`` ends in ``.mp4``."""
    inks = [TABLEAU[COLORS[k % len(COLORS)]] for k in range(len(recording.groups))]
    return write_animation(flight_frames(recording, title=title), path, fps, inks)
