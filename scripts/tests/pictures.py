"""Helpers of the picture tests: synthetic run folders, and where a rendered image is not white."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def write_run(run_dir: Path, points: np.ndarray, cells: np.ndarray, cell_type: str,
              point_data: dict[str, np.ndarray], cell_data: dict[str, np.ndarray], steps=(0,)) -> None:
    """A run folder as `strata run` writes it: `steps/step_NNNNN.vtu` and `result.pvd`."""
    import meshio

    (run_dir / "steps").mkdir(parents=True)
    entries = []
    for n in steps:
        name = f"steps/step_{n:05d}.vtu"
        meshio.Mesh(points, [(cell_type, cells)], point_data=point_data,
                    cell_data={k: [v] for k, v in cell_data.items()}).write(run_dir / name)
        entries.append(f'    <DataSet timestep="{0.1 * n}" file="{name}"/>')
    (run_dir / "result.pvd").write_text(
        '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
        + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")


def drawn_mask(png: Path, frame) -> np.ndarray:
    """`True` where the axes box of the saved image is not white (the axes' spines, 2 px wide at
    most, are cut off: the box is shrunk by 2 px on every side, and so is the expected mask)."""
    from matplotlib.image import imread

    img = imread(png)[..., :3]
    box = img[frame.top + 2:frame.top + frame.height - 2, frame.left + 2:frame.left + frame.width - 2]
    return np.abs(box - 1.0).max(axis=2) > 10 / 255


def expected_mask(triangles: np.ndarray, frame) -> np.ndarray:
    """`True` at the pixels (same crop as [`drawn_mask`]) whose centre lies in one of the
    `triangles` ((n, 3, 2), m): the body rasterised by numpy alone, independently of matplotlib."""
    w, h = frame.width, frame.height
    j = np.arange(2, w - 2) + 0.5
    i = np.arange(2, h - 2) + 0.5
    x = frame.x0 + j / w * (frame.x1 - frame.x0)
    y = frame.y1 - i / h * (frame.y1 - frame.y0)
    mask = np.zeros((len(i), len(j)), bool)
    for a, b, c in triangles:
        lo, hi = np.minimum(np.minimum(a, b), c), np.maximum(np.maximum(a, b), c)
        cols = np.nonzero((x >= lo[0]) & (x <= hi[0]))[0]
        rows = np.nonzero((y >= lo[1]) & (y <= hi[1]))[0]
        if not len(cols) or not len(rows):
            continue
        px, py = np.meshgrid(x[cols], y[rows])
        d = (b[1] - c[1]) * (a[0] - c[0]) + (c[0] - b[0]) * (a[1] - c[1])
        if d == 0:
            continue
        l1 = ((b[1] - c[1]) * (px - c[0]) + (c[0] - b[0]) * (py - c[1])) / d
        l2 = ((c[1] - a[1]) * (px - c[0]) + (a[0] - c[0]) * (py - c[1])) / d
        inside = (l1 >= 0) & (l2 >= 0) & (1 - l1 - l2 >= 0)
        mask[np.ix_(rows, cols)] |= inside
    return mask


def boundary_pixels(mask: np.ndarray) -> int:
    """Pixels of `mask` with a 4-neighbour outside it: those whose centre is within about a pixel
    of the outline, where two rasterisations may disagree."""
    m = np.pad(mask, 1)
    inner = m[1:-1, 1:-1] & m[:-2, 1:-1] & m[2:, 1:-1] & m[1:-1, :-2] & m[1:-1, 2:]
    return int(mask.sum() - inner.sum())


def dilated(mask: np.ndarray, r: int) -> np.ndarray:
    """`mask` grown by `r` pixels (the square neighbourhood of each of its pixels)."""
    p = np.pad(mask, r)
    h, w = mask.shape
    out = mask.copy()
    for di in range(-r, r + 1):
        for dj in range(-r, r + 1):
            out |= p[r + di:r + di + h, r + dj:r + dj + w]
    return out


def eroded(mask: np.ndarray, r: int) -> np.ndarray:
    """`mask` shrunk by `r` pixels."""
    return ~dilated(~mask, r)
