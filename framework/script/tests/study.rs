//! Parameter studies: expansion helpers, validation before any run, failed runs, resume, the
//! result table against the runs' own files, script errors with positions, sandbox limits, plots.

use serde_json::Value;
use std::path::{Path, PathBuf};
use strata_builtin::builtin_registry;
use strata_script::{RunStatus, StudyOptions, plan_study, run_study};

/// A small 3D wall (48 tetrahedra, 2 steps): runs take milliseconds.
const SCENE: &str = r#"
title = "tiny wall"
[mesh]
generator = "box"
size = [0.4, 0.05, 0.2]
divisions = [4, 1, 2]
[materials.concrete]
law = "log_strain_elastic"
blocks = ["domain"]
[materials.concrete.parameters]
bulk_modulus = 65.08e3
shear_modulus = 30.04e3
density = 2070.0
[effects]
gravity = true
[gravity]
acceleration = [0.0, 0.0, -9.81]
amplitude = [[0.0, 0.0], [1.0, 1.0]]
[[boundary]]
set = "bottom"
type = "fixed"
[time]
end = 1.0
dt = 0.5
[output]
every = 0
[[probes]]
name = "top"
quantity = "displacement"
component = "z"
point = [0.2, 0.025, 0.2]
"#;

/// A fresh directory with `scene.toml` and `study.rhai` (`script`).
fn setup(name: &str, script: &str) -> (PathBuf, StudyOptions) {
    let dir = std::env::temp_dir().join(format!("strata_study_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("scene.toml"), SCENE).unwrap();
    std::fs::write(dir.join("study.rhai"), script).unwrap();
    let options = StudyOptions {
        script: dir.join("study.rhai"),
        jobs: 1,
        out: dir.join("out"),
        plot: Vec::new(),
        stop: strata_script::never_stop,
    };
    (dir, options)
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// `study.csv` as rows of `(column, value)`.
fn read_csv(path: &Path) -> Vec<Vec<(String, String)>> {
    let text = std::fs::read_to_string(path).unwrap();
    let split = |line: &str| -> Vec<String> {
        let (mut fields, mut cur, mut quoted, mut chars) = (Vec::new(), String::new(), false, line.chars().peekable());
        while let Some(c) = chars.next() {
            match (c, quoted) {
                ('"', true) if chars.peek() == Some(&'"') => {
                    cur.push('"');
                    chars.next();
                }
                ('"', _) => quoted = !quoted,
                (',', false) => fields.push(std::mem::take(&mut cur)),
                _ => cur.push(c),
            }
        }
        fields.push(cur);
        fields
    };
    let mut lines = text.lines();
    let header = split(lines.next().unwrap());
    lines.map(|l| header.iter().cloned().zip(split(l)).collect()).collect()
}

fn cell<'a>(row: &'a [(String, String)], column: &str) -> &'a str {
    &row.iter().find(|(c, _)| c == column).unwrap_or_else(|| panic!("no column {column}")).1
}

#[test]
fn grid_zip_cross_and_one_at_a_time_expand_as_documented() {
    let script = r#"
        let base = "scene.toml";
        let g = grid(#{ "time.dt": [0.25, 0.5], "solver.max_cuts": [3, 4, 5], "output.every": 0 });
        let z = zip(#{ "materials.concrete.parameters.shear_modulus": [1e4, 2e4], "materials.concrete.parameters.bulk_modulus": [3e4, 6e4] });
        let o = one_at_a_time(#{ "time.dt": 0.5, "solver.max_cuts": 4 }, #{ "time.dt": [0.25, 0.5, 1.0], "solver.max_cuts": [2] });
        let c = cross(zip(#{ "time.dt": [0.25, 0.5] }), grid(#{ "solver.max_cuts": [1, 2] }));
        let runs = [];
        for (s, i) in g { runs.push(#{ label: `g${i}`, set: s }); }
        for (s, i) in z { runs.push(#{ label: `z${i}`, set: s }); }
        for (s, i) in o { runs.push(#{ label: `o${i}`, set: s }); }
        for (s, i) in c { runs.push(#{ label: `c${i}`, set: s }); }
        runs.push(#{ "time.dt": 0.1 }); // a bare override map gets a generated label
        let l = linspace(0.0, 1.0, 5);
        if l.len() != 5 || l[4] != 1.0 || l[1] != 0.25 { throw "linspace"; }
    "#;
    let (_dir, options) = setup("expand", script);
    let plan = plan_study(&options.script, builtin_registry).unwrap();
    let find = |label: &str| plan.runs.iter().find(|r| r.label == label).unwrap_or_else(|| panic!("{label}"));
    let labels = |prefix: &str| plan.runs.iter().filter(|r| r.label.starts_with(prefix)).count();
    // grid: 2 × 3 (the scalar is fixed), keys in sorted order, the last key fastest.
    assert_eq!(labels("g"), 6);
    assert_eq!(find("g0").overrides, ["output.every=0", "solver.max_cuts=3", "time.dt=0.25"]);
    assert_eq!(find("g1").overrides, ["output.every=0", "solver.max_cuts=3", "time.dt=0.5"]);
    assert_eq!(find("g5").overrides, ["output.every=0", "solver.max_cuts=5", "time.dt=0.5"]);
    // zip: element-wise.
    assert_eq!(labels("z"), 2);
    assert_eq!(find("z1").set["materials.concrete.parameters.bulk_modulus"], 6e4);
    assert_eq!(find("z1").set["materials.concrete.parameters.shear_modulus"], 2e4);
    // one at a time: the reference, then each value that differs from it.
    assert_eq!(labels("o"), 4);
    assert_eq!(find("o0").overrides, ["solver.max_cuts=4", "time.dt=0.5"]);
    assert_eq!(find("o1").overrides, ["solver.max_cuts=2", "time.dt=0.5"]);
    assert_eq!(find("o2").overrides, ["solver.max_cuts=4", "time.dt=0.25"]);
    assert_eq!(find("o3").overrides, ["solver.max_cuts=4", "time.dt=1.0"]);
    // cross: every pair, the first list slowest.
    assert_eq!(labels("c"), 4);
    assert_eq!(find("c1").overrides, ["solver.max_cuts=2", "time.dt=0.25"]);
    assert_eq!(find("c2").overrides, ["solver.max_cuts=1", "time.dt=0.5"]);
    assert_eq!(plan.runs.last().unwrap().label, "run_016");
    assert!(!plan.has_metrics);
    // The hash is a stable function of the scene text and the overrides.
    assert_eq!(find("g0").hash.len(), 16);
    assert_ne!(find("g0").hash, find("g1").hash);
    assert_eq!(plan_study(&options.script, builtin_registry).unwrap(), plan);
}

#[test]
fn an_unknown_key_path_stops_the_study_before_any_run() {
    let script = r#"
        let base = "scene.toml";
        let runs = [#{ label: "good", set: #{ "time.dt": 0.5 } }, #{ label: "typo", set: #{ "mesh.sise": [1.0, 1.0, 1.0] } },
                    #{ label: "bad_value", set: #{ "materials.concrete.parameters.shear_modulus": -1.0 } }];
    "#;
    let (_dir, options) = setup("unknown_key", script);
    let e = run_study(&options, builtin_registry).unwrap_err();
    assert_eq!(e.status, 2);
    assert!(e.message.contains("run `typo`") && e.message.contains("sise"), "{}", e.message);
    assert!(e.message.contains("run `bad_value`") && e.message.contains("shear_modulus"), "{}", e.message);
    assert!(!e.message.contains("run `good`"), "{}", e.message);
    assert!(!options.out.exists(), "nothing may be written before the runs are valid");
}

#[test]
fn a_failed_run_is_recorded_and_the_others_complete() {
    // Without supports the stiffness matrix is singular: every attempt of the first step fails.
    let script = r#"
        let base = "scene.toml";
        let runs = [#{ label: "a", set: #{ "time.dt": 0.5 } }, #{ label: "unsupported", set: #{ boundary: [] } },
                    #{ label: "b", set: #{ "time.dt": 0.25 } }];
        fn metrics(s) { #{ top: s.probes.top } }
    "#;
    let (_dir, mut options) = setup("failing", script);
    options.jobs = 2;
    let report = run_study(&options, builtin_registry).unwrap();
    assert_eq!((report.executed, report.failed, report.exit_status()), (3, 1, 1));
    let status = |label: &str| report.runs.iter().find(|r| r.label == label).unwrap().status;
    assert_eq!(status("a"), RunStatus::Completed);
    assert_eq!(status("b"), RunStatus::Completed);
    assert_eq!(status("unsupported"), RunStatus::Failed);
    let rows = read_csv(&report.csv);
    let failed = rows.iter().find(|r| cell(r, "label") == "unsupported").unwrap();
    assert_eq!(cell(failed, "status"), "failed");
    assert!(cell(failed, "error").contains("the run stopped"), "{}", cell(failed, "error"));
    assert_eq!(cell(failed, "top"), "");
    let ok = rows.iter().find(|r| cell(r, "label") == "b").unwrap();
    assert_eq!(cell(ok, "status"), "completed");
    assert!(cell(ok, "top").parse::<f64>().unwrap() < 0.0);
    let record = read_json(&report.runs[1].dir.join("run.json"));
    assert_eq!(record["status"], "failed");
    assert_eq!(read_json(&report.runs[1].dir.join("summary.json"))["status"], "failed");
}

#[test]
fn resume_skips_completed_runs_and_redoes_failed_missing_or_changed_ones() {
    let script = r#"
        let base = "scene.toml";
        let runs = grid(#{ "time.dt": [0.25, 0.5, 1.0] }).map(|s| #{ label: `dt${s["time.dt"]}`, set: s });
        runs.push(#{ label: "unsupported", set: #{ boundary: [] } });
    "#;
    let (dir, options) = setup("resume", script);
    let first = run_study(&options, builtin_registry).unwrap();
    assert_eq!((first.executed, first.skipped, first.failed), (4, 0, 1));
    // Same study again: only the failed run is redone.
    let second = run_study(&options, builtin_registry).unwrap();
    assert_eq!((second.executed, second.skipped, second.failed), (1, 3, 1));
    assert!(second.runs.iter().filter(|r| r.label != "unsupported").all(|r| r.resumed));
    let row = read_csv(&second.csv);
    assert!(row.iter().all(|r| cell(r, "status") != "pending"));
    // A missing summary is redone.
    std::fs::remove_file(dir.join("out/runs/dt0.5/summary.json")).unwrap();
    let third = run_study(&options, builtin_registry).unwrap();
    assert_eq!((third.executed, third.skipped), (2, 2));
    // A changed scene text changes every hash: everything is redone.
    std::fs::write(dir.join("scene.toml"), format!("{SCENE}\n# edited\n")).unwrap();
    let fourth = run_study(&options, builtin_registry).unwrap();
    assert_eq!((fourth.executed, fourth.skipped), (4, 0));
}

#[test]
fn the_table_matches_the_runs_summaries_and_histories() {
    let script = r#"
        let base = "scene.toml";
        let runs = grid(#{ "materials.concrete.parameters.shear_modulus": [2e4, 4e4], "time.dt": [0.5, 1.0] });
        fn metrics(s) {
            #{ steps: s.counters.steps, time_reached: s.time_reached, top: s.probes.top, status: s.status,
               cells: s.sizes.cells, last_time: s.history.time[-1], g: s.scene.materials.concrete.parameters.shear_modulus,
               label: s.label }
        }
    "#;
    let (_dir, mut options) = setup("table", script);
    options.plot =
        vec![("top".into(), "materials.concrete.parameters.shear_modulus".into()), ("steps".into(), "time.dt".into())];
    let report = run_study(&options, builtin_registry).unwrap();
    assert_eq!(report.exit_status(), 0);
    let rows = read_csv(&report.csv);
    let json = read_json(&report.json);
    assert_eq!(rows.len(), 4);
    for (row, run) in rows.iter().zip(json["runs"].as_array().unwrap()) {
        let dir = PathBuf::from(run["dir"].as_str().unwrap());
        let summary = read_json(&dir.join("summary.json"));
        let history = std::fs::read_to_string(dir.join("history.csv")).unwrap();
        let last: Vec<&str> = history.lines().last().unwrap().split(',').collect();
        let number = |column: &str| cell(row, column).parse::<f64>().unwrap();
        assert_eq!(cell(row, "status"), "completed");
        assert_eq!(number("steps"), summary["counters"]["steps"].as_f64().unwrap());
        assert_eq!(number("time_reached"), summary["time_reached"].as_f64().unwrap());
        assert_eq!(number("cells"), summary["sizes"]["cells"].as_f64().unwrap());
        assert_eq!(number("top"), last[6].parse::<f64>().unwrap());
        assert_eq!(number("last_time"), last[1].parse::<f64>().unwrap());
        assert_eq!(cell(row, "materials.concrete.parameters.shear_modulus"), cell(row, "g"));
        assert_eq!(cell(row, "label"), run["label"]);
        assert_eq!(run["metrics"]["top"].as_f64().unwrap(), number("top"));
        assert!(number("wall_seconds") >= 0.0);
    }
    // dt = 1.0 takes one step, dt = 0.5 two.
    let steps: Vec<&str> = rows.iter().map(|r| cell(r, "steps")).collect();
    assert_eq!(steps, ["2", "1", "2", "1"]);
    // The plot: one line per time step, the settlement against the modulus.
    let svg = std::fs::read_to_string(&report.plot[0]).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("<text") && svg.contains("<polyline"));
    assert!(svg.contains("dt=0.5") && svg.contains("dt=1.0"));
    // The second plot of the same invocation, in its own file.
    assert_eq!(report.plot.len(), 2);
    assert!(report.plot[1].ends_with("steps_vs_time.dt.svg"), "{}", report.plot[1].display());
    assert!(std::fs::read_to_string(&report.plot[1]).unwrap().contains("<polyline"));
}

#[test]
fn script_errors_name_the_file_line_and_column() {
    let (dir, options) = setup("syntax", "let base = \"scene.toml\";\nlet runs = [\n  #{ a: 1 ;\n];\n");
    let e = run_study(&options, builtin_registry).unwrap_err();
    assert_eq!(e.status, 2);
    let file = dir.join("study.rhai").display().to_string();
    assert!(e.message.starts_with(&format!("{file}:3:")), "{}", e.message);

    let (dir, options) = setup("runtime", "let base = \"scene.toml\";\n\nlet runs =   zip(#{ a: [1, 2], b: [1] });\n");
    let e = run_study(&options, builtin_registry).unwrap_err();
    let file = dir.join("study.rhai").display().to_string();
    assert!(e.message.starts_with(&format!("{file}:3:14: ")), "{}", e.message);
    assert!(e.message.contains("zip: `a` has 2 values but `b` has 1"), "{}", e.message);

    let (_dir, options) = setup("undefined", "let base = \"scene.toml\";\nlet runs = [#{ \"time.dt\": dt }];\n");
    let e = run_study(&options, builtin_registry).unwrap_err();
    assert!(e.message.contains("study.rhai:2:") && e.message.contains("dt"), "{}", e.message);

    // `eval` is disabled.
    let (_dir, options) = setup("eval", "let base = \"scene.toml\";\nlet runs = eval(\"[]\");\n");
    assert_eq!(run_study(&options, builtin_registry).unwrap_err().status, 2);

    // An error in `metrics` is recorded with its position in the run's row; the run completed.
    let script = "let base = \"scene.toml\";\nlet runs = [#{ label: \"x\", set: #{} }];\nfn metrics(s) {\n  #{ v: s.probes.missing + 1 }\n}\n";
    let (_dir, options) = setup("metrics_error", script);
    let report = run_study(&options, builtin_registry).unwrap();
    assert_eq!((report.failed, report.metric_errors, report.exit_status()), (0, 1, 1));
    let error = report.runs[0].error.as_deref().unwrap();
    assert!(error.starts_with("metrics(): ") && error.contains("study.rhai:4:"), "{error}");

    // A mistyped probe name is named, with the run's probes and the closest name (it said
    // "Function not found: + ((), i64)").
    let script = "let base = \"scene.toml\";\nlet runs = [#{ label: \"x\", set: #{} }];\nfn metrics(s) {\n  #{ v: s.probes.tpo * 1.0 }\n}\n";
    let (_dir, options) = setup("metrics_typo", script);
    let report = run_study(&options, builtin_registry).unwrap();
    let error = report.runs[0].error.as_deref().unwrap();
    assert!(
        error.contains("study.rhai:4:")
            && error.contains("Property not found: tpo")
            && error.contains("(the run's probes: top; did you mean `probes.top`?)"),
        "{error}"
    );
}

#[test]
fn a_script_that_never_ends_is_stopped_by_the_limits() {
    let started = std::time::Instant::now();
    let (_dir, options) = setup("forever", "let base = \"scene.toml\";\nlet x = 0;\nloop { x += 1; }\n");
    let e = run_study(&options, builtin_registry).unwrap_err();
    assert_eq!(e.status, 2);
    assert!(e.message.contains("study.rhai:3:") && e.message.contains("Too many operations"), "{}", e.message);
    // Runaway recursion hits the call-depth limit.
    let (_dir, options) = setup("recursion", "fn f(n) { f(n + 1) }\nlet base = \"scene.toml\";\nlet runs = f(0);\n");
    let e = run_study(&options, builtin_registry).unwrap_err();
    assert!(e.message.contains("study.rhai:"), "{}", e.message);
    // A string that grows without bound hits the string limit.
    let (_dir, options) = setup("string", "let s = \"x\";\nloop { s += s; }\n");
    let e = run_study(&options, builtin_registry).unwrap_err();
    assert!(e.message.contains("study.rhai:2:"), "{}", e.message);
    assert!(started.elapsed().as_secs() < 60);
}

#[test]
fn the_example_study_is_valid() {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/04_wall_study/study.rhai");
    let plan = plan_study(&script, builtin_registry).unwrap();
    assert_eq!(plan.runs.len(), 15);
    assert!(plan.has_metrics);
    let first = &plan.runs[0];
    assert_eq!(first.label, "H0.05_G30.04k");
    assert_eq!(first.set["mesh.divisions"], serde_json::json!([24, 3, 4]));
    assert_eq!(first.set["probes.0.point"], serde_json::json!([0.2, 0.025, 0.05]));
}

#[test]
fn a_panicking_run_is_caught_and_recorded() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let script = "let base = \"scene.toml\";\nlet runs = [#{ label: \"a\", set: #{} }, #{ label: \"b\", set: #{ \"time.dt\": 0.25 } }];\n";
    let (_dir, options) = setup("panic", script);
    // Call 1 validates, call 2 builds run `a`, call 3 (run `b`) panics.
    let calls = AtomicUsize::new(0);
    let registry = || {
        if calls.fetch_add(1, Ordering::SeqCst) == 2 {
            panic!("plugin exploded");
        }
        builtin_registry()
    };
    let report = run_study(&options, registry).unwrap();
    assert_eq!(report.runs[0].status, RunStatus::Completed);
    assert_eq!(report.runs[1].status, RunStatus::Failed);
    assert_eq!(report.runs[1].error.as_deref(), Some("panic: plugin exploded"));
}
