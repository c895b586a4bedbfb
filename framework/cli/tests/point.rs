//! End-to-end tests of `strata point`: the material-point driver on the built-in
//! `log_strain_elastic` law, its CSV output (one row per sampled time, `t = 0` included, so
//! `steps + 1` rows) and its exit statuses (0 success, 1 a material failure, 2 invalid input).

mod common;

use common::{assert_status, stderr};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A Hencky-elastic material file.
const MATERIAL: &str = r#"
law = "log_strain_elastic"

[parameters]
bulk_modulus = 65.08e3
shear_modulus = 30.04e3
density = 2070
"#;

/// Writes `text` as `name` in `dir` and returns its path.
fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write a test file");
    path
}

/// Runs `strata point MATERIAL ARGS... --out OUT`.
fn point(material: &Path, args: &[&str], out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strata"))
        .arg("point")
        .arg(material)
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("start the strata binary")
}

/// The header and the numeric rows of a CSV file.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).expect("read the output CSV");
    let mut lines = text.lines();
    let header = lines.next().expect("a header").split(',').map(str::to_string).collect();
    let rows = lines.map(|l| l.split(',').map(|c| c.parse().expect("a number")).collect()).collect();
    (header, rows)
}

/// The value of `column` in `row`.
fn column(header: &[String], row: &[f64], column: &str) -> f64 {
    row[header.iter().position(|h| h == column).unwrap_or_else(|| panic!("no column {column} in {header:?}"))]
}

/// Uniaxial strain to λ = 1.1 in 10 steps: 11 rows (t = 0 included), and the final Kirchhoff
/// stress is Hencky's closed form `τ_11 = K ln λ + 2G (ln λ - ln λ / 3)`.
#[test]
fn uniaxial_matches_the_closed_form() {
    let dir = temp_dir("uniaxial");
    let material = write(&dir, "MATERIAL.toml", MATERIAL);
    let out = dir.join("uniaxial.csv");
    let o = point(&material, &["--path", "uniaxial", "--stretch", "1.1", "--duration", "1", "--steps", "10"], &out);
    assert_status(&o, 0);
    let summary = String::from_utf8_lossy(&o.stdout);
    assert!(summary.contains("10 steps") && summary.contains("von Mises") && summary.contains("uniaxial.csv"));
    let (header, rows) = read_csv(&out);
    assert_eq!(&header[..2], ["time", "F11"]);
    assert!(header.contains(&"kirchhoff_11".to_string()) && header.contains(&"von_mises".to_string()));
    assert_eq!(rows.len(), 11);
    assert_eq!(column(&header, &rows[0], "time"), 0.0);
    assert_eq!(column(&header, &rows[0], "kirchhoff_11"), 0.0);
    let last = &rows[10];
    assert_eq!(column(&header, last, "time"), 1.0);
    assert_eq!(column(&header, last, "F11"), 1.1);
    let (k, g, e) = (65.08e3, 30.04e3, 1.1_f64.ln());
    let expected = k * e + 2.0 * g * (e - e / 3.0);
    let tau = column(&header, last, "kirchhoff_11");
    assert!(((tau - expected) / expected).abs() < 1e-9, "τ_11 = {tau}, closed form {expected}");
    // σ = τ / det F.
    assert!((column(&header, last, "cauchy_11") - tau / 1.1).abs() < 1e-9 * expected);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Simple shear and the other analytic paths run.
#[test]
fn other_paths_run() {
    let dir = temp_dir("paths");
    let material = write(&dir, "MATERIAL.toml", MATERIAL);
    let out = dir.join("out.csv");
    let cases: [&[&str]; 4] = [
        &["--path", "simple_shear", "--rate", "0.2", "--duration", "1", "--steps", "5"],
        &["--path", "pure_shear", "--stretch", "0.9", "--duration", "1", "--steps", "5"],
        &["--path", "hold", "--stretch", "0.95", "--duration", "3600", "--steps", "5"],
        &["--path", "cyclic", "--amplitude", "0.05", "--period", "1", "--duration", "2", "--steps", "5"],
    ];
    for args in cases {
        let o = point(&material, args, &out);
        assert_status(&o, 0);
        let (header, rows) = read_csv(&out);
        assert_eq!(rows.len(), 6, "{args:?}");
        assert!(rows.iter().all(|r| r.len() == header.len() && r.iter().all(|x| x.is_finite())), "{args:?}");
        if args[1] == "simple_shear" {
            assert!((column(&header, &rows[5], "F12") - 0.2).abs() < 1e-15);
            assert!(column(&header, &rows[5], "kirchhoff_12") > 0.0);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// An unknown parameter in the material file → status 2 naming it, its key path and the file.
#[test]
fn unknown_parameter_is_rejected() {
    let dir = temp_dir("unknown-parameter");
    let material = write(&dir, "MATERIAL.toml", &format!("{MATERIAL}poisson_ratio = 0.2\n"));
    let out = dir.join("out.csv");
    let o = point(&material, &["--path", "uniaxial", "--stretch", "1.1", "--duration", "1", "--steps", "2"], &out);
    assert_status(&o, 2);
    let err = stderr(&o);
    assert!(err.contains("parameters.poisson_ratio") && err.contains("shear_modulus"), "{err}");
    assert!(err.contains(&material.display().to_string()), "{err}");
    // An unknown top-level key is rejected too.
    let material = write(&dir, "MATERIAL.toml", &format!("blocks = [\"a\"]\n{MATERIAL}"));
    let o = point(&material, &["--path", "uniaxial", "--stretch", "1.1", "--duration", "1", "--steps", "2"], &out);
    assert_status(&o, 2);
    assert!(stderr(&o).contains("blocks"), "{}", stderr(&o));
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Missing, extra and out-of-range options → status 2 naming the option.
#[test]
fn options_are_checked_per_path() {
    let dir = temp_dir("options");
    let material = write(&dir, "MATERIAL.toml", MATERIAL);
    let out = dir.join("out.csv");
    let cases: [(&[&str], &str); 6] = [
        (&["--path", "uniaxial", "--duration", "1", "--steps", "10"], "--stretch"),
        (&["--path", "uniaxial", "--stretch", "1.1", "--rate", "1", "--duration", "1", "--steps", "1"], "--rate"),
        (&["--path", "cyclic", "--amplitude", "0.1", "--duration", "1", "--steps", "1"], "--period"),
        (&["--path", "simple_shear", "--rate", "1", "--steps", "1"], "--duration"),
        (&["--path", "uniaxial", "--stretch", "-1", "--duration", "1", "--steps", "1"], "--stretch"),
        (&["--path", "biaxial", "--duration", "1", "--steps", "1"], "simple_shear"),
    ];
    for (args, needle) in cases {
        let o = point(&material, args, &out);
        assert_status(&o, 2);
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A material failure (a stretch of 1e200 overflows `b_e`) → status 1 naming the time.
#[test]
fn material_failure_is_status_1() {
    let dir = temp_dir("failure");
    let material = write(&dir, "MATERIAL.toml", MATERIAL);
    let o = point(
        &material,
        &["--path", "uniaxial", "--stretch", "1e200", "--duration", "1", "--steps", "1"],
        &dir.join("o.csv"),
    );
    assert_status(&o, 1);
    assert!(stderr(&o).contains("t = 1e0 s"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `csv:FILE` drives the table's own times (and refuses `--duration`/`--steps`); decreasing times
/// are rejected with status 2 naming the file and the line.
#[test]
fn csv_tables() {
    let dir = temp_dir("csv");
    let material = write(&dir, "MATERIAL.toml", MATERIAL);
    let out = dir.join("out.csv");
    let header = "time,F11,F12,F13,F21,F22,F23,F31,F32,F33\n";
    let table = write(
        &dir,
        "table.csv",
        &format!("{header}0,1,0,0,0,1,0,0,0,1\n0.5,1.05,0,0,0,1,0,0,0,1\n2,1.1,0,0,0,1,0,0,0,1\n"),
    );
    let path = format!("csv:{}", table.display());
    let o = point(&material, &["--path", &path], &out);
    assert_status(&o, 0);
    let (header_cols, rows) = read_csv(&out);
    assert_eq!(rows.iter().map(|r| r[0]).collect::<Vec<_>>(), vec![0.0, 0.5, 2.0]);
    let (k, g, e) = (65.08e3, 30.04e3, 1.1_f64.ln());
    let expected = k * e + 2.0 * g * (e - e / 3.0);
    let tau = column(&header_cols, &rows[2], "kirchhoff_11");
    assert!(((tau - expected) / expected).abs() < 1e-9, "τ_11 = {tau}, closed form {expected}");

    let o = point(&material, &["--path", &path, "--steps", "4"], &out);
    assert_status(&o, 2);
    assert!(stderr(&o).contains("--steps"), "{}", stderr(&o));

    let bad = write(
        &dir,
        "decreasing.csv",
        &format!("{header}0,1,0,0,0,1,0,0,0,1\n2,1.05,0,0,0,1,0,0,0,1\n1,1.1,0,0,0,1,0,0,0,1\n"),
    );
    let o = point(&material, &["--path", &format!("csv:{}", bad.display())], &out);
    assert_status(&o, 2);
    let err = stderr(&o);
    assert!(err.contains(&format!("{}:4", bad.display())) && err.contains("increase strictly"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A fresh, empty directory of this test alone (tests run in parallel).
fn temp_dir(test: &str) -> PathBuf {
    common::temp_dir("point", test)
}
