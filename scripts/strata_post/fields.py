"""The fields of one result step: which exist, and one scalar value per cell or point to colour by."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .series import read_step_meshio


class FieldError(ValueError):
    """A field that the step does not have (the message lists the ones it has)."""


@dataclass(frozen=True)
class Step:
    """One step of a run: current positions, one cell block, and its fields.

    `points` are the current (deformed) positions as strata writes them (m); `cells` the node
    indices of the triangles (2D) or tetrahedra (3D); `dim` 2 when every z is 0 and the cells
    are triangles, else 3.
    """

    path: Path
    points: np.ndarray
    cells: np.ndarray
    cell_type: str
    point_data: dict[str, np.ndarray]
    cell_data: dict[str, np.ndarray]

    @property
    def dim(self) -> int:
        return 2 if self.cell_type == "triangle" else 3


def read_step(vtu_path: Path) -> Step:
    """Reads a strata `.vtu` (one block of triangles or tetrahedra) into a [`Step`]."""
    m = read_step_meshio(vtu_path)
    if len(m.cells) != 1 or m.cells[0].type not in ("triangle", "tetra"):
        kinds = ", ".join(c.type for c in m.cells)
        raise ValueError(f"{vtu_path}: expected one block of triangles or tetrahedra, found: {kinds}")
    n, n_cells = len(m.points), len(m.cells[0].data)
    point_data = {k: np.asarray(v).reshape(n, -1) for k, v in m.point_data.items()}
    cell_data = {k: np.asarray(v[0]).reshape(n_cells, -1) for k, v in m.cell_data.items()}
    return Step(Path(vtu_path), np.asarray(m.points, float), np.asarray(m.cells[0].data), m.cells[0].type,
                point_data, cell_data)


def _describe(name: str, a: np.ndarray) -> str:
    return name if a.shape[1] == 1 else f"{name} (|{name}|, {a.shape[1]} components)"


def available_fields(step: Step) -> list[str]:
    """The fields that can colour a picture: scalars and vectors (3 components, shown as their
    magnitude), point fields first; tensors (9 components) are left out."""
    out = []
    for data in (step.point_data, step.cell_data):
        out += [_describe(k, v) for k, v in data.items() if v.shape[1] in (1, 3)]
    return out


@dataclass(frozen=True)
class Scalar:
    """One value per point (`on == "point"`) or per cell (`on == "cell"`), with its name."""

    name: str
    on: str
    values: np.ndarray


def scalar_field(step: Step, name: str) -> Scalar:
    """The field `name` as one scalar per point or cell: a scalar as it is, a 3-vector as its
    magnitude. Raises [`FieldError`] naming the field and listing the available ones."""
    for on, data in (("point", step.point_data), ("cell", step.cell_data)):
        if name in data:
            a = data[name].astype(float)
            if a.shape[1] == 1:
                return Scalar(name, on, a[:, 0])
            if a.shape[1] == 3:
                return Scalar(f"|{name}|", on, np.linalg.norm(a, axis=1))
            raise FieldError(
                f"{step.path}: field `{name}` has {a.shape[1]} components; a picture is coloured by a "
                f"scalar or a vector's magnitude: {', '.join(available_fields(step))}"
            )
    raise FieldError(
        f"{step.path}: no field `{name}`; available: {', '.join(available_fields(step))}"
    )
