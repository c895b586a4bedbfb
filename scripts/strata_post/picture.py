"""The figure frame shared by the pictures: a fixed pixel layout with equal axis scales, so that
a data point's pixel is known (the tests measure where the body is drawn)."""

from __future__ import annotations

from dataclasses import dataclass

import matplotlib

matplotlib.use("Agg")  # headless: no display, no GL (pyvista's off-screen VTK would need GL/EGL)
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

DPI = 100
#: Margins around the axes, px: left, right (colour bar), bottom, top (title).
MARGINS = (90, 170, 70, 50)
#: Height of the axes box is kept within these bounds, px (the data range grows to keep scales equal).
MIN_HEIGHT, MAX_HEIGHT = 240, 900


@dataclass(frozen=True)
class Frame:
    """Axes of `width × height` px showing `[x0, x1] × [y0, y1]` (m) at equal scales; `left`,
    `top` is the axes' top-left pixel in the saved image (rows counted from the top)."""

    figure: Figure
    axes: Axes
    left: int
    top: int
    width: int
    height: int
    x0: float
    x1: float
    y0: float
    y1: float


def frame(lo: tuple[float, float], hi: tuple[float, float], width: int = 1400, margin: float = 0.05) -> Frame:
    """A frame showing the box `lo`–`hi` (m) with `margin` of its larger side around it."""
    (ax0, ay0), (ax1, ay1) = lo, hi
    pad = margin * max(ax1 - ax0, ay1 - ay0, 1e-12)
    x0, x1, y0, y1 = ax0 - pad, ax1 + pad, ay0 - pad, ay1 + pad
    height = round(width * (y1 - y0) / (x1 - x0))
    if height < MIN_HEIGHT or height > MAX_HEIGHT:
        height = min(max(height, MIN_HEIGHT), MAX_HEIGHT)
        # grow the range that is now too short for equal scales
        wanted_x = (y1 - y0) * width / height
        wanted_y = (x1 - x0) * height / width
        if wanted_x > x1 - x0:
            c = 0.5 * (x0 + x1)
            x0, x1 = c - wanted_x / 2, c + wanted_x / 2
        else:
            c = 0.5 * (y0 + y1)
            y0, y1 = c - wanted_y / 2, c + wanted_y / 2
    left, right, bottom, top = MARGINS
    fw, fh = left + width + right, bottom + height + top
    fig = plt.figure(figsize=(fw / DPI, fh / DPI), dpi=DPI)
    ax = fig.add_axes((left / fw, bottom / fh, width / fw, height / fh))
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    return Frame(fig, ax, left, top, width, height, x0, x1, y0, y1)


def save(fr: Frame, out) -> None:
    """Writes the figure as PNG at its exact pixel size and closes it."""
    fr.figure.savefig(out, dpi=DPI, format="png")
    plt.close(fr.figure)
