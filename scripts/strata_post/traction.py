"""`traction`: the contact traction between every layer and its substrate (and layer 1 and the
bed) against the distance to the nozzle, from `RUN_DIR/layers/traction_<pair>.csv`.

A layered print (`[nozzle.layer_bodies]`, docs/output.md `layers/`) writes one file per pair:
pair 0 is layer 1 on the bed, pair k layer k+1 on layer k. Columns: `distance_m` (x − x_nozzle,
m), `mean_traction_pa` (the vertical traction averaged over the steps while the upper layer is
printed, compression < 0), `contact_length_m` (2D; `contact_area_m2` in 3D), `samples`. A run
that is not a layered print has no `layers/` folder, and the command stops with an error naming
it.
"""

from __future__ import annotations

import csv
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .run_dir import RunDirError  # noqa: E402

FOLDER = "layers"
DISTANCE = "distance_m"
TRACTION = "mean_traction_pa"
_NAME = re.compile(r"traction_(\d+)\.csv$")


def _read(path: Path) -> tuple[list[float], list[float]]:
    """`distance_m` and `mean_traction_pa` of one pair file; errors name `file:line` or the columns."""
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames or []
        rows = list(reader)
    if DISTANCE not in header or TRACTION not in header:
        raise ValueError(f"{path}: expected columns `{DISTANCE}` and `{TRACTION}`; found: {', '.join(header)}")
    d, t = [], []
    for i, r in enumerate(rows, start=2):
        try:
            d.append(float(r[DISTANCE]))
            t.append(float(r[TRACTION]))
        except (TypeError, ValueError):
            raise ValueError(f"{path}:{i}: expected numbers in `{DISTANCE}` and `{TRACTION}`") from None
    return d, t


def plot_traction(run_dir: Path, out: Path) -> list[str]:
    """Writes every pair's traction against the distance to the nozzle to `out` (PNG); returns the
    pair labels drawn."""
    folder = run_dir / FOLDER
    files = sorted((p for p in folder.glob("traction_*.csv") if _NAME.search(p.name)),
                   key=lambda p: int(_NAME.search(p.name).group(1))) if folder.is_dir() else []
    if not files:
        raise RunDirError(f"{folder}: no traction_<pair>.csv; the traction figure needs a layered print "
                          "(`[nozzle.layer_bodies]`, e.g. examples/04_three_layers_2d)")
    fig, ax = plt.subplots(figsize=(8, 4), dpi=100)
    labels = []
    for path in files:
        pair = int(_NAME.search(path.name).group(1))
        label = "layer 1 on the bed" if pair == 0 else f"layer {pair + 1} on layer {pair}"
        d, t = _read(path)
        ax.plot(d, t, label=label)
        labels.append(label)
    ax.set_xlabel("distance to the nozzle x − x_nozzle (m)")
    ax.set_ylabel("mean vertical traction (Pa, compression < 0)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, format="png")
    plt.close(fig)
    return labels
