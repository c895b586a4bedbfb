//! Ctrl-C (SIGINT) during `strata study`: the running run stops after its current step with
//! `interrupted` in its `run.json` and `summary.json`, no further run starts, the study's tables
//! are written with the runs not finished, and the process exits with status 130; running the
//! study again keeps nothing of the interrupted run and completes every run.

mod common;

use common::{assert_status, history_rows, interrupt_after_rows, stderr};
use std::path::Path;
use std::process::Command;

/// Two runs of the elastic wall of example 01, coarse, with steps small enough (400 of them) that
/// the first run is still going when the test interrupts it.
fn write_study(dir: &Path) -> std::path::PathBuf {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/01_elastic_wall/scene.toml");
    let script = dir.join("study.rhai");
    let text = format!(
        r#"let base = "{}";
let runs = [];
for g in [30.04e3, 60.08e3] {{
    runs.push(#{{
        label: `G${{g / 1000.0}}k`,
        set: #{{
            "materials.concrete.parameters.shear_modulus": g,
            "mesh.divisions": [4, 1, 2],
            "time.end": 1.0,
            "time.dt": 0.0025,
            "output.every": 0,
        }},
    }});
}}
"#,
        base.display()
    );
    std::fs::write(&script, text).unwrap();
    script
}

fn json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

#[test]
fn interrupted_study_stops_its_run_writes_its_tables_and_completes_when_run_again() {
    let dir = common::temp_dir("study-interrupt", "sigint");
    let script = write_study(&dir);
    let out = dir.join("out");
    let study = || {
        let mut c = Command::new(env!("CARGO_BIN_EXE_strata"));
        c.arg("study").arg(&script).arg("--out").arg(&out).args(["--jobs", "1"]);
        c
    };
    let first = out.join("runs/G30.04k");
    let interrupted = interrupt_after_rows(&mut study(), &first, 3);
    assert_status(&interrupted, 130);
    let text = stderr(&interrupted);
    assert!(text.contains("strata: interrupt: stopping after the current step"), "{text}");
    assert!(text.contains("interrupted: 0 of 2 runs completed, 0 failed, 2 interrupted or not started"), "{text}");

    let stopped_at = history_rows(&first);
    assert!(stopped_at < 400, "the run went on to its end ({stopped_at} steps): {text}");
    assert_eq!(json(&first.join("run.json"))["status"], "interrupted");
    let summary = json(&first.join("summary.json"));
    assert_eq!(summary["status"], "interrupted");
    assert_eq!(summary["counters"]["steps"], stopped_at);
    assert!(!out.join("runs/G60.08k").exists(), "the second run started after the interrupt");
    let table = json(&out.join("study.json"));
    let statuses: Vec<&str> = table["runs"].as_array().unwrap().iter().map(|r| r["status"].as_str().unwrap()).collect();
    assert_eq!(statuses, ["interrupted", "pending"]);

    let again = study().output().unwrap();
    assert_status(&again, 0);
    assert!(stderr(&again).contains("2 runs (0 completed before, 2 to run)"), "{}", stderr(&again));
    assert_eq!(json(&first.join("summary.json"))["counters"]["steps"], 400);
    let table = json(&out.join("study.json"));
    assert!(table["runs"].as_array().unwrap().iter().all(|r| r["status"] == "completed"), "{table}");
    std::fs::remove_dir_all(dir).unwrap();
}
