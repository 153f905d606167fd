"""Animation frames drawn straight into pixels with Pillow and NumPy, no figure per frame.

A :class:`TopFrame` is one frame of a top view: a square plot area showing a square of
the ground around a centre (east to the right, north up, as on ``map.png``) inside the
frame of a matplotlib-like axes (ticks and labels in metres, axis labels, a title).
Everything is drawn at :data:`SUPERSAMPLE` times the frame's size and reduced, which
smooths edges and dots. :func:`write_animation` maps the frames to one shared palette
and writes a GIF (or an H.264 MP4 through imageio-ffmpeg's encoder).
"""

from __future__ import annotations

import importlib.util
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

SUPERSAMPLE = 2  # drawing scale
SIZE = 512  # px, side of a square frame (6.4 in at 80 dpi)
LEFT, TOP, BOX = 64, 62, 396  # px, the plot area's top-left corner and side
POINT = 80 / 72  # px per typographic point at 80 dpi
WHITE = (255, 255, 255)
INK = (0, 0, 0)
GRID = (235, 235, 235)  # matplotlib's grid colour at alpha 0.3 on white
GREY_FILL = (186, 186, 186)  # obstacles: grey 0.55 at alpha 0.6 on white
GREY_EDGE = (140, 140, 140)  # their edge: grey 0.25 at alpha 0.6
TABLEAU = {  # matplotlib's "tab:" colours
    "tab:blue": (31, 119, 180),
    "tab:orange": (255, 127, 14),
    "tab:purple": (148, 103, 189),
    "tab:red": (214, 39, 40),
}
GREYS = np.array([255, 240, 217, 189, 150, 115, 82, 37, 0], dtype=np.float64)  # ColorBrewer
TICK_STEPS = (1.0, 2.0, 2.5, 5.0, 10.0)  # × a power of ten


@lru_cache(maxsize=16)
def font(points: float, scale: int = 1) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    """DejaVu Sans (matplotlib's default font) at ``points`` pt, drawn ``scale`` times larger."""
    pixels = round(points * POINT * scale)
    spec = importlib.util.find_spec("matplotlib")
    if spec is not None and spec.origin is not None:
        path = Path(spec.origin).parent / "mpl-data" / "fonts" / "ttf" / "DejaVuSans.ttf"
        if path.exists():
            return ImageFont.truetype(str(path), pixels)
    return ImageFont.load_default(pixels)


@lru_cache(maxsize=1024)
def _text_mask(text: str, points: float, scale: int = 1) -> Image.Image:
    """``text`` at ``points`` pt (× ``scale``) as an ``L`` coverage mask cut to its ink
    (tick and building labels repeat from frame to frame)."""
    face = font(points, scale)
    left, top, right, bottom = face.getbbox(text)
    mask = Image.new("L", (right - left, bottom - top), 0)
    ImageDraw.Draw(mask).text((-left, -top), text, fill=255, font=face)
    return mask


def put_text(image: Image.Image, xy: tuple[float, float], text: str, points: float,
             anchor: str, fill: Sequence[int] = INK, scale: int = 1) -> None:  # fmt: skip
    """Draw ``text`` on ``image`` at ``xy`` (px) aligned by ``anchor``: its horizontal
    letter (``l``, ``m``, ``r``) and vertical one (``t``, ``m``, ``b``) for the ink's box."""
    mask = _text_mask(text, points, scale)
    x = xy[0] - {"l": 0.0, "m": 0.5, "r": 1.0}[anchor[0]] * mask.width
    y = xy[1] - {"t": 0.0, "m": 0.5, "b": 1.0}[anchor[1]] * mask.height
    image.paste(tuple(fill), (round(x), round(y)), mask)


def blend(color: Sequence[int], alpha: float, under: Sequence[int] = WHITE) -> tuple[int, ...]:
    """``color`` at opacity ``alpha`` over ``under`` (RGB, 0-255)."""
    return tuple(round(alpha * c + (1 - alpha) * u) for c, u in zip(color, under, strict=True))


def grey(level: float) -> tuple[int, int, int]:
    """matplotlib's ``Greys`` colour map at ``level`` in [0, 1] (white to black)."""
    value = round(float(np.interp(level, np.linspace(0, 1, GREYS.size), GREYS)))
    return (value, value, value)


def nice_ticks(low: float, high: float, most: int = 9) -> tuple[np.ndarray, float]:
    """Round tick values within [low, high] (at most ``most``) and their step."""
    span = max(high - low, 1e-9)
    power = 10.0 ** np.floor(np.log10(span / most))
    for factor in TICK_STEPS:
        step = factor * power
        ticks = step * np.arange(np.ceil(low / step), np.floor(high / step) + 1)
        if ticks.size <= most:
            return ticks, step
    return np.array([low, high]), span


def tick_label(value: float, step: float) -> str:
    """A tick's text, with as many decimals as its step needs, matplotlib's minus sign."""
    decimals = max(0, -int(np.floor(np.log10(step) + 1e-9))) if step % 1 else 0
    text = f"{value:.{decimals}f}"
    return text.replace("-", "\u2212") if value < 0 and float(text) != 0 else text.lstrip("-")


class TopFrame:
    """One frame of a top view of the ground within ``half`` m of a centre (m, NED).

    Draw into the plot area with :meth:`discs`, :meth:`polylines`, :meth:`circles`,
    :meth:`boxes`, :meth:`label` (metres in, clipped to the area) and :meth:`legend`,
    then :meth:`image` adds the axes' frame, ticks and time stamp and returns the frame.
    ``area``, the plot area of a finished frame, is drawn over again (no new image).
    """

    def __init__(
        self, north: float, east: float, half: float, area: Image.Image | None = None
    ) -> None:
        self.north_top, self.east_left = north + half, east - half
        self.metres = 2.0 * half
        self.scale = BOX * SUPERSAMPLE / self.metres  # px per m, drawing scale
        side = BOX * SUPERSAMPLE
        reused = area is not None  # a finished frame's area, drawn over again
        self.area = area if reused else Image.new("RGB", (side, side), WHITE)
        self.draw = ImageDraw.Draw(self.area)
        if reused:
            self.draw.rectangle((0, 0, side, side), fill=WHITE)
        self._grid()

    def pixel(self, north: np.ndarray, east: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Where points (m) land in the finished frame: x, y pixel centres (float)."""
        x = LEFT + (np.asarray(east) - self.east_left) * BOX / self.metres
        y = TOP + (self.north_top - np.asarray(north)) * BOX / self.metres
        return x, y

    def _area_xy(self, north: np.ndarray, east: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return (
            (np.asarray(east, dtype=np.float64) - self.east_left) * self.scale,
            (self.north_top - np.asarray(north, dtype=np.float64)) * self.scale,
        )

    def _ticks(self) -> tuple[tuple[np.ndarray, float], tuple[np.ndarray, float]]:
        east = nice_ticks(self.east_left, self.east_left + self.metres)
        north = nice_ticks(self.north_top - self.metres, self.north_top)
        return east, north

    def _grid(self) -> None:
        (east, _), (north, _) = self._ticks()
        x, _ = self._area_xy(np.zeros_like(east), east)
        _, y = self._area_xy(north, np.zeros_like(north))
        end, width = BOX * SUPERSAMPLE, SUPERSAMPLE
        for value in x:
            self.draw.line([(value, 0), (value, end)], fill=GRID, width=width)
        for value in y:
            self.draw.line([(0, value), (end, value)], fill=GRID, width=width)

    def circles(
        self, north: np.ndarray, east: np.ndarray, radius: np.ndarray, fill, edge=None
    ) -> None:
        """Filled circles of ``radius`` m (one colour, or one per circle)."""
        x, y = self._area_xy(north, east)
        r = np.asarray(radius, dtype=np.float64) * self.scale * np.ones_like(x)
        fills = fill if isinstance(fill, list) else [fill] * x.size
        for cx, cy, cr, colour in zip(x, y, r, fills, strict=True):
            box = (cx - cr, cy - cr, cx + cr, cy + cr)
            self.draw.ellipse(box, fill=colour, outline=edge, width=SUPERSAMPLE)

    def boxes(self, north, east, half_length, half_width, fills: list) -> None:
        """Axis-aligned rectangles (m), one colour each."""
        x0, y0 = self._area_xy(np.asarray(north) + half_length, np.asarray(east) - half_width)
        x1, y1 = self._area_xy(np.asarray(north) - half_length, np.asarray(east) + half_width)
        for box in zip(x0, y0, x1, y1, fills, strict=True):
            self.draw.rectangle(box[:4], fill=box[4])

    def label(self, north: float, east: float, text: str, points: float, fill) -> None:
        """``text`` centred on a point (m)."""
        x, y = self._area_xy(north, east)
        if 0 <= x <= self.area.width and 0 <= y <= self.area.height:
            put_text(self.area, (float(x), float(y)), text, points, "mm", fill, SUPERSAMPLE)

    def discs(self, north: np.ndarray, east: np.ndarray, diameter_px: float, fill) -> None:
        """Dots of ``diameter_px`` (frame pixels) at points (m); non-finite ones skipped."""
        x, y = self._area_xy(north, east)
        r = 0.5 * diameter_px * SUPERSAMPLE
        side = self.area.width + r
        keep = (x > -r) & (x < side) & (y > -r) & (y < side)  # in view, and finite
        boxes = np.column_stack([x[keep] - r, y[keep] - r, x[keep] + r, y[keep] + r])
        for box in boxes.tolist():
            self.draw.ellipse(box, fill=fill)

    def polylines(self, north: np.ndarray, east: np.ndarray, width_px: float, fill) -> None:
        """One line per column of (K, N) ``north``, ``east`` (m), broken at non-finite points."""
        x, y = self._area_xy(north, east)
        width = max(1, round(width_px * SUPERSAMPLE))
        points = np.stack([x, y], axis=-1).transpose(1, 0, 2)  # (N, K, 2)
        whole = np.isfinite(points).all(axis=(1, 2))
        lines = list(points[whole].reshape(int(whole.sum()), -1).tolist())
        for track in points[~whole]:  # split where a point is missing
            finite = np.isfinite(track).all(axis=1)
            runs = np.split(track, np.flatnonzero(~finite))
            lines += [run[np.isfinite(run).all(axis=1)].ravel().tolist() for run in runs]
        for line in lines:
            if len(line) > 2:
                self.draw.line(line, fill=fill, width=width)

    def legend(self, entries: Sequence[tuple[str, Sequence[int]]]) -> None:
        """A legend of dots in the plot area's top-right corner: (label, colour) each."""
        if not entries:
            return
        s, row = SUPERSAMPLE, 14 * SUPERSAMPLE
        width = max(_text_mask(text, 9, s).width for text, _ in entries) + 26 * s
        right, top = self.area.width - 6 * s, 6 * s
        box = (right - width, top, right, top + row * len(entries) + 6 * s)
        self.draw.rectangle(box, fill=WHITE, outline=(204, 204, 204), width=s)
        for k, (text, colour) in enumerate(entries):
            x, y = right - width + 10 * s, top + 3 * s + row * k + row / 2
            self.draw.ellipse((x - 3 * s, y - 3 * s, x + 3 * s, y + 3 * s), fill=tuple(colour))
            put_text(self.area, (x + 8 * s, y), text, 9, "lm", INK, s)

    def image(self, background: Image.Image, stamp: str) -> Image.Image:
        """The finished frame: the plot area in ``background`` (see :func:`axes_background`),
        its frame, ticks and tick labels, and ``stamp`` as the title's last line."""
        frame = background.copy()
        frame.paste(self.area.reduce(SUPERSAMPLE), (LEFT, TOP))
        draw = ImageDraw.Draw(frame)
        bottom, right = TOP + BOX, LEFT + BOX
        draw.rectangle((LEFT - 1, TOP - 1, right, bottom), outline=INK)
        tick = round(3.5 * POINT)
        (east, east_step), (north, north_step) = self._ticks()
        x, y = self.pixel(np.zeros_like(east), east)[0], self.pixel(north, np.zeros_like(north))[1]
        for value, px in zip(east, np.round(x - 0.5), strict=True):
            draw.line([(px, bottom), (px, bottom + tick)], fill=INK)
            put_text(frame, (px, bottom + tick + 5), tick_label(value, east_step), 10, "mt")
        for value, py in zip(north, np.round(y - 0.5), strict=True):
            draw.line([(LEFT - tick - 1, py), (LEFT - 1, py)], fill=INK)
            put_text(frame, (LEFT - tick - 5, py), tick_label(value, north_step), 10, "rm")
        draw.text((LEFT + BOX / 2, _baseline(0)), stamp, fill=INK, font=font(12), anchor="ms")
        return frame


def _baseline(above: int) -> float:
    """The baseline (px) of the title's line ``above`` lines over its last."""
    return TOP - 6 * POINT - above * 15 * POINT


def axes_background(xlabel: str, ylabel: str, title: str = "") -> Image.Image:
    """The parts of a :class:`TopFrame` that stay: axis labels and the ``title`` (its
    lines above the line of each frame's stamp)."""
    image = Image.new("RGB", (SIZE, SIZE), WHITE)
    draw = ImageDraw.Draw(image)
    lines = title.splitlines()
    for k, line in enumerate(lines):
        baseline = _baseline(len(lines) - k)
        draw.text((LEFT + BOX / 2, baseline), line, fill=INK, font=font(12), anchor="ms")
    put_text(image, (LEFT + BOX / 2, TOP + BOX + 24), xlabel, 10, "mt")
    mask = _text_mask(ylabel, 10).rotate(90, expand=True)
    image.paste(INK, (LEFT - 44, round(TOP + BOX / 2 - mask.height / 2)), mask)
    return image


def palette(inks: Sequence[Sequence[int]], under: Sequence[int] = GREY_FILL) -> np.ndarray:
    """(C, 3) uint8 colours for GIF frames, C <= 256: first the pure colours drawn (white,
    black, the grid, the obstacles' greys, the ``inks``), then 64 greys (text, buildings)
    and, for each ink, its blends with white and with ``under`` (smoothed edges)."""
    colours = [WHITE, INK, GRID, GREY_FILL, GREY_EDGE, *map(tuple, inks)]
    colours += [(round(255 * v),) * 3 for v in np.linspace(0.0, 1.0, 64)]
    for ink in inks:
        colours += [blend(ink, a) for a in np.linspace(1 / 24, 1.0, 24)]
        colours += [blend(ink, a, under) for a in np.linspace(1 / 8, 7 / 8, 7)]
    return np.array(list(dict.fromkeys(colours))[:256], dtype=np.uint8)


def _cell(rgb: np.ndarray) -> np.ndarray:
    """The 15-bit cell of RGB colours (..., 3): 5 bits per channel."""
    rgb = np.asarray(rgb).astype(np.uint16) >> 3
    return (rgb[..., 0] << 10) | (rgb[..., 1] << 5) | rgb[..., 2]


@lru_cache(maxsize=8)
def _lookup(colours: bytes) -> np.ndarray:
    cells = np.arange(32)
    level = ((cells << 3) | (cells >> 2)).astype(np.float32)
    grid = np.stack(np.meshgrid(level, level, level, indexing="ij"), axis=-1).reshape(-1, 3)
    ink = np.frombuffer(colours, dtype=np.uint8).reshape(-1, 3).astype(np.float32)
    distance = (ink**2).sum(axis=1)[None, :] - 2.0 * grid @ ink.T  # + |grid|², the same
    lookup = distance.argmin(axis=1).astype(np.uint8)
    own = _cell(ink.astype(np.uint8))
    lookup[own[::-1]] = np.arange(own.size, dtype=np.uint8)[::-1]  # the first colours exact
    return lookup


def nearest_lookup(colours: np.ndarray) -> np.ndarray:
    """(32768,) palette indices: for each RGB colour cut to 5 bits per channel, the
    index of the nearest of ``colours`` to it (its bits repeated, so 0 and 255 stay),
    except that each colour's own cell gives it (the earlier one where two share one)."""
    return _lookup(np.ascontiguousarray(colours, dtype=np.uint8).tobytes())


def indexed(frame: Image.Image, colours: np.ndarray, lookup: np.ndarray) -> Image.Image:
    """An RGB ``frame`` as a ``P`` image of ``colours`` (see :func:`nearest_lookup`)."""
    rgb = np.asarray(frame) >> 3
    cell = (
        (rgb[..., 0].astype(np.uint16) << 10) | (rgb[..., 1].astype(np.uint16) << 5) | rgb[..., 2]
    )
    image = Image.fromarray(lookup[cell], mode="P")
    image.putpalette(colours.tobytes())
    return image


def write_animation(
    frames: Sequence[Image.Image], path: Path, fps: int, inks: Sequence[Sequence[int]] = ()
) -> Path:
    """Write RGB ``frames`` as a looping GIF, its colours those of :func:`palette` for
    ``inks``, or as an H.264 MP4 when ``path`` ends in ``.mp4``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".mp4":
        import imageio_ffmpeg

        writer = imageio_ffmpeg.write_frames(
            str(path), frames[0].size, fps=fps, codec="libx264", pix_fmt_out="yuv420p"
        )
        writer.send(None)
        for frame in frames:
            writer.send(frame.tobytes())
        writer.close()
        return path
    colours = palette(inks)
    lookup = nearest_lookup(colours)
    images = [indexed(frame, colours, lookup) for frame in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=round(1000 / fps),
                    loop=0, optimize=False)  # fmt: skip
    return path
