"""Plots of a flock: its measures over time (``swarm.png``) and the flight (``flight.gif``).

The measures come from a run folder's ``metrics.csv`` (one row per metrics sample, the
columns of :func:`aeroswarm.swarm.metrics.swarm_metrics`), the flight from the
recording (positions of every drone and the ``static/`` obstacles).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from aeroswarm.io.maps import obstacles_top
from aeroswarm.io.plots import COLORS, _matplotlib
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
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return path


def flight_gif(recording: Recording, path: Path, *, title: str = "", fps: int = 12) -> Path:
    """``flight.gif``: the flock seen from above by a camera that follows its centre, with
    the obstacles and a short tail behind each agent; an MP4 (H.264, with imageio-ffmpeg's
    encoder) when ``path`` ends in ``.mp4``."""
    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter

    plt = _matplotlib()
    time = recording.time
    frames = np.unique(np.linspace(0, time.size - 1, min(GIF_FRAMES, time.size)).astype(int))
    period = float(np.median(np.diff(time))) if time.size > 1 else 1.0
    tail = max(1, round(TAIL_S / period))
    tracks = {
        group: recording.group(group)["position_ned"][:, :GIF_AGENTS] for group in recording.groups
    }
    figure, axis = plt.subplots(figsize=(6.4, 6.4))
    obstacles_top(axis, recording.static)
    horizontal = np.concatenate([track[frames, :, :2] for track in tracks.values()], axis=1)
    centres = np.nanmean(horizontal, axis=1)  # the camera follows the flock's centre
    offsets = np.linalg.norm(horizontal - centres[:, None], axis=2)
    half = 1.3 * np.nanmax(np.nanpercentile(offsets, 95, axis=1)) + 10.0  # strays may leave
    axis.set_aspect("equal")
    axis.set_xlabel("east [m]")
    axis.set_ylabel("north [m]")
    axis.grid(alpha=0.3)
    size = 12 if max(t.shape[1] for t in tracks.values()) <= 200 else 3
    dots, tails = [], []
    for k, group in enumerate(tracks):
        color = COLORS[k % len(COLORS)]
        dots.append(axis.scatter([], [], s=size, color=color, zorder=3, label=group))
        tails.append(axis.plot([], [], color=color, lw=0.8, alpha=0.6)[0])
    label = axis.set_title("")

    def draw(index: int):
        frame = frames[index]
        axis.set_xlim(centres[index, 1] - half, centres[index, 1] + half)
        axis.set_ylim(centres[index, 0] - half, centres[index, 0] + half)
        for dot, line, track in zip(dots, tails, tracks.values(), strict=True):
            dot.set_offsets(track[frame][:, [1, 0]])
            recent = track[max(0, frame - tail) : frame + 1]
            gap = np.full((1, recent.shape[1], 3), np.nan)  # breaks the line between agents
            lines = np.concatenate([recent, gap]).transpose(1, 0, 2).reshape(-1, 3)
            line.set_data(lines[:, 1], lines[:, 0])
        label.set_text(f"{title}\nt = {time[frame]:.1f} s" if title else f"t = {time[frame]:.1f} s")
        return [*dots, *tails, label]

    animation = FuncAnimation(figure, draw, frames=frames.size, blit=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".mp4":
        import imageio_ffmpeg
        import matplotlib

        matplotlib.rcParams["animation.ffmpeg_path"] = imageio_ffmpeg.get_ffmpeg_exe()
        writer = FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
    else:
        writer = PillowWriter(fps=fps)
    animation.save(path, writer=writer, dpi=80)
    plt.close(figure)
    return path
