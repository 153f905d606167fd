"""Map plots of a recording: buildings, waypoints, planned paths, RRT trees and tracks.

Everything comes from the recording (its ``static/`` geometry and the tracks), so a run
folder can be plotted again without the simulation. East is drawn to the right and
north up, as on a map.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from aeroswarm.io.plots import COLORS, _matplotlib
from aeroswarm.io.recorder import Recording

MAX_TRACKS = 25  # tracks drawn per group (the first drones)


def _planned(static: dict, group: str) -> np.ndarray | None:
    """The first drone's planned route (K, 3) NED: Dubins curves sampled, else the polyline."""
    key = f"{group}/waypoints_ned"
    if key not in static:
        return None
    count = int(static[f"{group}/waypoint_counts"][0])
    points = static[key][0, :count]
    mode = static.get(f"{group}/path_mode", b"")
    if bytes(mode) != b"dubins" or count < 2:
        return points
    from aeroswarm.guidance import dubins_paths, dubins_points

    courses = static[f"{group}/waypoint_courses"][0, :count]
    radius = float(static.get(f"{group}/turn_radius", np.nan))
    if not np.isfinite(radius):
        return points
    words = bytes(static.get(f"{group}/dubins_words", b"csc")).decode()  # csc: older runs
    paths = dubins_paths(points[:-1], courses[:-1], points[1:], courses[1:], radius, words)
    return dubins_points(paths, 24).reshape(-1, 3)


def _boxes(axis, buildings: np.ndarray) -> None:
    from matplotlib.patches import Circle, Rectangle

    if buildings.size == 0:
        return
    tallest = max(float(buildings["height"].max()), 1e-9)
    cmap = _matplotlib().get_cmap("Greys")
    for building in buildings:
        shade = cmap(0.25 + 0.6 * building["height"] / tallest)
        if building["radius"] > 0:
            patch = Circle((building["east"], building["north"]), building["radius"], color=shade)
        else:
            patch = Rectangle(
                (
                    building["east"] - building["half_width"],
                    building["north"] - building["half_length"],
                ),
                2 * building["half_width"],
                2 * building["half_length"],
                color=shade,
            )
        axis.add_patch(patch)
        if len(buildings) <= 80:
            axis.text(
                building["east"],
                building["north"],
                f"{building['height']:.0f} m",
                ha="center",
                va="center",
                fontsize=7,
                clip_on=True,
                color="white" if building["height"] > 0.5 * tallest else "black",
            )


def obstacles_top(axis, static: dict) -> None:
    """Buildings, spheres and cylinders of ``static`` seen from above."""
    from matplotlib.patches import Circle

    _boxes(axis, static.get("buildings", np.zeros(0)))
    shapes = [(row[1], row[0], row[3]) for row in static.get("spheres", ())]
    shapes += [(row[1], row[0], row[2]) for row in static.get("cylinders", ())]
    for k, (east, north, radius) in enumerate(shapes):
        axis.add_patch(
            Circle(
                (east, north),
                radius,
                facecolor="0.55",
                edgecolor="0.25",
                alpha=0.6,
                label="obstacles" if k == 0 else None,
            )
        )


def _obstacles_3d(axis, static: dict) -> None:
    _solid_boxes(axis, static.get("buildings", np.zeros(0, dtype=[("height", float)])))
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 30), np.linspace(0, np.pi, 16))
    for north, east, altitude, radius in static.get("spheres", ()):
        axis.plot_surface(
            east + radius * np.cos(u) * np.sin(v),
            north + radius * np.sin(u) * np.sin(v),
            altitude + radius * np.cos(v),
            color="0.55",
            alpha=0.35,
            linewidth=0,
        )
    angle = np.linspace(0, 2 * np.pi, 30)
    for north, east, radius, height in static.get("cylinders", ()):
        top = height if np.isfinite(height) else axis.get_zlim()[1]
        axis.plot_surface(
            np.tile(east + radius * np.cos(angle), (2, 1)),
            np.tile(north + radius * np.sin(angle), (2, 1)),
            np.repeat(np.array([[0.0], [top]]), angle.size, axis=1),
            color="0.55",
            alpha=0.35,
            linewidth=0,
        )


def _track_colors(color: str, count: int) -> np.ndarray:
    """(count, 4) RGBA: the first drone's track stronger than the others'."""
    from matplotlib.colors import to_rgba

    colors = np.tile(to_rgba(color, 0.5), (count, 1))
    colors[:1, 3] = 0.9
    return colors


def _drawn_points(axis) -> np.ndarray:
    """(P, 2) data x, y of what ``axis`` shows: line and collection vertices (at most
    about 20,000 of them, evenly taken) and the outlines of its patches."""
    parts = [line.get_xydata() for line in axis.get_lines()]
    parts += [np.concatenate(c.get_segments()) for c in axis.collections if c.get_segments()]
    step = max(1, sum(map(len, parts)) // 20_000)
    parts = [part[::step] for part in parts]
    parts += [p.get_patch_transform().transform(p.get_path().vertices) for p in axis.patches]
    return np.concatenate(parts) if parts else np.zeros((0, 2))


def _quiet_corner(axis) -> str:
    """The corner of ``axis`` where the fewest drawn points lie: where a legend hides the
    least (matplotlib's ``loc="best"`` tests every vertex, seconds for many tracks)."""
    points = _drawn_points(axis)
    (x0, x1), (y0, y1) = axis.get_xlim(), axis.get_ylim()
    u = (points[:, 0] - x0) / (x1 - x0)
    v = (points[:, 1] - y0) / (y1 - y0)
    counts = {
        "upper right": np.count_nonzero((u > 0.6) & (v > 0.7)),
        "upper left": np.count_nonzero((u < 0.4) & (v > 0.7)),
        "lower left": np.count_nonzero((u < 0.4) & (v < 0.3)),
        "lower right": np.count_nonzero((u > 0.6) & (v < 0.3)),
    }
    return min(counts, key=counts.get)


def _top_view(axis, recording: Recording, max_tracks: int) -> None:
    from matplotlib.collections import LineCollection

    static = recording.static
    obstacles_top(axis, static)
    for k, group in enumerate(recording.groups):
        color = COLORS[k % len(COLORS)]
        tree, parent = static.get(f"{group}/tree_ned"), static.get(f"{group}/tree_parent")
        if tree is not None and len(tree) > 1:
            child = np.flatnonzero(parent >= 0)
            segments = np.stack([tree[child][:, [1, 0]], tree[parent[child]][:, [1, 0]]], axis=1)
            axis.add_collection(
                LineCollection(segments, colors="tab:olive", lw=0.5, alpha=0.5, label="RRT tree")
            )
        planned = _planned(static, group)
        if planned is not None:
            axis.plot(planned[:, 1], planned[:, 0], "--", color="black", lw=1.2, label="planned")
            count = int(static[f"{group}/waypoint_counts"][0])
            waypoints = static[f"{group}/waypoints_ned"][0, :count]
            axis.plot(
                waypoints[:, 1],
                waypoints[:, 0],
                "s",
                color="black",
                ms=5,
                mfc="white",
                label="waypoints",
            )
        positions = recording.group(group)["position_ned"]
        drawn = min(positions.shape[1], max_tracks)
        tracks = np.moveaxis(positions[:, :drawn][:, :, [1, 0]], 1, 0)  # (drone, time, 2)
        axis.add_collection(
            LineCollection(
                tracks, colors=_track_colors(color, drawn), lw=1.2, label=f"{group} track"
            )
        )
        first, last = positions[0, :drawn], positions[-1, :drawn]
        axis.plot(first[:, 1], first[:, 0], "o", color=color, ms=4, ls="none",
                  label="start" if k == 0 else None)  # fmt: skip
        axis.plot(last[:, 1], last[:, 0], "D", color=color, ms=5, mfc="white", ls="none",
                  label="end" if k == 0 else None)  # fmt: skip
    axis.set_aspect("equal")
    axis.set_xlabel("east [m]")
    axis.set_ylabel("north [m]")
    axis.grid(alpha=0.3)
    axis.autoscale_view()
    axis.legend(fontsize=8, loc=_quiet_corner(axis), framealpha=0.8)


def _solid_boxes(axis, buildings: np.ndarray) -> None:
    for building in buildings:
        if building["height"] <= 0:
            continue
        if building["radius"] > 0:
            angle = np.linspace(0, 2 * np.pi, 24)
            z = np.array([0.0, building["height"]])
            east = building["east"] + building["radius"] * np.cos(angle)
            north = building["north"] + building["radius"] * np.sin(angle)
            axis.plot_surface(
                np.tile(east, (2, 1)),
                np.tile(north, (2, 1)),
                np.repeat(z[:, None], angle.size, axis=1),
                color="0.6",
                alpha=0.5,
                linewidth=0,
            )
        else:
            axis.bar3d(
                building["east"] - building["half_width"],
                building["north"] - building["half_length"],
                0.0,
                2 * building["half_width"],
                2 * building["half_length"],
                building["height"],
                color="0.65",
                alpha=0.35,
                shade=True,
            )


def map_plots(
    recording: Recording, folder: Path, *, title: str = "", max_tracks: int = MAX_TRACKS
) -> list[Path]:
    """``map.png`` (top-down) and ``map_3d.png`` with the first ``max_tracks`` tracks of
    each group; returns their paths."""
    plt = _matplotlib()
    folder.mkdir(parents=True, exist_ok=True)
    figure, axis = plt.subplots(figsize=(8.5, 8.5))
    _top_view(axis, recording, max_tracks)
    axis.set_title(title or "map", fontsize=11)
    figure.subplots_adjust(left=0.09, right=0.98, bottom=0.06, top=0.96)  # no tight_layout: slow
    top = folder / "map.png"
    figure.savefig(top, dpi=110)
    plt.close(figure)

    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    figure = plt.figure(figsize=(9, 7.5))
    axis = figure.add_subplot(projection="3d")
    for k, group in enumerate(recording.groups):
        color = COLORS[k % len(COLORS)]
        planned = _planned(recording.static, group)
        if planned is not None:
            axis.plot(planned[:, 1], planned[:, 0], -planned[:, 2], "--", color="black", lw=1.0)
        positions = recording.group(group)["position_ned"]
        drawn = min(positions.shape[1], max_tracks)
        tracks = np.moveaxis(positions[:, :drawn] * [1.0, 1.0, -1.0], 1, 0)[:, :, [1, 0, 2]]
        axis.add_collection3d(Line3DCollection(tracks, colors=_track_colors(color, drawn), lw=1.1))
        points = tracks.reshape(-1, 3)
        axis.auto_scale_xyz(points[:, 0], points[:, 1], points[:, 2], had_data=k > 0)
    _obstacles_3d(axis, recording.static)
    if "spheres" in recording.static:
        axis.set_aspect("equal")  # round spheres
    axis.set_xlabel("east [m]")
    axis.set_ylabel("north [m]")
    axis.set_zlabel("altitude [m]")
    axis.set_title(title or "map", fontsize=11)
    figure.subplots_adjust(left=0.0, right=0.97, bottom=0.03, top=0.97)
    three_d = folder / "map_3d.png"
    figure.savefig(three_d, dpi=110)
    plt.close(figure)
    return [top, three_d]
