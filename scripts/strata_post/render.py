"""`render`: one step of a run drawn as a side view, coloured by a field.

2D runs (plane strain, triangles in the x–y plane) are drawn as they are. 3D runs are drawn
as their boundary faces projected on a coordinate plane (`view`), the farther faces first
(painter's order by the depth of a face's centre), each face coloured by its cell's value or the
mean of its nodes' values.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.collections import PolyCollection
from matplotlib.tri import Triangulation

from .fields import Scalar, Step, read_step, scalar_field
from .picture import Frame, frame, save
from .run_dir import pick_step

#: Views of a 3D run: (horizontal axis, vertical axis, depth axis, sign of the depth towards the
#: viewer). `xz` looks along +y (the viewer at −y), `yz` along −x, `xy` from above.
VIEWS = {"xz": (0, 2, 1, -1), "yz": (1, 2, 0, 1), "xy": (0, 1, 2, 1)}
AXIS_NAMES = "xyz"
#: Colour of cells whose value is NaN (a field the cell's law does not have).
NAN_COLOUR = "lightgrey"


@dataclass(frozen=True)
class Rendered:
    """What [`render`] drew: the frame (pixel layout), the step and the field."""

    frame: Frame
    step: int
    time: float
    field: str


def boundary_faces(tets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The triangles of a tetrahedral mesh that belong to one cell only, and those cells."""
    faces = np.concatenate([tets[:, list(c)] for c in combinations(range(4), 3)])
    owner = np.tile(np.arange(len(tets)), 4)
    key = np.sort(faces, axis=1)
    _, index, counts = np.unique(key, axis=0, return_index=True, return_counts=True)
    once = index[counts == 1]
    return faces[once], owner[once]


def projected_triangles(step: Step, view: str = "xz") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`(triangles (n, 3, 2) in m, depth towards the viewer (n,), cell of each (n,))`: the cells
    themselves in 2D, the boundary faces projected on `view` in 3D."""
    if step.dim == 2:
        tri = step.points[step.cells][:, :, :2]
        return tri, np.zeros(len(tri)), np.arange(len(tri))
    h, v, d, sign = VIEWS[view]
    faces, owner = boundary_faces(step.cells)
    xyz = step.points[faces]
    return xyz[:, :, [h, v]], sign * xyz[:, :, d].mean(axis=1), owner


def _face_values(s: Scalar, cells: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """One value per drawn triangle: its cell's, or the mean of its nodes'."""
    if s.on == "cell":
        return s.values[cells]
    return s.values[nodes].mean(axis=1)


def draw(fr: Frame, step: Step, s: Scalar, view: str, edges: bool):
    """Draws the body of `step` coloured by `s` into `fr`; returns the mappable for a colour bar."""
    cmap = colormaps["viridis"].with_extremes(bad=NAN_COLOUR)
    finite = s.values[np.isfinite(s.values)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    if lo == hi:
        lo, hi = lo - 0.5, hi + 0.5
    if step.dim == 2 and s.on == "point" and np.all(np.isfinite(s.values)):
        t = Triangulation(step.points[:, 0], step.points[:, 1], step.cells)
        m = fr.axes.tripcolor(t, s.values, shading="gouraud", cmap=cmap, vmin=lo, vmax=hi, antialiased=False)
        if edges:
            fr.axes.triplot(t, color="k", linewidth=0.2)
        return m
    tri, depth, cells = projected_triangles(step, view)
    nodes = step.cells if step.dim == 2 else boundary_faces(step.cells)[0]
    values = _face_values(s, cells, nodes)
    order = np.argsort(depth, kind="stable")  # farthest (smallest depth towards the viewer) first
    pc = PolyCollection(list(tri[order]), array=np.ma.masked_invalid(values[order]), cmap=cmap,
                        antialiased=False, edgecolors="k" if edges else "none", linewidths=0.2 if edges else 0.0)
    pc.set_clim(lo, hi)
    fr.axes.add_collection(pc)
    return pc


def render(run_dir: Path, out: Path, field: str = "pressure", step: int | None = None,
           view: str = "xz", edges: bool = False, width: int = 1400) -> Rendered:
    """Draws step `step` (default: the last written) of the run in `run_dir`, coloured by
    `field`, and writes it to `out` as PNG. Raises `FieldError`/`RunDirError` with the reason."""
    if view not in VIEWS:
        raise ValueError(f"view `{view}`: allowed are {', '.join(VIEWS)}")
    number, time, vtu = pick_step(Path(run_dir), step)
    st = read_step(vtu)
    s = scalar_field(st, field)
    tri, _, _ = projected_triangles(st, view)
    flat = tri.reshape(-1, 2)
    fr = frame(tuple(flat.min(axis=0)), tuple(flat.max(axis=0)), width=width)
    mappable = draw(fr, st, s, view, edges)
    h, v = (0, 1) if st.dim == 2 else VIEWS[view][:2]
    fr.axes.set_xlabel(f"{AXIS_NAMES[h]} (m)")
    fr.axes.set_ylabel(f"{AXIS_NAMES[v]} (m)")
    fr.axes.set_title(f"{Path(run_dir).name}: {s.name} ({s.on}s) at t = {time:.4g} s, step {number}")
    cax = fr.figure.add_axes(_colourbar_box(fr))
    fr.figure.colorbar(mappable, cax=cax, label=s.name)
    save(fr, out)
    return Rendered(fr, number, time, s.name)


def _colourbar_box(fr: Frame) -> tuple[float, float, float, float]:
    fw, fh = fr.figure.get_size_inches() * fr.figure.dpi
    bottom = fh - fr.top - fr.height
    return ((fr.left + fr.width + 20) / fw, bottom / fh, 18 / fw, fr.height / fh)
