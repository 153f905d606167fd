"""Replays of a recorded run: in the viser viewer (``aeroswarm replay RUN_DIR``) or as one
standalone HTML file (``--html OUT``) that needs no server, no network and no install.

The HTML file holds the tracks (at most ``HTML_FRAMES`` frames of at most
``HTML_DRONES`` drones per group, in the view frame east, north, up, to the centimetre),
the buildings and obstacles, and a small canvas renderer: drag to orbit, wheel to zoom,
a time slider, play / pause and a speed factor.
"""

from __future__ import annotations

import json
import threading
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from aeroswarm.errors import ConfigError
from aeroswarm.gui.access import open_server
from aeroswarm.gui.scene import GROUP_COLORS, SceneView, framing
from aeroswarm.io.recorder import Recording

REPLAY_SCALE = 0.6  # the replay's models, smaller than the live view's
HTML_FRAMES = 400
HTML_DRONES = 1000


def load_run(run_dir: Path) -> Recording:
    """The recording of a run folder, with a clear error when there is none."""
    path = Path(run_dir) / "recording.h5"
    if not path.is_file():
        raise ConfigError(f"replay: {run_dir} is not a run folder (no recording.h5 in it)")
    return Recording.load(path)


def _scene_data(recording: Recording, title: str) -> dict[str, Any]:
    time = recording.time
    frames = np.unique(np.linspace(0, time.size - 1, min(HTML_FRAMES, time.size)).astype(int))
    groups = []
    for k, (name, fields) in enumerate(recording.groups.items()):
        track = fields["position_ned"][frames, :HTML_DRONES]
        view = np.stack([track[..., 1], track[..., 0], -track[..., 2]], axis=-1)
        groups.append(
            {
                "name": name,
                "color": "#{:02x}{:02x}{:02x}".format(*GROUP_COLORS[k % len(GROUP_COLORS)]),
                "frames": np.round(view, 2).tolist(),
            }
        )
    static = recording.static
    boxes = []
    for b in static.get("buildings", []):
        half = (float(b["half_width"]), float(b["half_length"]))
        boxes.append([float(b["east"]), float(b["north"]), *half, float(b["height"])])
    spheres = [[e, n, h, r] for n, e, h, r in np.asarray(static.get("spheres", np.zeros((0, 4))))]
    cylinders = [
        [e, n, r, h if np.isfinite(h) else 200.0]
        for n, e, r, h in np.asarray(static.get("cylinders", np.zeros((0, 4))))
    ]
    return {
        "title": title,
        "time": np.round(time[frames], 3).tolist(),
        "groups": groups,
        "boxes": boxes,
        "spheres": [[float(x) for x in s] for s in spheres],
        "cylinders": [[float(x) for x in c] for c in cylinders],
    }


def write_html_replay(recording: Recording, path: Path, *, title: str = "aeroswarm replay") -> Path:
    """Write the standalone replay of ``recording`` to ``path`` (an .html file)."""
    if recording.time.size == 0:
        raise ConfigError("replay: the recording has no samples yet")
    data = json.dumps(_scene_data(recording, title), separators=(",", ":"))
    template = resources.files("aeroswarm.gui").joinpath("replay.html").read_text("utf-8")
    page = template.replace("__TITLE__", title).replace("__DATA__", data)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(page, encoding="utf-8")
    return path


class ReplayViewer:
    """A recorded run in the viser viewer: a time slider, play / pause and a speed factor."""

    def __init__(self, server: Any, recording: Recording, title: str, url: str = "") -> None:
        self.server = server
        self.url = url  # the address to open, with the token (see gui/access.py)
        self.recording = recording
        self.view = SceneView(server)
        positions = np.concatenate([f["position_ned"][0] for f in recording.groups.values()])
        self.view.draw_static(recording.static, 4.0 * float(np.ptp(positions[:, :2]) + 50.0))
        gui = server.gui
        gui.add_markdown(f"**replay** {title}: {recording.time[-1]:.1f} s")
        last = recording.time.size - 1
        self.slider = gui.add_slider("Sample", 0, last, 1, 0)
        self.playing = gui.add_checkbox("Play", True)
        self.speed = gui.add_dropdown("Speed", ("×0.5", "×1", "×2", "×5"), initial_value="×1")
        self.slider.on_update(lambda _: self.show(int(self.slider.value)))
        self._closing = threading.Event()
        every = max(1, recording.time.size // 50)  # new tabs open on the whole flight
        flight = {"groups": {n: {"position_ned": f["position_ned"][::every].reshape(-1, 3)}
                             for n, f in recording.groups.items()}}  # fmt: skip
        position, look_at = framing(flight)
        server.initial_camera.position, server.initial_camera.look_at = position, look_at
        self.show(0)
        threading.Thread(target=self._play, name="replay", daemon=True).start()

    def snapshot(self, index: int) -> dict[str, Any]:
        groups = {}
        for name, fields in self.recording.groups.items():
            quaternion = fields.get("quaternion")
            groups[name] = {
                "shape": self.recording.attributes.get(name, {}).get("shape", "quadcopter"),
                "position_ned": fields["position_ned"][index],
                "velocity_ned": fields["velocity_ned"][index],
                "quaternion": None if quaternion is None else quaternion[index],
                "status": fields["status"][index],
            }
        return {"time": float(self.recording.time[index]), "groups": groups}

    def show(self, index: int) -> None:
        self.view.update(self.snapshot(index), REPLAY_SCALE)

    def _play(self) -> None:
        time = self.recording.time
        period = float(np.median(np.diff(time))) if time.size > 1 else 0.1
        while not self._closing.wait(1.0 / 30.0):
            if not self.playing.value:
                continue
            factor = float(self.speed.value.lstrip("×"))
            step = max(1, round(factor / (30.0 * period)))
            self.slider.value = (int(self.slider.value) + step) % time.size
            self.show(int(self.slider.value))

    def close(self) -> None:
        self._closing.set()


def replay(run_dir: Path, host: str = "127.0.0.1", port: int = 8080) -> ReplayViewer:
    """Open a run folder in a viser server (returns at once; the server runs in threads).
    Raises ConfigError for a folder without a recording, a busy port or an unusable host."""
    recording = load_run(run_dir)
    server, url = open_server(host, port, label="aeroswarm replay")
    return ReplayViewer(server, recording, Path(run_dir).name, url)
