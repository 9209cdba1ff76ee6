"""Side-view frames (numpy only): the fluid coloured by speed, the board, the target line.

The view is the y-z plane: z (the flow, left to right) horizontal, y (up) vertical; 3D scenes are
projected along x. Colours: water from dark blue (still) through cyan to white (fast, 1.5 x the
inflow speed); walls grey; inflow/outflow ghost points faint; the board orange with a dark
outline; the target Z~ a green vertical dashed line; the board's Z a short red tick on the top
edge; a thin bar along the bottom edge shows the episode time elapsed. The view spans the
domain plus three spacings below it (the bottom wall).
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path
from typing import Any

import numpy as np

from . import _core

PIXELS_PER_METRE = 500
BACKGROUND = np.array([250, 250, 247], np.uint8)
WALL = np.array([120, 120, 120], np.uint8)
GHOST = np.array([200, 214, 230], np.uint8)
BOARD = np.array([235, 140, 30], np.uint8)
BOARD_EDGE = np.array([90, 45, 5], np.uint8)
TARGET = np.array([0, 160, 60], np.uint8)
MARK = np.array([210, 20, 20], np.uint8)


def _speed_colours(s: np.ndarray) -> np.ndarray:
    """s in [0, 1] -> RGB: dark blue -> blue -> cyan -> white."""
    stops = np.array([[10, 30, 110], [30, 90, 210], [40, 200, 230], [255, 255, 255]], np.float64)
    x = np.clip(s, 0.0, 1.0) * (len(stops) - 1)
    i = np.minimum(x.astype(np.int64), len(stops) - 2)
    f = (x - i)[:, None]
    return (stops[i] * (1 - f) + stops[i + 1] * f).astype(np.uint8)


def _fill_polygon(img: np.ndarray, xs: np.ndarray, ys: np.ndarray, colour: np.ndarray) -> None:
    """Fills a convex polygon given in pixel coordinates."""
    h, w, _ = img.shape
    x0, x1 = max(int(np.floor(xs.min())), 0), min(int(np.ceil(xs.max())), w - 1)
    y0, y1 = max(int(np.floor(ys.min())), 0), min(int(np.ceil(ys.max())), h - 1)
    if x0 > x1 or y0 > y1:
        return
    gx, gy = np.meshgrid(np.arange(x0, x1 + 1) + 0.5, np.arange(y0, y1 + 1) + 0.5)
    inside = np.ones(gx.shape, bool)
    sign = None
    n = len(xs)
    for k in range(n):
        ax, ay, bx, by = xs[k], ys[k], xs[(k + 1) % n], ys[(k + 1) % n]
        cross = (bx - ax) * (gy - ay) - (by - ay) * (gx - ax)
        if sign is None:
            # orientation from the polygon's signed area
            area = 0.5 * sum(xs[i] * ys[(i + 1) % n] - xs[(i + 1) % n] * ys[i] for i in range(n))
            sign = 1.0 if area > 0 else -1.0
        inside &= cross * sign >= 0
    img[y0 : y1 + 1, x0 : x1 + 1][inside] = colour


def _line(
    img: np.ndarray, xa: float, ya: float, xb: float, yb: float, colour: np.ndarray, width: int = 2
) -> None:
    h, w, _ = img.shape
    n = int(max(abs(xb - xa), abs(yb - ya))) + 2
    t = np.linspace(0.0, 1.0, n)
    xs = np.round(xa + (xb - xa) * t).astype(np.int64)
    ys = np.round(ya + (yb - ya) * t).astype(np.int64)
    for dx in range(-(width // 2), width - width // 2):
        for dy in range(-(width // 2), width - width // 2):
            x, y = xs + dx, ys + dy
            ok = (x >= 0) & (x < w) & (y >= 0) & (y < h)
            img[y[ok], x[ok]] = colour


def render_frame(points: Any, facts: Any, time: float | None, settings: Any) -> np.ndarray:
    """An RGB uint8 frame (H, W, 3) of the current state (blank domain if there is none)."""
    ppm = PIXELS_PER_METRE
    zmin, zmax, ymax = facts.z_min, facts.z_max, facts.y_max
    ymin = facts.y_min - 3.0 * facts.info["h"]  # room for the bottom wall's points
    width = int(round((zmax - zmin) * ppm))
    height = int(round((ymax - ymin) * ppm))
    img = np.empty((height, width, 3), np.uint8)
    img[:] = BACKGROUND

    def px(z: np.ndarray) -> np.ndarray:
        return (np.asarray(z) - zmin) * ppm

    def py(y: np.ndarray) -> np.ndarray:
        return (ymax - np.asarray(y)) * ppm

    if points is None:
        return img
    xyz, kinds, outline, target_z = points  # (N, 3) float32 y, z, speed; (N,) uint8; (4, 2)
    data = np.asarray(xyz, dtype=np.float64)
    codes = _core.KINDS
    y, z, speed = data[:, 0], data[:, 1], data[:, 2]
    r = max(1, int(round(0.5 * facts.info["h"] * ppm)))  # half a spacing: the water looks solid
    cx = px(z).astype(np.int64)
    cy = py(y).astype(np.int64)
    vmax = 1.5 * facts.obs_scale[1]

    def splat(mask: np.ndarray, colours: np.ndarray, radius: int) -> None:
        xs, ys, cs = cx[mask], cy[mask], colours
        for dx in range(-radius, radius):
            for dy in range(-radius, radius):
                x, yy = xs + dx, ys + dy
                ok = (x >= 0) & (x < width) & (yy >= 0) & (yy < height)
                img[yy[ok], x[ok]] = cs[ok] if cs.ndim == 2 else cs

    ghosts = (kinds == codes["inflow_ghost"]) | (kinds == codes["outflow_ghost"])
    splat(ghosts, GHOST, r)
    splat(kinds == codes["wall"], WALL, r)
    fluid = kinds == codes["fluid"]
    splat(fluid, _speed_colours(speed[fluid] / vmax), r)

    # The board: its outline polygon, filled.
    o = np.asarray(outline, dtype=np.float64).reshape(4, 2)
    bx, by = px(o[:, 1]), py(o[:, 0])
    _fill_polygon(img, bx, by, BOARD)
    for k in range(4):
        _line(img, bx[k], by[k], bx[(k + 1) % 4], by[(k + 1) % 4], BOARD_EDGE, 2)

    # The target line Z~ (dashed) and the board's Z on the top edge.
    tx = float(px(target_z))
    dash = max(6, height // 30)
    for y0 in range(0, height, 2 * dash):
        _line(img, tx, y0, tx, min(y0 + dash, height - 1), TARGET, 3)
    zc = float(px(0.5 * (o[0, 1] + o[2, 1])))
    _line(img, zc, 0, zc, max(8, height // 20), MARK, 3)

    # Episode time bar.
    if time is not None:
        start = facts.info["release_time"]
        frac = np.clip((time - start) / max(facts.episode_time, 1e-9), 0.0, 1.0)
        img[height - 4 :, : int(frac * width)] = np.array([60, 60, 60], np.uint8)
    return img


def write_png(path: str | Path, image: np.ndarray) -> None:
    """Writes an RGB uint8 image as PNG (no imaging library needed)."""
    image = np.ascontiguousarray(image, dtype=np.uint8)
    h, w, c = image.shape
    if c != 3:
        raise ValueError("write_png expects an (H, W, 3) RGB image")
    raw = b"".join(b"\x00" + image[row].tobytes() for row in range(h))

    def chunk(tag: bytes, data: bytes) -> bytes:
        return (
            struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)
        )

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b"")
    Path(path).write_bytes(png)


def frame_strip(frames: list[np.ndarray], columns: int = 2, gap: int = 6) -> np.ndarray:
    """Tiles frames into one image, row by row."""
    if not frames:
        raise ValueError("no frames")
    h, w, _ = frames[0].shape
    rows = (len(frames) + columns - 1) // columns
    out = np.full((rows * h + (rows - 1) * gap, columns * w + (columns - 1) * gap, 3), 255, np.uint8)
    for k, f in enumerate(frames):
        r, c = divmod(k, columns)
        out[r * (h + gap) : r * (h + gap) + h, c * (w + gap) : c * (w + gap) + w] = f
    return out


#: Matplotlib backends that draw off-screen only: a "human" window on them is drawn, not shown.
_HEADLESS_BACKENDS = {"agg", "cairo", "pdf", "pgf", "ps", "svg", "template"}


class HumanWindow:
    """The ``render_mode="human"`` display: one matplotlib window whose image is replaced by
    each new frame. Matplotlib is imported only here (no new dependency of the package); on a
    headless backend (``MPLBACKEND=Agg``) the frame is drawn off-screen and nothing waits."""

    def __init__(self, title: str, fps: float):
        try:
            import matplotlib.pyplot as plt
        except ImportError:
            raise ImportError("render_mode='human' needs matplotlib (pip install matplotlib)") from None
        self._plt = plt
        self._pause = 1.0 / max(float(fps), 1.0)
        self._headless = plt.get_backend().lower() in _HEADLESS_BACKENDS
        self.figure = plt.figure(title)
        self._axes = self.figure.add_axes((0, 0, 1, 1))
        self._axes.set_axis_off()
        self._image = None

    def show(self, frame: np.ndarray) -> None:
        if self._image is None:
            h, w, _ = frame.shape
            self.figure.set_size_inches(w / 100.0, h / 100.0)
            self._image = self._axes.imshow(frame, interpolation="nearest")
        else:
            self._image.set_data(frame)
        if self._headless:
            self.figure.canvas.draw()
        else:
            self._plt.pause(self._pause)  # lets the GUI event loop draw the window

    @property
    def image(self) -> np.ndarray | None:
        """The frame on display (None before the first)."""
        return None if self._image is None else np.asarray(self._image.get_array())

    def close(self) -> None:
        self._plt.close(self.figure)
