"""The 3D view: ground, buildings, obstacles, paths, drones and trails, drawn with viser.

The scene's frame is x east, y north, z up (viser's z-up world); NED positions map to
(p_e, p_n, −p_d). A drone's attitude (body FRD → NED) maps to the view by
q_view = q_M ⊗ q ⊗ q_F, with q_M the NED → view rotation (180° about (1, 1, 0)/√2) and
q_F the mesh's FLU → FRD turn (180° about x). Up to ``MESH_LIMIT`` drones are drawn as
oriented quadcopter or aircraft models (one instanced mesh per group); more as a point
cloud, one point per drone, which a browser draws at 10⁵–10⁶ points.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

MESH_LIMIT = 300  # drones per group drawn as models; more are points
TRAIL_DRONES = 20  # drones per group with a trail
TRAIL_SAMPLES = 90  # view updates a trail remembers
STATUS_COLORS = np.array(
    [[40, 110, 230], [130, 130, 130], [220, 40, 40], [160, 40, 160]], dtype=np.uint8
)  # flying, landed, crashed, diverged
GROUP_COLORS = ((40, 110, 230), (230, 120, 20), (40, 160, 80), (150, 60, 190))
_Q_NED_TO_VIEW = np.array([0.0, math.sqrt(0.5), math.sqrt(0.5), 0.0])
_Q_FLU_TO_FRD = np.array([0.0, 1.0, 0.0, 0.0])


def to_view(position_ned: np.ndarray) -> np.ndarray:
    """NED positions (N, 3) [m] in the view's frame (east, north, up)."""
    p = np.asarray(position_ned, dtype=np.float64)
    return np.column_stack([p[:, 1], p[:, 0], -p[:, 2]])


def framing(snapshot: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """A camera that shows the whole flock of a snapshot: its position and the point it
    looks at (the drones' mean position), in the view's frame [m]; behind (south-west of)
    and above the centre, as far as the flock is wide (at least 25 m)."""
    points = np.concatenate([to_view(g["position_ned"]) for g in snapshot["groups"].values()])
    centre = points.mean(axis=0)
    spread = float(np.ptp(points[:, :2], axis=0).max()) + 20.0
    return centre + np.array([-0.5, -1.0, 0.45]) * max(spread, 25.0), centre


def _multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products of quaternions (…, 4) (w, x, y, z)."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def attitude_to_view(quaternion: np.ndarray) -> np.ndarray:
    """Attitudes body → NED (N, 4) as rotations of an FLU mesh in the view (N, 4)."""
    return _multiply(_multiply(_Q_NED_TO_VIEW, np.asarray(quaternion)), _Q_FLU_TO_FRD)


def heading_quaternions(velocity_ned: np.ndarray) -> np.ndarray:
    """View rotations (N, 4) that point an FLU mesh along each horizontal velocity."""
    yaw = np.arctan2(velocity_ned[:, 1], velocity_ned[:, 0])
    body = np.column_stack([np.cos(yaw / 2), 0 * yaw, 0 * yaw, np.sin(yaw / 2)])
    return attitude_to_view(body)


def _box(center, size) -> tuple[np.ndarray, np.ndarray]:
    cx, cy, cz = center
    sx, sy, sz = (s / 2 for s in size)
    corners = np.array(
        [[cx + i * sx, cy + j * sy, cz + k * sz] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)]
    )
    faces = np.array(
        [
            [0, 2, 1],
            [1, 2, 3],
            [4, 5, 6],
            [5, 7, 6],
            [0, 1, 4],
            [1, 5, 4],
            [2, 6, 3],
            [3, 6, 7],
            [0, 4, 2],
            [2, 4, 6],
            [1, 3, 5],
            [3, 7, 5],
        ]
    )
    return corners, faces


def _merge(parts) -> tuple[np.ndarray, np.ndarray]:
    vertices, faces, offset = [], [], 0
    for v, f in parts:
        vertices.append(v)
        faces.append(f + offset)
        offset += len(v)
    return np.concatenate(vertices).astype(np.float32), np.concatenate(faces).astype(np.uint32)


def quadcopter_mesh(span: float) -> tuple[np.ndarray, np.ndarray]:
    """An "x" quadcopter (two arms, four rotors, a nose marker), ``span`` [m] between
    opposite rotors' centres along each side, FLU."""
    arm, thick = span / math.sqrt(2.0), span * 0.06  # half the arm length
    parts = []
    for angle in (45.0, -45.0):
        c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))
        v, f = _box((0, 0, 0), (arm * 2, thick, thick))
        v = v @ np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])
        parts.append((v, f))
    rotor = span * 0.28
    for x, y in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        parts.append(_box((x * span / 2, y * span / 2, thick), (rotor, rotor, thick / 3)))
    parts.append(_box((span * 0.3, 0, 0), (span * 0.25, thick * 2, thick * 2)))  # nose
    return _merge(parts)


def aircraft_mesh(span: float) -> tuple[np.ndarray, np.ndarray]:
    """A flat aircraft (fuselage, wing, tailplane, fin) of wing ``span`` [m], FLU."""
    parts = [
        _box((0, 0, 0), (span * 0.8, span * 0.08, span * 0.08)),
        _box((span * 0.05, 0, 0), (span * 0.18, span, span * 0.02)),
        _box((-span * 0.35, 0, 0), (span * 0.1, span * 0.35, span * 0.02)),
        _box((-span * 0.35, 0, span * 0.07), (span * 0.1, span * 0.02, span * 0.14)),
    ]
    return _merge(parts)


SHAPES = {
    "quadcopter": (quadcopter_mesh, 2.5),
    "point": (quadcopter_mesh, 2.5),
    "aircraft": (aircraft_mesh, 8.0),
}
"""How each vehicle shape (``VehicleGroup.shape``) is drawn: its mesh and span [m]."""


class SceneView:
    """What one viser server shows of a run: static geometry once, drones every update."""

    def __init__(self, server: Any) -> None:
        self.server = server
        self.handles: list[Any] = []
        self.drones: dict[str, Any] = {}
        self.trails: dict[str, list[np.ndarray]] = {}
        self.trail_handles: dict[str, Any] = {}
        self.show_trails = True
        self.follow = False

    def clear(self) -> None:
        for handle in [*self.handles, *self.drones.values(), *self.trail_handles.values()]:
            handle.remove()
        self.handles, self.drones, self.trails, self.trail_handles = [], {}, {}, {}

    def draw_static(self, static: dict[str, np.ndarray], extent_m: float) -> None:
        """Ground grid, buildings, spheres, cylinders, waypoints, paths and RRT trees."""
        scene = self.server.scene
        size = float(max(extent_m, 100.0))
        centre = (0.0, 0.0, 0.0)
        if "map_extent" in static:
            n0, n1, e0, e1 = (float(v) for v in static["map_extent"])
            size = max(n1 - n0, e1 - e0)
            centre = ((e0 + e1) / 2, (n0 + n1) / 2, 0.0)
        cell = 10.0 ** math.floor(math.log10(max(size / 10.0, 1.0)))
        self.handles.append(
            scene.add_grid(
                "/ground",
                width=size,
                height=size,
                cell_size=cell,
                section_size=cell * 5,
                position=centre,
            )
        )
        for k, b in enumerate(static.get("buildings", [])):
            height = float(b["height"])
            if height <= 0:
                continue
            position = (float(b["east"]), float(b["north"]), height / 2)
            if int(b["shape"]) == 1:  # cylinder
                handle = scene.add_cylinder(
                    f"/buildings/{k}",
                    radius=float(b["radius"]),
                    height=height,
                    color=(170, 170, 180),
                    position=position,
                )
            else:
                size3 = (2 * float(b["half_width"]), 2 * float(b["half_length"]), height)
                handle = scene.add_box(
                    f"/buildings/{k}", dimensions=size3, color=(170, 170, 180), position=position
                )
            self.handles.append(handle)
        for k, (north, east, altitude, radius) in enumerate(static.get("spheres", [])):
            self.handles.append(
                scene.add_icosphere(
                    f"/obstacles/sphere_{k}",
                    radius=float(radius),
                    color=(200, 120, 60),
                    position=(east, north, altitude),
                )
            )
        for k, (north, east, radius, height) in enumerate(static.get("cylinders", [])):
            height = float(height) if math.isfinite(height) else 200.0
            self.handles.append(
                scene.add_cylinder(
                    f"/obstacles/cylinder_{k}",
                    radius=float(radius),
                    height=height,
                    color=(200, 120, 60),
                    position=(east, north, height / 2),
                )
            )
        self._draw_paths(static)

    def _draw_paths(self, static: dict[str, np.ndarray]) -> None:
        scene = self.server.scene
        for key, array in static.items():
            group = key.split("/")[0]
            if key.endswith("/waypoints_ned"):
                count = int(static[f"{group}/waypoint_counts"][0])
                points = to_view(array[0, :count])
                if count >= 2:
                    segments = np.stack([points[:-1], points[1:]], axis=1)
                    self.handles.append(
                        self._lines(f"/paths/{group}", segments, (40, 160, 80), 2.0)
                    )
                self.handles.append(
                    scene.add_point_cloud(
                        f"/paths/{group}_waypoints", points, colors=(40, 160, 80), point_size=3.0
                    )
                )
            if key.endswith("/tree_ned"):
                parents = static[f"{group}/tree_parent"]
                child = np.flatnonzero(parents >= 0)
                if child.size:
                    segments = np.stack(
                        [to_view(array[parents[child]]), to_view(array[child])], axis=1
                    )
                    self.handles.append(
                        self._lines(f"/paths/{group}_tree", segments, (150, 150, 150), 1.0)
                    )

    def _lines(self, name: str, segments: np.ndarray, color: tuple, thickness: float) -> Any:
        """Line segments (M, 2, 3) in the view's frame, ``thickness`` in screen pixels."""
        return self.server.scene.add_line_segments(
            name, segments, colors=color, thickness=thickness, thickness_units="screen"
        )

    def update(self, snapshot: dict[str, Any], scale: float = 1.0) -> None:
        """Move every drone (models or points) and its trail to the snapshot; each group is
        drawn as its ``shape`` (:data:`SHAPES`), ``scale`` times its usual size."""
        scene = self.server.scene
        for k, (name, group) in enumerate(snapshot["groups"].items()):
            positions = to_view(group["position_ned"]).astype(np.float32)
            color = GROUP_COLORS[k % len(GROUP_COLORS)]
            n = positions.shape[0]
            make, span = SHAPES[group["shape"]]
            span *= scale
            if n <= MESH_LIMIT:
                if group["quaternion"] is not None:
                    wxyz = attitude_to_view(group["quaternion"])
                else:
                    wxyz = heading_quaternions(group["velocity_ned"])
                handle = self.drones.get(name)
                if handle is None:
                    vertices, faces = make(span)
                    handle = scene.add_batched_meshes_simple(
                        f"/drones/{name}",
                        vertices,
                        faces,
                        batched_wxyzs=wxyz,
                        batched_positions=positions,
                        batched_colors=color,
                    )
                    self.drones[name] = handle
                else:
                    handle.batched_positions = positions
                    handle.batched_wxyzs = wxyz.astype(np.float32)
            else:
                colors = STATUS_COLORS[np.clip(group["status"], 0, 3)]
                colors[group["status"] == 0] = color
                handle = self.drones.get(name)
                if handle is None or handle.points.shape != positions.shape:
                    if handle is not None:
                        handle.remove()
                    handle = scene.add_point_cloud(
                        f"/drones/{name}",
                        positions,
                        colors=colors,
                        point_size=span * 0.6,
                        point_shape="circle",
                    )
                    self.drones[name] = handle
                else:
                    handle.points = positions
                    if not np.array_equal(handle.colors, colors):  # only when a status changed
                        handle.colors = colors
            self._update_trail(name, positions[:TRAIL_DRONES], color)

    def _update_trail(self, name: str, positions: np.ndarray, color) -> None:
        history = self.trails.setdefault(name, [])
        history.append(positions.copy())
        del history[:-TRAIL_SAMPLES]
        handle = self.trail_handles.get(name)
        if not self.show_trails or len(history) < 2:
            if handle is not None:
                handle.visible = False
            return
        track = np.stack(history)  # (T, M, 3)
        segments = np.stack([track[:-1], track[1:]], axis=2).reshape(-1, 2, 3)
        if handle is not None and handle.points.shape == segments.shape:
            handle.points = segments.astype(np.float32)
            handle.visible = True
            return
        if handle is not None:
            handle.remove()
        self.trail_handles[name] = self._lines(
            f"/trails/{name}", segments.astype(np.float32), color, 1.5
        )
