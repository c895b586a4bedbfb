"""Checks that independent readers (meshio, pyvista/VTK) accept a strata result series.

Set STRATA_OUT to a directory holding `result.pvd` and `steps/*.vtu` written by `strata run`:

    STRATA_OUT=path/to/out pytest scripts/tests -q
"""

import os
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from strata_post import read_pvd, read_step_meshio  # noqa: E402

OUT = os.environ.get("STRATA_OUT")
if not OUT:
    pytest.skip(
        "STRATA_OUT is not set: run `strata run` and set STRATA_OUT to its output directory "
        "(the one holding result.pvd and steps/*.vtu), e.g. `STRATA_OUT=out pytest scripts/tests -q`",
        allow_module_level=True,
    )

PVD = Path(OUT) / "result.pvd"
STEPS = read_pvd(PVD) if PVD.is_file() else []


def test_series_is_listed():
    assert PVD.is_file(), f"{PVD} does not exist"
    assert STEPS, f"{PVD} lists no steps"
    times = [t for t, _ in STEPS]
    assert times == sorted(times), f"times are not in order: {times}"
    for _, vtu in STEPS:
        assert vtu.is_file(), f"{vtu} listed in {PVD} does not exist"


def test_vtk_reads_the_pvd():
    import pyvista

    reader = pyvista.get_reader(str(PVD))
    assert np.allclose(reader.time_values, [t for t, _ in STEPS])


def _column(a, n):
    """A scalar field as shape (n,), whether the reader gives (n,) or (n, 1)."""
    a = np.asarray(a)
    assert a.shape in [(n,), (n, 1)], a.shape
    return a.reshape(n)


@pytest.mark.parametrize("step", range(len(STEPS)), ids=[p.name for _, p in STEPS])
def test_step_readers_agree(step):
    import pyvista

    _, vtu = STEPS[step]
    m = read_step_meshio(vtu)
    n = m.points.shape[0]
    assert m.points.shape == (n, 3)
    assert len(m.cells) == 1, "all cells must be of one type"
    n_cells = len(m.cells[0].data)
    assert m.cells[0].type in ("triangle", "tetra")

    u = np.asarray(m.point_data["displacement"])
    assert u.shape == (n, 3)
    p = _column(m.point_data["pressure"], n)
    sigma = np.asarray(m.cell_data["cauchy_stress"][0])
    assert sigma.shape == (n_cells, 9)
    vm = _column(m.cell_data["von_mises"][0], n_cells)
    block = _column(m.cell_data["block_id"][0], n_cells)
    assert np.issubdtype(block.dtype, np.integer)

    g = pyvista.read(str(vtu))
    assert g.n_points == n
    assert g.n_cells == n_cells
    assert np.allclose(g.points, m.points)
    assert np.allclose(g.point_data["displacement"], u)
    assert np.allclose(_column(g.point_data["pressure"], n), p, equal_nan=True)
    assert np.allclose(g.cell_data["cauchy_stress"], sigma, equal_nan=True)
    assert np.allclose(_column(g.cell_data["von_mises"], n_cells), vm, equal_nan=True)
    assert np.array_equal(_column(g.cell_data["block_id"], n_cells), block)
