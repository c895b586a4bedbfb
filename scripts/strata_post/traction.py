"""`traction`: the contact traction between a layer and its substrate against the distance to
the nozzle, from `RUN_DIR/traction.csv`.

No strata run writes that file yet (issues #17 [layers] and #19 [print3d] will). The command
reads it as: a header row, then rows of `distance` (m, signed distance along the path behind
(+) the nozzle) and one or more traction columns (Pa), each averaged over time in the nozzle's
frame. Until a run writes it, the command stops with an error naming the file.
"""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .run_dir import require_file  # noqa: E402

FILE = "traction.csv"
DISTANCE = "distance"


def plot_traction(run_dir: Path, out: Path) -> list[str]:
    """Writes the traction columns of `run_dir/traction.csv` against `distance` to `out` (PNG)."""
    path = require_file(run_dir, FILE, f"the traction figure needs {FILE} (columns `{DISTANCE}` in m, then "
                        "tractions in Pa, averaged in the nozzle's frame), which no strata run writes yet "
                        "(issues #17 [layers], #19 [print3d])")
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames or []
        rows = list(reader)
    if DISTANCE not in header or len(header) < 2:
        raise ValueError(f"{path}: expected a column `{DISTANCE}` and at least one traction column; found: {', '.join(header)}")
    columns = [c for c in header if c != DISTANCE]
    fig, ax = plt.subplots(figsize=(8, 4), dpi=100)
    for i, r in enumerate(rows, start=2):
        for c in [DISTANCE] + columns:
            try:
                float(r[c])
            except (TypeError, ValueError):
                raise ValueError(f"{path}:{i}: column `{c}` = {r[c]!r}, expected a number") from None
    d = [float(r[DISTANCE]) for r in rows]
    for c in columns:
        ax.plot(d, [float(r[c]) for r in rows], label=c)
    ax.set_xlabel("distance to the nozzle (m)")
    ax.set_ylabel("traction (Pa)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, format="png")
    plt.close(fig)
    return columns
