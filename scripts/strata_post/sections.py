"""`sections`: the printed cross-sections after 1, 2, 3, ... layers drawn over each other, from
`RUN_DIR/layers/section_<n>.csv` (a 3D layered print; docs/output.md).

Each file holds the outlines of every layer when `n` layers are printed, cut by five planes
`x = const` across the path: columns `layer`, `plane`, `x_m`, `segment`, `y_m`, `z_m`, two rows
(start, end) per outline segment. The figure takes, for every layer, the middle plane that cuts
it (`plane` 2, else the middle one of those present), one colour per instant `n`, axes in mm.
In the half model (`layers/summary.json`: `half_model`, `symmetry_plane_y_m`) the mirror image
about `y = y_s` is drawn dashed, and the cut face on the symmetry plane (segments with both ends
within 1 % of the figure's width of `y = y_s`) is left out, as in the run's own
`layers/sections.svg`, of which this is the PNG counterpart.
"""

from __future__ import annotations

import csv
import json
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .run_dir import RunDirError  # noqa: E402

FOLDER = "layers"
COLUMNS = ("layer", "plane", "x_m", "segment", "y_m", "z_m")
_NAME = re.compile(r"section_(\d+)\.csv$")

Segment = tuple[tuple[float, float], tuple[float, float]]


def read_sections(path: Path) -> dict[int, dict[int, list[Segment]]]:
    """`{layer: {plane: [((y0, z0), (y1, z1)), ...]}}` of one `section_<n>.csv` (m); errors name
    `file:line` or the columns."""
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames or []
        rows = list(reader)
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        raise ValueError(f"{path}: missing column(s) {', '.join(missing)}; found: {', '.join(header)}")
    ends: dict[tuple[int, int, int], list[tuple[float, float]]] = {}
    for i, r in enumerate(rows, start=2):
        try:
            key = (int(r["layer"]), int(r["plane"]), int(r["segment"]))
            ends.setdefault(key, []).append((float(r["y_m"]), float(r["z_m"])))
        except (TypeError, ValueError):
            raise ValueError(f"{path}:{i}: expected integers in layer, plane, segment and numbers "
                             "in y_m, z_m") from None
    out: dict[int, dict[int, list[Segment]]] = {}
    for (layer, plane, segment), points in ends.items():
        if len(points) != 2:
            raise ValueError(f"{path}: segment {segment} of layer {layer}, plane {plane} has "
                             f"{len(points)} rows, expected 2 (start, end)")
        out.setdefault(layer, {}).setdefault(plane, []).append((points[0], points[1]))
    return out


def _symmetry_plane(run_dir: Path) -> float | None:
    """`y_s` of the half model from `layers/summary.json`, or None (a whole model, or no file)."""
    path = run_dir / FOLDER / "summary.json"
    if not path.is_file():
        return None
    summary = json.loads(path.read_text())
    return summary.get("symmetry_plane_y_m") if summary.get("half_model") else None


def plot_sections(run_dir: Path, out: Path) -> int:
    """Writes the overlay of `run_dir/layers/section_<n>.csv` to `out` (PNG); returns how many
    instants it drew."""
    folder = Path(run_dir) / FOLDER
    files = sorted((int(m.group(1)), p) for p in folder.glob("section_*.csv") if (m := _NAME.search(p.name))) \
        if folder.is_dir() else []
    if not files:
        raise RunDirError(f"{folder}: no section_<n>.csv; the cross-section figure needs a 3D layered "
                          "print (`[nozzle.layer_bodies]`, e.g. examples/06_three_layers_3d)")
    mirror = _symmetry_plane(Path(run_dir))
    sections = [(n, read_sections(path)) for n, path in files]
    width = max((abs(y - (mirror or 0.0)) for _, layers in sections for planes in layers.values()
                 for segments in planes.values() for seg in segments for y, _ in seg), default=0.0)
    on_plane = (lambda y: abs(y - mirror) <= 0.01 * 2 * width) if mirror is not None else (lambda y: False)
    fig, ax = plt.subplots(figsize=(7, 4), dpi=100)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (n, layers) in enumerate(sections):
        colour = colours[k % len(colours)]
        for layer, planes in sorted(layers.items()):
            cut = sorted(planes)
            plane = 2 if 2 in planes else cut[len(cut) // 2]
            drawn = [seg for seg in planes[plane] if not (on_plane(seg[0][0]) and on_plane(seg[1][0]))]
            for j, ((y0, z0), (y1, z1)) in enumerate(drawn):
                label = f"after {n} layer{'s' if n > 1 else ''}" if layer == 1 and j == 0 else None
                ax.plot([1e3 * y0, 1e3 * y1], [1e3 * z0, 1e3 * z1], color=colour, lw=1.2, label=label)
                if mirror is not None:
                    ax.plot([1e3 * (2 * mirror - y0), 1e3 * (2 * mirror - y1)], [1e3 * z0, 1e3 * z1],
                            color=colour, lw=1.0, ls="--")
    ax.set_aspect("equal")
    ax.set_xlabel("y (mm), across the path")
    ax.set_ylabel("z (mm), up")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize="small")
    fig.tight_layout()
    fig.savefig(out, format="png")
    plt.close(fig)
    return len(files)
