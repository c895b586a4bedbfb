"""`python -m strata_post render`: the image is written, non-empty, and shows the body where it is.

The body is checked pixel by pixel: the non-white pixels of the axes box are compared with the
pixels whose centre lies in the body, rasterised here with numpy from the same triangles
(independently of matplotlib). The two rasterisation rules (Agg's fill without antialiasing,
the centre test here) may decide differently only for pixels within a pixel of the outline: so
no drawn pixel may lie more than 1 px outside the body, and every pixel more than 1 px inside it
must be drawn (measured: 0 violations on examples 01 and 02; the body moved by 3 px gives
hundreds). The drawn fraction is also checked against the body's exact area fraction (the sum of
the triangle areas, or the box's projected rectangle, over the area of the axes box), within the
number of outline pixels over the box's pixel count (each outline pixel may go either way).

Runs on synthetic run folders (always), on the run of STRATA_OUT (3D, example 01 in CI) and on
STRATA_OUT_2D (a 2D PFEM run, example 02 shortened in CI) when they are set.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from pictures import boundary_pixels, dilated, drawn_mask, eroded, expected_mask, write_run  # noqa: E402

from strata_post.cli import main  # noqa: E402
from strata_post.fields import FieldError, read_step  # noqa: E402
from strata_post.render import projected_triangles, render  # noqa: E402
from strata_post.run_dir import RunDirError, pick_step  # noqa: E402


def _l_shape_run(tmp_path: Path) -> Path:
    """An L-shaped 2D body (a 0.3 × 0.02 m layer and a 0.04 × 0.03 m column on it) of triangles."""
    xs, ys = np.linspace(0, 0.3, 31), np.linspace(0, 0.05, 6)
    pts = np.array([[x, y, 0.0] for y in ys for x in xs])
    triangles: list[list[int]] = []
    for r in range(5):
        for c in range(30):
            if r >= 2 and not (26 <= c < 30):
                continue
            a, b = r * 31 + c, r * 31 + c + 1
            triangles += [[a, b, b + 31], [a, b + 31, a + 31]]
    used = np.unique(triangles)
    remap = -np.ones(len(pts), int)
    remap[used] = np.arange(len(used))
    pts, cells = pts[used], remap[np.array(triangles)]
    run = tmp_path / "run2d"
    write_run(run, pts, cells, "triangle",
              {"pressure": pts[:, 1].copy(), "velocity": np.tile([1.0, 0.0, 0.0], (len(pts), 1))},
              {"age": np.arange(len(cells), dtype=float), "yielded": (np.arange(len(cells)) % 2).astype(float)},
              steps=(0, 10))
    return run


def check_body_is_drawn(run: Path, out: Path, field: str, exact_area: float | None = None) -> None:
    done = render(run, out, field=field)
    assert out.is_file() and out.stat().st_size > 1000, f"{out}: not written or empty"
    st = read_step(pick_step(run, None)[2])
    tri, _, _ = projected_triangles(st)
    drawn, expected = drawn_mask(out, done.frame), expected_mask(tri, done.frame)
    assert expected.sum() > 0.05 * expected.size, "the body fills too little of the frame to test"
    outside = int((drawn & ~dilated(expected, 1)).sum())
    missing = int((eroded(expected, 1) & ~drawn).sum())
    assert outside == 0, f"{out}: {outside} pixels drawn more than 1 px outside the body"
    assert missing == 0, f"{out}: {missing} pixels more than 1 px inside the body are not drawn"
    tolerance = boundary_pixels(expected)
    if exact_area is not None:
        fr = done.frame
        box = (fr.x1 - fr.x0) * (fr.y1 - fr.y0) * (fr.width - 4) * (fr.height - 4) / (fr.width * fr.height)
        fraction = drawn.mean()
        assert abs(fraction - exact_area / box) <= tolerance / drawn.size, (fraction, exact_area / box)


def _areas(tri: np.ndarray) -> float:
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    u, v = b - a, c - a
    return float(np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]).sum() / 2)


@pytest.mark.parametrize("field", ["pressure", "age", "yielded", "velocity"])
def test_synthetic_2d_body_is_drawn(tmp_path, field):
    run = _l_shape_run(tmp_path)
    st = read_step(pick_step(run, None)[2])
    check_body_is_drawn(run, tmp_path / f"{field}.png", field, exact_area=_areas(projected_triangles(st)[0]))


def test_cli_writes_the_png_and_picks_the_step(tmp_path, capsys):
    run = _l_shape_run(tmp_path)
    out = tmp_path / "p.png"
    assert main(["render", str(run), "--out", str(out), "--field", "age", "--step", "0", "--edges"]) == 0
    assert out.stat().st_size > 1000
    assert "step 0" in capsys.readouterr().out


def test_missing_field_names_it_and_lists_the_available(tmp_path, capsys):
    run = _l_shape_run(tmp_path)
    with pytest.raises(FieldError, match=r"no field `von_mises`; available: pressure, velocity .*age, yielded"):
        render(run, tmp_path / "x.png", field="von_mises")
    assert main(["render", str(run), "--out", str(tmp_path / "x.png"), "--field", "von_mises"]) == 2
    assert "no field `von_mises`" in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()


def test_missing_step_lists_the_written_ones(tmp_path):
    run = _l_shape_run(tmp_path)
    with pytest.raises(RunDirError, match="step 5 was not written; written steps: 0, 10"):
        render(run, tmp_path / "x.png", step=5)


def test_not_a_run_folder(tmp_path):
    with pytest.raises(RunDirError, match="result.pvd: not found"):
        render(tmp_path, tmp_path / "x.png")


def test_synthetic_3d_box_side_view(tmp_path):
    """A 0.4 × 0.05 × 0.2 m box of tetrahedra seen along +y: its projection is the 0.4 × 0.2 m
    rectangle, drawn from its boundary faces only."""
    import itertools

    nx, ny, nz = 8, 2, 4
    idx = lambda i, j, k: (k * (ny + 1) + j) * (nx + 1) + i
    pts = np.array([[0.4 * i / nx, 0.05 * j / ny, 0.2 * k / nz]
                    for k in range(nz + 1) for j in range(ny + 1) for i in range(nx + 1)])
    tets = []
    for i, j, k in itertools.product(range(nx), range(ny), range(nz)):
        c = [idx(i + a, j + b, k + d) for d in (0, 1) for b in (0, 1) for a in (0, 1)]
        # the six tetrahedra of a cube around its 0–7 diagonal
        for p in ([1, 3], [3, 2], [2, 6], [6, 4], [4, 5], [5, 1]):
            tets.append([c[0], c[p[0]], c[p[1]], c[7]])
    run = tmp_path / "run3d"
    write_run(run, pts, np.array(tets), "tetra", {"pressure": pts[:, 2].copy()},
              {"von_mises": np.ones(len(tets))})
    check_body_is_drawn(run, tmp_path / "box.png", "von_mises", exact_area=0.4 * 0.2)


@pytest.mark.parametrize("env,field", [("STRATA_OUT", "von_mises"), ("STRATA_OUT_2D", "pressure"),
                                       ("STRATA_OUT_2D", "age")])
def test_a_real_run_is_drawn(tmp_path, env, field):
    run = os.environ.get(env)
    if not run:
        pytest.skip(f"{env} is not set (the output folder of a strata run; .ci/run sets it)")
    check_body_is_drawn(Path(run), tmp_path / f"{env}_{field}.png", field)
