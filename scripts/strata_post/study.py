"""`study`: result columns of a study's `study.csv` (docs/studies.md) against one parameter.

The table's columns are `label`, the override keys, `status`, `wall_seconds`, `error`, then the
metrics. Completed runs only. One panel per plotted column; one line per combination of the other
varied overrides that are not tied to the horizontal column (tied: one value of it for each value
of the horizontal column, like divisions that follow a size), as in `strata study --plot`.
"""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FIXED = ("label", "status", "wall_seconds", "error")


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def read_table(path: Path) -> tuple[list[str], list[str], list[dict[str, str]]]:
    """`(override columns, metric columns, completed rows)` of a `study.csv` (or of the one in the
    folder `path`)."""
    path = Path(path)
    if path.is_dir():
        path = path / "study.csv"
    if not path.is_file():
        raise ValueError(f"{path}: not found; expected the study.csv that `strata study` writes in its output folder")
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        header = list(reader.fieldnames or [])
        rows = list(reader)
    missing = [c for c in FIXED if c not in header]
    if missing:
        raise ValueError(f"{path}: columns {', '.join(missing)} missing; not a study.csv of `strata study`")
    overrides = list(header[1:header.index("status")])
    metrics = list(header[header.index("error") + 1:])
    return overrides, metrics, [r for r in rows if r["status"] == "completed"]


def _finite(text: str) -> bool:
    value = _number(text)
    return value is not None and value == value and abs(value) != float("inf")


def _numeric(rows: list[dict[str, str]], col: str) -> bool:
    return bool(rows) and all(_number(r[col]) is not None for r in rows)


def _varies(rows: list[dict[str, str]], col: str) -> bool:
    return len({r[col] for r in rows}) > 1


def _tied(rows: list[dict[str, str]], col: str, x: str) -> bool:
    seen: dict[str, str] = {}
    return all(seen.setdefault(r[x], r[col]) == r[col] for r in rows)


def plot_study(study: Path, out: Path, x: str | None = None, y: list[str] | None = None) -> list[str]:
    """Writes the chart of the columns `y` (default: every numeric metric) against `x` (default:
    the first numeric override that varies) to `out` (PNG); returns the plotted columns."""
    overrides, metrics, rows = read_table(study)
    if not rows:
        raise ValueError(f"{study}: no completed run to plot")
    columns = overrides + ["wall_seconds"] + metrics
    numeric = [c for c in columns if _numeric(rows, c)]
    if x is None:
        x = next((c for c in overrides + metrics if c in numeric and _varies(rows, c)), None)
        if x is None:
            raise ValueError(f"{study}: no numeric column varies; columns: {', '.join(columns)}")
    elif x not in numeric:
        raise ValueError(f"{study}: --x `{x}` is not a numeric column; numeric columns: {', '.join(numeric)}")
    y = y or [c for c in metrics if c in numeric and c != x]
    bad = [c for c in y if c not in numeric]
    if bad or not y:
        raise ValueError(f"{study}: --y {', '.join(bad) or '(none)'}: numeric columns are {', '.join(numeric)}")
    split = [c for c in overrides if c != x and _varies(rows, c) and not _tied(rows, c, x)]
    groups: dict[str, list[dict[str, str]]] = {}
    for r in rows:
        groups.setdefault(", ".join(f"{c.split('.')[-1]} = {r[c]}" for c in split), []).append(r)
    fig, axes = plt.subplots(len(y), 1, figsize=(8, 3.2 * len(y)), squeeze=False, dpi=100)
    for ax, col in zip(axes[:, 0], y):
        for name, members in groups.items():
            pts = sorted((float(r[x]), float(r[col])) for r in members)
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=name or None)
        ax.set_ylabel(col)
        ax.grid(True, alpha=0.3)
        if split:
            ax.legend(fontsize="small")
    axes[-1, 0].set_xlabel(x)
    fig.suptitle(f"{Path(study).name}: {len(rows)} completed runs")
    fig.tight_layout()
    fig.savefig(out, format="png")
    plt.close(fig)
    return y


def plot_families(study: Path, out: Path, families: list[str], y: list[str]) -> int:
    """Writes the design charts of a one-family-at-a-time study to `out` (PNG): one column of
    panels per family column of `families` (a metric that holds the family's parameter for the
    runs of that family and the reference, NaN otherwise, like `d_family` of
    examples/06_three_layers_3d/study.rhai), one row per column of `y`; each panel the completed
    runs with a finite family value (`strata study` writes NaN as an empty field), in parameter
    order. Runs not completed are listed in the title by status and label (their metrics are not
    computed). Returns the number of runs drawn."""
    overrides, metrics, rows = read_table(study)
    if not rows:
        raise ValueError(f"{study}: no completed run to plot")
    columns = overrides + ["wall_seconds"] + metrics
    # A family column is empty (or NaN) outside its family: numeric where it is given.
    numeric = [c for c in columns if any(_finite(r.get(c, "")) for r in rows)]
    bad = [c for c in families + y if c not in numeric]
    if bad or not families or not y:
        raise ValueError(f"{study}: {', '.join(bad) or '(no --families or --y)'}: numeric columns are {', '.join(numeric)}")
    path = Path(study) / "study.csv" if Path(study).is_dir() else Path(study)
    with path.open(newline="") as f:
        others = [(r["label"], r["status"]) for r in csv.DictReader(f) if r["status"] != "completed"]
    fig, axes = plt.subplots(len(y), len(families), figsize=(3.0 * len(families), 2.6 * len(y)), squeeze=False, dpi=100)
    drawn = set()
    for j, family in enumerate(families):
        members = [r for r in rows if _finite(r[family])]
        for i, col in enumerate(y):
            ax = axes[i, j]
            pts = sorted((float(r[family]), float(r[col])) for r in members if _finite(r[col]))
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o")
            drawn.update(r["label"] for r in members)
            ax.grid(True, alpha=0.3)
            if j == 0:
                ax.set_ylabel(col)
            if i == len(y) - 1:
                ax.set_xlabel(family.removesuffix("_family"))
    title = f"{Path(study).name}: {len(rows)} completed runs"
    for status in sorted({st for _, st in others}):
        title += f"; {status}: {', '.join(label for label, st in others if st == status)}"
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, format="png")
    plt.close(fig)
    return len(drawn)
