//! `strata accuracy` end to end: the example wall turned into a laterally confined column (rollers
//! on every side and the base) against its finite-strain closed form, a failed run (exit status
//! 1), and the exit status 2 with a useful message for every kind of bad input (before anything
//! runs or is written).

mod common;

use common::assert_status;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The example scene shipped with the repository.
fn example_scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/01_elastic_wall/scene.toml")
}

/// Runs `strata accuracy` with `args`.
fn accuracy<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strata")).arg("accuracy").args(args).output().expect("start the strata binary")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Rollers on the four sides and the base: uniaxial strain, the example's wall becomes a
/// laterally confined column.
const CONFINED: &str = r#"boundary=[{set="bottom", type="roller"}, {set="left", type="roller"}, {set="right", type="roller"}, {set="front", type="roller"}, {set="back", type="roller"}]"#;

/// Top settlement of the confined column, finite strain (the closed form of
/// tests/tests/fresh_concrete_scene.rs): with the Hencky law in uniaxial strain the Kirchhoff
/// stress `M ln λ` equals `λ P` with the nominal stress `P = −ρ g (H − Z)`, so
/// `ln λ = −λ ρ g (H − Z)/M`, `M = K + 4G/3`, and `u_top = ∫_0^H (λ − 1) dZ` (midpoint rule on
/// 20 000 intervals, Newton for λ: error ~1e-10 relative). The example's values: H = 0.2 m,
/// ρ = 2070 kg/m³, K = 65.08 kPa, G = 30.04 kPa, g = 9.81 m/s².
fn confined_settlement() -> f64 {
    let (h, c) = (0.2, 2070.0 * 9.81 / (65.08e3 + 4.0 * 30.04e3 / 3.0));
    let n = 20_000;
    (0..n)
        .map(|i| {
            let a = c * (h - (i as f64 + 0.5) * h / n as f64);
            let mut l = 1.0f64;
            for _ in 0..50 {
                l -= (l.ln() + a * l) / (1.0 / l + a);
            }
            (l - 1.0) * h / n as f64
        })
        .sum()
}

/// `accuracy.csv` as a header and rows of fields.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let csv = std::fs::read_to_string(path).expect("read accuracy.csv");
    let mut lines = csv.lines().map(fields);
    let header = lines.next().expect("a header");
    (header, lines.collect())
}

/// Splits a CSV line, honouring double-quoted fields (`"[2, 1, 2]"`).
fn fields(line: &str) -> Vec<String> {
    let (mut fields, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    for c in line.chars() {
        match (c, quoted) {
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    fields.push(cur);
    fields
}

/// Field `name` of `row` as a number.
fn number(header: &[String], row: &[String], name: &str) -> f64 {
    let c = header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    row[c].parse().unwrap_or_else(|_| panic!("{name} = {:?} is not a number", row[c]))
}

/// Three uniform refinements (every cell edge halved each time) of the confined column against
/// the closed form: the CSV has one row per level with the documented columns, the error falls
/// with every refinement (the independent physical check), the finest error is small, the times
/// are positive, and the SVG, the JSON and the run folders are written.
#[test]
fn confined_column_converges_to_the_closed_form() {
    let dir = temp_dir("column");
    let out = dir.join("out");
    let exact = confined_settlement();
    let o = accuracy(&[
        example_scene().display().to_string(),
        "--set".into(),
        CONFINED.into(),
        "--set".into(),
        "time.dt=1.0".into(),
        "--set".into(),
        "output.every=0".into(),
        "--vary".into(),
        "mesh.divisions=[4,1,2],[8,2,4],[16,4,8]".into(),
        "--repeats".into(),
        "1".into(),
        "--columns".into(),
        "top_settlement".into(),
        format!("--exact={exact:e}"),
        "--out".into(),
        out.display().to_string(),
    ]);
    assert_status(&o, 0);
    let stdout = text(&o.stdout);
    assert!(stdout.contains("relative l2 error of the final [top_settlement] against the closed form"), "{stdout}");
    assert!(stdout.contains("| mesh.divisions"), "the table is printed: {stdout}");
    assert!(text(&o.stderr).contains("(repeat 1/1)"), "progress lines: {}", text(&o.stderr));

    let (header, rows) = read_csv(&out.join("accuracy.csv"));
    let expected = "label,mesh.divisions,status,n_equations,steps,newton_iterations,wall_median,wall_min,wall_max,\
                    solve_median,total_median,error,top_settlement";
    assert_eq!(header.join(","), expected);
    assert_eq!(rows.len(), 3, "one row per level: {rows:?}");
    let mut errors = Vec::new();
    let mut equations = Vec::new();
    for (r, level) in rows.iter().zip(["[4, 1, 2]", "[8, 2, 4]", "[16, 4, 8]"]) {
        assert_eq!(r.len(), header.len(), "{r:?}");
        assert_eq!((r[1].as_str(), r[2].as_str()), (level, "completed"));
        for t in ["wall_median", "wall_min", "wall_max", "solve_median", "total_median"] {
            assert!(number(&header, r, t) > 0.0, "{t} in {r:?}");
        }
        assert_eq!(number(&header, r, "steps"), 1.0);
        let u = number(&header, r, "top_settlement");
        let e = number(&header, r, "error");
        assert!(((e - (u - exact).abs() / exact.abs()) / e).abs() < 1e-12, "{e} vs {u}, {exact}");
        errors.push(e);
        equations.push(number(&header, r, "n_equations"));
    }
    eprintln!("errors {errors:?}, equations {equations:?}, exact {exact:e}");
    assert!(equations.windows(2).all(|w| w[1] > w[0]), "{equations:?}");
    assert!(errors.windows(2).all(|w| w[1] < w[0]), "the error falls with refinement: {errors:?}");
    // Measured (relative): 1.8e-2, 5.8e-4, 2.0e-4; the finest has 8 cells over the height.
    assert!(errors[2] < 1e-3, "{errors:?}");

    let svg = std::fs::read_to_string(out.join("error_vs_time.svg")).expect("the plot");
    assert!(svg.contains("<svg") && svg.contains("</svg>") && svg.contains("error vs wall time"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("accuracy.json")).unwrap()).unwrap();
    assert_eq!(json["reference"]["kind"], "exact");
    assert_eq!(json["rows"].as_array().map(Vec::len), Some(3));
    assert_eq!(json["rows"][2]["set"]["mesh.divisions"], serde_json::json!([16, 4, 8]));
    for level in ["divisions=4,1,2", "divisions=8,2,4", "divisions=16,4,8"] {
        assert!(out.join("runs").join(level).join("summary.json").exists(), "{level}");
    }
}

/// A run that fails is recorded (status `failed`, no error, its other repeats skipped), the
/// others complete, and the exit status is 1.
#[test]
fn a_failed_run_is_recorded_and_the_exit_status_is_1() {
    let dir = temp_dir("failed");
    let out = dir.join("out");
    let o = accuracy(&[
        example_scene().display().to_string(),
        "--set".into(),
        "mesh.divisions=[4,1,2]".into(),
        "--set".into(),
        "time.dt=1.0".into(),
        "--set".into(),
        "output.every=0".into(),
        // One Newton iteration without step cuts cannot converge.
        "--set".into(),
        "solver.max_cuts=0".into(),
        "--vary".into(),
        "solver.max_iterations=1,25".into(),
        "--repeats".into(),
        "2".into(),
        "--columns".into(),
        "top_settlement".into(),
        "--exact=-4.6e-3".into(),
        "--out".into(),
        out.display().to_string(),
    ]);
    assert_status(&o, 1);
    assert!(text(&o.stderr).contains("max_iterations=1 (repeat 1/2): failed"), "{}", text(&o.stderr));
    let (header, rows) = read_csv(&out.join("accuracy.csv"));
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert_eq!(rows[0][column("status")], "failed");
    assert_eq!(rows[0][column("error")], "");
    assert_eq!(rows[1][column("status")], "completed");
    assert!(number(&header, &rows[1], "error") > 0.0);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("accuracy.json")).unwrap()).unwrap();
    assert_eq!(json["rows"][0]["wall_seconds"], serde_json::json!([]), "the failed run is not repeated");
    assert!(json["rows"][0]["failure"].as_str().is_some_and(|f| !f.is_empty()));
    assert_eq!(json["rows"][1]["wall_seconds"].as_array().map(Vec::len), Some(2));
}

/// Invalid input exits with status 2, says what is wrong and what is allowed, and writes nothing.
#[test]
fn bad_input_is_rejected_before_anything_runs() {
    let dir = temp_dir("bad");
    let out = dir.join("out");
    let scene = example_scene().display().to_string();
    let run = |extra: &[&str]| {
        let mut args = vec![scene.clone(), "--out".into(), out.display().to_string()];
        args.extend(extra.iter().map(|s| (*s).to_string()));
        let o = accuracy(&args);
        assert_status(&o, 2);
        assert!(!out.exists(), "nothing is written for invalid input ({extra:?})");
        text(&o.stderr)
    };
    let cases: &[(&[&str], &[&str])] = &[
        // An unknown key: the key path and the allowed keys.
        (&["--vary", "mesh.sise=1,2", "--columns", "top_settlement"], &["mesh.sise", "expected one of", "divisions"]),
        // A bad value: the key and the allowed range.
        (&["--vary", "time.dt=-1,0.5", "--columns", "top_settlement"], &["time.dt", "must be in"]),
        // A malformed --vary.
        (&["--vary", "mesh.divisions", "--columns", "top_settlement"], &["--vary `mesh.divisions`", "KEY=V1,V2"]),
        (&["--vary", "mesh.divisions=[4,2,2],[8,2", "--columns", "top_settlement"], &["unbalanced"]),
        // A key both fixed and varied, or varied twice.
        (&["--vary", "time.dt=0.5,1", "--set", "time.dt=0.1", "--columns", "top_settlement"], &["also fixed by --set"]),
        (&["--vary", "time.dt=0.5", "--vary", "time.dt=1", "--columns", "top_settlement"], &["varied twice"]),
        // A column that is not in history.csv: named, with the available ones.
        (
            &["--vary", "time.dt=0.5,1", "--columns", "top_settlement,nope"],
            &["`nope`", "top_settlement, side_bulge, base_pressure"],
        ),
        // No [verification] table and no --columns: both ways are explained.
        (&["--vary", "time.dt=0.5,1"], &["[verification]", "--columns"]),
        // One closed-form value per column.
        (
            &["--vary", "time.dt=0.5,1", "--columns", "top_settlement", "--exact", "1,2"],
            &["--exact has 2 value(s) for 1"],
        ),
        // Without closed-form values the finest run is the reference: two combinations at least.
        (&["--vary", "time.dt=0.5", "--columns", "top_settlement"], &["at least two combinations"]),
        // clap's own checks (status 2 too).
        (&["--vary", "time.dt=0.5,1", "--columns", "top_settlement", "--exact", "x"], &["--exact"]),
        (&["--vary", "time.dt=0.5,1", "--columns", "top_settlement", "--repeats", "0"], &["--repeats"]),
        (&["--columns", "top_settlement"], &["--vary"]),
    ];
    for (args, needles) in cases {
        let message = run(args);
        for n in *needles {
            assert!(message.contains(n), "{args:?}: expected {n:?} in:\n{message}");
        }
    }
}

/// A fresh, empty directory of this test alone (tests run in parallel).
fn temp_dir(test: &str) -> PathBuf {
    common::temp_dir("accuracy", test)
}
