"""`sections`: the printed cross-sections after 1, 2, 3, ... layers drawn over each other, from
`RUN_DIR/sections/after_layer_N.csv`.

No strata run writes these files yet: they are the 3D cross-sections of issue #19 [print3d] (a
2D layered print writes the longitudinal tops of its layers, `layers/profile_<n>.csv`, instead:
docs/output.md). Each is read
in the section-file format that `mesh.sweep.section` reads (examples/sections/oval.csv: `#`
comment lines, then one `w,z` point per line, m, the outline of the cross-section). Until a run
writes them, the command stops with an error naming the folder.
"""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .run_dir import require_file  # noqa: E402

FOLDER = "sections"
_NAME = re.compile(r"after_layer_(\d+)\.csv$")


def read_outline(path: Path) -> list[tuple[float, float]]:
    """The `(w, z)` points of a section file (m); errors name `file:line`."""
    points = []
    for n, line in enumerate(path.read_text().splitlines(), start=1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        parts = [p.strip() for p in text.split(",")]
        try:
            w, z = (float(p) for p in parts)
        except ValueError:
            raise ValueError(f"{path}:{n}: {line!r}, expected `w,z` (two numbers, m)") from None
        points.append((w, z))
    if len(points) < 3:
        raise ValueError(f"{path}: {len(points)} points, expected an outline of at least 3")
    return points


def plot_sections(run_dir: Path, out: Path) -> int:
    """Writes the overlay of `run_dir/sections/after_layer_N.csv` to `out` (PNG); returns how
    many sections it drew."""
    what = (f"the cross-section figure needs {FOLDER}/after_layer_N.csv (N = 1, 2, 3, ...; outlines "
            "`w,z` in m as examples/sections/oval.csv), which no strata run writes yet "
            "(issues #17 [layers], #19 [print3d])")
    folder = require_file(run_dir, FOLDER, what)
    files = sorted((int(m.group(1)), p) for p in folder.iterdir() if (m := _NAME.search(p.name)))
    if not files:
        raise ValueError(f"{folder}: no after_layer_N.csv; {what}")
    fig, ax = plt.subplots(figsize=(6, 4), dpi=100)
    for n, p in files:
        pts = read_outline(p)
        pts.append(pts[0])
        ax.plot([q[0] for q in pts], [q[1] for q in pts], label=f"after layer {n}")
    ax.set_aspect("equal")
    ax.set_xlabel("w (m), across the layer")
    ax.set_ylabel("z (m), up")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, format="png")
    plt.close(fig)
    return len(files)
