"""What ``flight.gif`` shows: one frame per sample shown, the drones where the recording
puts them (east to the right, north up), the obstacles, and exact colours."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from aeroswarm.io.flock_plots import GIF_FRAMES, flight_camera, flight_gif
from aeroswarm.io.raster import (
    GREY_FILL,
    TABLEAU,
    TopFrame,
    indexed,
    nearest_lookup,
    nice_ticks,
    palette,
    tick_label,
)
from aeroswarm.io.recorder import Recording

BLUE, ORANGE = TABLEAU["tab:blue"], TABLEAU["tab:orange"]


def _recording(samples: int = 30) -> Recording:
    """Three quadcopters flying north at 2 m/s in an L (the second 20 m east of the
    first, the third 20 m north of it), a few aircraft far east, and a sphere ahead."""
    time = np.arange(samples) * 0.1
    north = 2.0 * time[:, None]
    offsets = np.array([[0.0, 0.0, -10.0], [0.0, 20.0, -10.0], [20.0, 0.0, -10.0]])
    quads = offsets[None] + np.concatenate([north, 0 * north, 0 * north], axis=1)[:, None]
    aircraft = quads[:, :1] + np.array([0.0, 60.0, -20.0])
    groups = {"quadcopters": {"position_ned": quads}, "aircraft": {"position_ned": aircraft}}
    static = {"spheres": np.array([[40.0, 10.0, 10.0, 5.0]])}
    return Recording(time, groups, {name: {} for name in groups}, static)


def _frames(path) -> list[np.ndarray]:
    image = Image.open(path)
    frames = []
    for k in range(image.n_frames):
        image.seek(k)
        frames.append(np.asarray(image.convert("RGB")))
    return frames


def _colour(frame: np.ndarray, x: float, y: float) -> np.ndarray:
    return frame[int(y), int(x)].astype(int)


@pytest.fixture(scope="module")
def gif(tmp_path_factory):
    recording = _recording()
    path = flight_gif(recording, tmp_path_factory.mktemp("gif") / "flight.gif", title="test")
    return recording, path


def test_the_gif_is_animated_with_one_frame_per_sample_shown(gif):
    recording, path = gif
    image = Image.open(path)
    assert image.format == "GIF" and image.is_animated and image.info["loop"] == 0
    assert image.n_frames == min(GIF_FRAMES, recording.time.size) == 30
    assert image.size == (512, 512)


@pytest.mark.parametrize("index", [0, 17, 29])
def test_each_drone_is_drawn_where_the_recording_puts_it(gif, index):
    recording, path = gif
    frame = _frames(path)[index]
    camera = flight_camera(recording)
    view = TopFrame(*camera.centres[index], camera.half)
    sample = camera.frames[index]
    quads = recording.group("quadcopters")["position_ned"][sample]
    x, y = view.pixel(quads[:, 0], quads[:, 1])
    for k in range(3):
        assert np.abs(_colour(frame, x[k], y[k]) - BLUE).max() <= 8, k
    assert x[1] > x[0] + 20 and abs(y[1] - y[0]) < 1  # east is to the right
    assert y[2] < y[0] - 20 and abs(x[2] - x[0]) < 1  # north is up
    plane = recording.group("aircraft")["position_ned"][sample, 0]
    (px,), (py,) = view.pixel(plane[:1], plane[1:2])
    if 64 <= px < 460 and 62 <= py < 458:  # in view: the second group's colour
        assert np.abs(_colour(frame, px, py) - ORANGE).max() <= 8
    # Half-way between two drones, the ground is empty: white or a grid line.
    middle = _colour(frame, (x[0] + x[1]) / 2 + 3, y[0] + 9)
    assert middle.min() >= 230


def test_the_sphere_is_drawn_below_the_flock(gif):
    recording, path = gif
    frame = _frames(path)[-1]
    camera = flight_camera(recording)
    view = TopFrame(*camera.centres[-1], camera.half)
    (x,), (y,) = view.pixel(np.array([40.0]), np.array([10.0]))
    assert np.abs(_colour(frame, x + 2, y + 2) - GREY_FILL).max() <= 4


def test_an_mp4_is_written_when_asked(tmp_path):
    path = flight_gif(_recording(6), tmp_path / "flight.mp4")
    assert path.read_bytes()[4:8] == b"ftyp"


def test_pure_colours_stay_exact_in_the_palette():
    colours = palette([BLUE, ORANGE])
    lookup = nearest_lookup(colours)
    pure = [(255, 255, 255), (0, 0, 0), BLUE, ORANGE, GREY_FILL]
    image = Image.new("RGB", (len(pure), 1))
    image.putdata(pure)
    back = np.asarray(indexed(image, colours, lookup).convert("RGB"))[0]
    assert np.array_equal(back, np.array(pure))


def test_ticks_are_round_and_labelled_like_matplotlib():
    ticks, step = nice_ticks(-42.0, 40.0)
    assert step == 10.0 and ticks[0] == -40.0 and ticks[-1] == 40.0
    assert tick_label(-40.0, step) == "\u221240" and tick_label(0.0, step) == "0"
    ticks, step = nice_ticks(0.0, 1.2)
    assert step == pytest.approx(0.2) and tick_label(ticks[1], step) == "0.2"
