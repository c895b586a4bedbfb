"""`python -m strata_post study | traction | sections`: charts are written from the files they
read, and a missing file or column is an error naming it."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from strata_post.cli import main  # noqa: E402
from strata_post.run_dir import RunDirError  # noqa: E402
from strata_post.sections import plot_sections  # noqa: E402
from strata_post.study import plot_families, plot_study, read_table  # noqa: E402
from strata_post.traction import plot_traction  # noqa: E402

STUDY = """label,mesh.size,materials.m.parameters.shear_modulus,status,wall_seconds,error,height,settlement_mm,note
a,"[0.4, 0.05, 0.05]",1.0,completed,0.5,,0.05,0.28,x
b,"[0.4, 0.05, 0.1]",1.0,completed,0.5,,0.1,1.1,x
c,"[0.4, 0.05, 0.05]",2.0,completed,0.5,,0.05,0.14,x
d,"[0.4, 0.05, 0.1]",2.0,completed,0.5,,0.1,0.55,x
e,"[0.4, 0.05, 0.1]",4.0,failed,0.1,Newton failed,,,
"""


def _png_ok(path: Path) -> None:
    from matplotlib.image import imread

    img = imread(path)[..., :3]
    assert (abs(img - 1.0).max(axis=2) > 0.1).mean() > 0.01, f"{path}: (almost) blank"


def test_study_table_columns(tmp_path):
    (tmp_path / "study.csv").write_text(STUDY)
    overrides, metrics, rows = read_table(tmp_path)
    assert overrides == ["mesh.size", "materials.m.parameters.shear_modulus"]
    assert metrics == ["height", "settlement_mm", "note"]
    assert [r["label"] for r in rows] == ["a", "b", "c", "d"]


def test_study_chart(tmp_path):
    (tmp_path / "study.csv").write_text(STUDY)
    out = tmp_path / "s.png"
    assert plot_study(tmp_path, out, x="height") == ["settlement_mm"]
    _png_ok(out)
    # default x: the first numeric override that varies (mesh.size is an array, not numeric)
    assert plot_study(tmp_path / "study.csv", out) == ["height", "settlement_mm"]


def test_study_errors(tmp_path):
    with pytest.raises(ValueError, match="study.csv: not found"):
        plot_study(tmp_path, tmp_path / "s.png")
    (tmp_path / "study.csv").write_text(STUDY)
    with pytest.raises(ValueError, match="--x `note` is not a numeric column; numeric columns: "
                                         "materials.m.parameters.shear_modulus, wall_seconds, height, settlement_mm"):
        plot_study(tmp_path, tmp_path / "s.png", x="note")
    assert main(["study", str(tmp_path), "--out", str(tmp_path / "s.png"), "--y", "nope"]) == 2


def test_traction_needs_its_file(tmp_path, capsys):
    with pytest.raises(RunDirError, match="layers: no traction_<pair>.csv; the traction figure needs a layered print"):
        plot_traction(tmp_path, tmp_path / "t.png")
    assert main(["traction", str(tmp_path), "--out", str(tmp_path / "t.png")]) == 2
    assert "needs a layered print" in capsys.readouterr().err


def test_traction_chart(tmp_path):
    folder = tmp_path / "layers"
    folder.mkdir()
    header = "distance_m,mean_traction_pa,contact_length_m,samples\n"
    for pair in (0, 1):
        rows = "\n".join(f"{0.01 * i - 0.1},{-100.0 * i - 400.0 * pair},0.005,{i + 1}" for i in range(20))
        (folder / f"traction_{pair}.csv").write_text(header + rows + "\n")
    assert plot_traction(tmp_path, tmp_path / "t.png") == ["layer 1 on the bed", "layer 2 on layer 1"]
    _png_ok(tmp_path / "t.png")
    (folder / "traction_1.csv").write_text(header + "0.0,1.0,0.005,1\n0.1,abc,0.005,1\n")
    with pytest.raises(ValueError, match=r"traction_1.csv:3: expected numbers in `distance_m` and `mean_traction_pa`"):
        plot_traction(tmp_path, tmp_path / "t.png")


def test_sections_need_their_files(tmp_path):
    with pytest.raises(RunDirError, match="layers: no section_<n>.csv; the cross-section figure needs a 3D layered print"):
        plot_sections(tmp_path, tmp_path / "c.png")


def _section_rows(n: int) -> str:
    """`section_<n>.csv` of n rectangular layers 40 mm wide (half model: y from 0 to 20 mm),
    each 1 mm lower than the one before, cut by planes 1 and 2."""
    rows = ["layer,plane,x_m,segment,y_m,z_m"]
    for layer in range(1, n + 1):
        top = 0.02 * layer - 0.001 * (n - 1)
        bottom = top - 0.02
        for plane in (1, 2):
            corners = [(0.0, bottom), (0.02, bottom), (0.02, top), (0.0, top)]
            for s in range(4):
                for y, z in (corners[s], corners[(s + 1) % 4]):
                    rows.append(f"{layer},{plane},0.1,{s},{y},{z}")
    return "\n".join(rows) + "\n"


def test_sections_overlay(tmp_path):
    folder = tmp_path / "layers"
    folder.mkdir()
    for n in (1, 2, 3):
        (folder / f"section_{n}.csv").write_text(_section_rows(n))
    (folder / "summary.json").write_text('{"half_model": true, "symmetry_plane_y_m": 0.0}')
    assert plot_sections(tmp_path, tmp_path / "c.png") == 3
    _png_ok(tmp_path / "c.png")
    assert main(["sections", str(tmp_path), "--out", str(tmp_path / "d.png")]) == 0
    (folder / "section_4.csv").write_text("layer,plane,x_m,segment,y_m,z_m\n1,2,0.1,0,0.0,zero\n")
    with pytest.raises(ValueError, match=r"section_4.csv:2: expected integers"):
        plot_sections(tmp_path, tmp_path / "c.png")
    (folder / "section_4.csv").write_text("layer,plane,x_m,segment,y_m,z_m\n1,2,0.1,0,0.0,0.0\n")
    with pytest.raises(ValueError, match=r"segment 0 of layer 1, plane 2 has 1 rows, expected 2"):
        plot_sections(tmp_path, tmp_path / "c.png")


FAMILIES = """label,nozzle.width,nozzle.speed,status,wall_seconds,error,eps_w3,d_family,v_family
reference,0.04,0.05,completed,1.0,,0.07,0.04,0.05
d0.03,0.03,0.05,completed,1.0,,0.05,0.03,
d0.02,0.02,0.05,failed,1.0,inverted,,,
v0.1,0.04,0.1,completed,1.0,,0.09,NaN,0.1
"""


def test_family_charts(tmp_path):
    (tmp_path / "study.csv").write_text(FAMILIES)
    out = tmp_path / "f.png"
    assert plot_families(tmp_path, out, ["d_family", "v_family"], ["eps_w3"]) == 3
    _png_ok(out)
    with pytest.raises(ValueError, match="nope: numeric columns are"):
        plot_families(tmp_path, out, ["nope"], ["eps_w3"])
    assert main(["study", str(tmp_path), "--out", str(out), "--families", "d_family", "--y", "eps_w3"]) == 0
