//! Process scripts (strata_script::load_process_script): scripted paths and rates against the
//! same objects built in Rust and against closed forms; errors with file:line:column; the
//! example scripts load.

use std::f64::consts::PI;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};
use strata::process::{NozzlePath, ProcessPath, ProcessProgram, RateSchedule, Vector3, layers, rounded_rectangle};
use strata_script::{load_process_script, load_process_source};

/// Values a script computes with the same flops as the Rust side are equal; where the two differ
/// by a few roundings (numbers of order 1) 1e-12 relative is a margin of ~10⁴ over them.
const ROUNDING: f64 = 1e-12;

fn load(source: &str) -> Result<ProcessProgram, String> {
    load_process_source(source, "test.rhai")
}

fn segments(p: &ProcessProgram) -> &NozzlePath {
    p.path.as_ref().and_then(ProcessPath::segments).expect("a segment path")
}

fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

#[test]
fn scripted_rounded_rectangle_layers_equal_the_rust_path() {
    let program = load(
        "let speed = 0.05;\n\
         let wall = rounded_rectangle([0.1, 0.2, 0.01], 0.6, 0.4, 0.05, speed);\n\
         let path = layers(wall, 4, 0.01, 20);\n",
    )
    .unwrap();
    let rust = layers(&rounded_rectangle(v(0.1, 0.2, 0.01), 0.6, 0.4, 0.05, 0.05).unwrap(), 4, 0.01, 20.0).unwrap();
    let scripted = segments(&program);
    assert_eq!(*scripted, rust);
    assert_eq!(scripted.layers().len(), 4);
    assert_eq!(scripted.stations(0.02).unwrap(), rust.stations(0.02).unwrap());
    assert!(program.rate.is_none());
}

#[test]
fn combinators_build_the_expected_path() {
    let program = load(
        "let a = line([0, 0, 0], [1, 0, 0], 0.5);\n\
         a += arc([1, 0.5, 0], 0.5, -PI() / 2.0, PI(), 0.5);\n\
         let path = stack(a.dwell(3), a.translate([0, 0, 0.01]), 2).start_at(10);\n",
    )
    .unwrap();
    let path = segments(&program);
    assert_eq!(path.layers().len(), 2);
    let one = 1.0 + 0.5 * PI;
    assert!((path.length() - 2.0 * one).abs() <= ROUNDING * 4.0);
    assert!((path.duration() - (4.0 * one + 5.0)).abs() <= ROUNDING * 20.0, "{}", path.duration());
    assert_eq!(path.start_time(), 10.0);
    assert_eq!(path.dwell_intervals().len(), 2);
    assert!((path.position(10.0 + 2.0 * one + 5.0) - v(0.0, 0.0, 0.01)).norm() <= ROUNDING);
}

#[test]
fn function_paths_return_what_they_compute() {
    let program = load("fn path(t) { [0.1 * t, 2.0 * t * t, 3] }").unwrap();
    let path = program.path.as_ref().unwrap();
    assert!(path.segments().is_none());
    for t in [0.0, 0.5, 1.5, 7.0] {
        assert_eq!(path.motion().position(t).unwrap(), v(0.1 * t, 2.0 * t * t, 3.0));
        // Central difference of a quadratic: exact up to rounding ε |x| / h ≈ 2e-16·2t²/6e-6.
        let u = path.motion().velocity(t).unwrap();
        assert!((u - v(0.1, 4.0 * t, 0.0)).norm() <= 1e-8 * (1.0 + t * t), "t = {t}: {u:?}");
    }
    // A closure sees the script's variables.
    let program = load("let speed = 0.2; let y0 = -1; let path = |t| [speed * t, y0, 0.0];").unwrap();
    assert_eq!(program.path.unwrap().motion().position(4.0).unwrap(), v(0.8, -1.0, 0.0));
}

#[test]
fn rate_scripts_ramp_and_pause() {
    let q = 3e-5;
    let expected = |t: f64| RateSchedule::new(1.0, 50.0, 2.0, q).unwrap().with_pause(10.0, 12.0).unwrap().at(t);
    let program = load("let rate = ramp(1, 50, 2, 3e-5).pause(10, 12);").unwrap();
    let rate = program.rate.unwrap();
    assert!(program.path.is_none());
    for t in [0.0, 1.5, 2.0, 3.5, 9.9, 10.0, 11.0, 12.5, 14.0, 49.0, 50.0] {
        assert_eq!(rate.rate(t).unwrap(), expected(t), "t = {t}");
    }
    // Closed form at two points: half-way up the first ramp and a quarter up the second.
    assert!((rate.rate(2.0).unwrap() - 0.5 * q).abs() <= ROUNDING * q);
    assert!((rate.rate(12.5).unwrap() - 0.25 * q).abs() <= ROUNDING * q);

    let function = load("fn rate(t) { if t < 2.0 { 1e-5 * t / 2.0 } else { 1e-5 } }").unwrap().rate.unwrap();
    assert_eq!(function.rate(1.0).unwrap(), 0.5e-5);
    assert_eq!(function.rate(3.0).unwrap(), 1e-5);
    let constant = load("let rate = 2;").unwrap().rate.unwrap();
    assert_eq!(constant.rate(-100.0).unwrap(), 2.0);
    let closure = load("let q = flow_rate(1.0, 0.05, 0.01, 0.02); let rate = |t| q * t;").unwrap().rate.unwrap();
    assert!((closure.rate(2.0).unwrap() - 2e-5).abs() <= ROUNDING * 2e-5);
}

fn error(source: &str) -> String {
    load(source).unwrap_err()
}

#[test]
fn errors_carry_file_line_and_column() {
    // Parse error.
    let e = error("let path = line([0, 0, 0], [1, 0, 0], 0.1)\nlet x = ;");
    assert!(e.starts_with("test.rhai:2:"), "{e}");
    // A helper's check, at the call.
    let e = error("let a = 1;\nlet path =   line([0, 0, 0], [1, 0, 0], 0);");
    assert!(e.starts_with("test.rhai:2:14:") && e.contains("line: segment 0 (line): speed = 0"), "{e}");
    let e = error("let path = line([0, 0], [1, 0, 0], 1);");
    assert!(e.starts_with("test.rhai:1:12:") && e.contains("from must be an array [x, y, z] of 3 numbers"), "{e}");
    let e = error("let a = line([0, 0, 0], [1, 0, 0], 1);\nlet path = a + line([2, 0, 0], [3, 0, 0], 1);");
    assert!(e.starts_with("test.rhai:2:") && e.contains("must join"), "{e}");
    // Values returned by a function of time: at its definition, with t.
    let e = error("\n\nfn path(t) { \"here\" }");
    assert!(e.starts_with("test.rhai:3:1: path(t) at t = 0 s returned a string"), "{e}");
    let e = error("let path = |t| [t, 0];");
    assert!(e.starts_with("test.rhai:1:1: path(t) at t = 0 s returned an array of 2 elements"), "{e}");
    let e = error("fn path(t) { [1.0 / t, 0, 0] }");
    assert!(e.contains("test.rhai:1:1: path(t) at t = 0 s returned inf as element 0"), "{e}");
    let e = error(" fn rate(t) { -1 }");
    assert!(e.starts_with("test.rhai:1:2: rate(t) at t = 0 s returned -1"), "{e}");
    // A run-time error inside the function, at its position, with the time.
    let program = load("fn path(t) {\n  if t > 1.0 { throw \"too late\"; }\n  [t, 0, 0]\n}").unwrap();
    let e = program.path.unwrap().motion().position(2.0).unwrap_err();
    assert!(e.starts_with("test.rhai:2:16:") && e.contains("too late") && e.contains("at t = 2 s"), "{e}");
    // A function does not see the script's variables (module docs); the load-time call says so.
    let e = error("let z = 0;\nfn path(t) { [t, 0, z] }");
    assert!(e.starts_with("test.rhai:2:21: Variable not found: z"), "{e}");
    // Wrong kinds and missing definitions.
    assert!(error("let path = 3;").starts_with("test.rhai:1:1: `path` is a i64, expected a Path"));
    assert!(error("fn path() { [0, 0, 0] }").contains("must take exactly one parameter"));
    assert!(error("fn rate(t) { 1 }\nlet rate = 2;").contains("both a function `rate` and a variable `rate`"));
    assert!(error("let x = 1;").contains("defines neither a path nor a rate"));
    assert!(error("let rate = -2;").starts_with("test.rhai:1:1: rate schedule: rate = -2"));
    // The sandbox: no eval.
    assert!(error("eval(\"1\"); let rate = 1;").starts_with("test.rhai:1:1:"));
}

#[test]
fn infinite_loops_stop_with_an_error() {
    let started = Instant::now();
    let e = error("let rate = 1;\nloop { }");
    assert!(e.starts_with("test.rhai:2:") && e.contains("Too many operations"), "{e}");
    // Inside a function called by the engine rhai knows no position of the limit: the message
    // points to the function's definition.
    let program = load("let z = 0;\nfn path(t) {\n  while t > 1.0 { }\n  [t, 0, 0]\n}").unwrap();
    let e = program.path.unwrap().motion().position(2.0).unwrap_err();
    assert!(e.starts_with("test.rhai:2:1: Too many operations") && e.contains("at t = 2 s"), "{e}");
    let program = load("let path = |t| {\n  while t > 1.0 { }\n  [t, 0, 0]\n};").unwrap();
    let e = program.path.unwrap().motion().position(2.0).unwrap_err();
    assert!(e.starts_with("test.rhai:1:1: Too many operations") && e.contains("at t = 2 s"), "{e}");
    // The operation limit (2e7) is reached in well under the 20 s wall-clock limit.
    assert!(started.elapsed() < Duration::from_secs(15), "took {:?}", started.elapsed());
}

#[test]
fn scripted_functions_can_be_called_from_several_threads() {
    let program = load("let k = 3.0; let path = |t| [k * t, sin(t), 0.0]; fn rate(t) { t * t }").unwrap();
    let path = program.path.unwrap();
    let rate = program.rate.unwrap();
    std::thread::scope(|s| {
        for i in 0..4 {
            let (path, rate) = (path.clone(), Arc::clone(&rate));
            s.spawn(move || {
                for k in 0..50 {
                    let t = (i * 50 + k) as f64 * 0.01;
                    assert_eq!(path.motion().position(t).unwrap(), v(3.0 * t, t.sin(), 0.0));
                    assert_eq!(rate.rate(t).unwrap(), t * t);
                }
            });
        }
    });
}

fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/scripts").join(name)
}

#[test]
fn example_scripts_load() {
    let line = load_process_script(&example("straight_line.rhai")).unwrap();
    let path = segments(&line);
    assert!((path.length() - 0.5).abs() <= ROUNDING && (path.duration() - 10.0).abs() <= ROUNDING * 10.0);
    // Q = k_Q v h d = 1 · 0.05 · 0.01 · 0.02 after the 1 s ramp.
    assert!((line.rate.as_ref().unwrap().rate(5.0).unwrap() - 1e-5).abs() <= ROUNDING * 1e-5);

    let boxed = load_process_script(&example("box_path.rhai")).unwrap();
    let path = segments(&boxed);
    assert_eq!(path.layers().len(), 5);
    let rate = boxed.rate.as_ref().unwrap();
    for (from, to) in path.dwell_intervals() {
        assert_eq!(rate.rate(0.5 * (from + to)).unwrap(), 0.0, "the inlet is closed between layers");
    }
    assert!(rate.rate(path.layers()[1].start_time + 5.0).unwrap() > 0.0);

    let ramp = load_process_script(&example("inlet_ramp.rhai")).unwrap();
    let x = ramp.path.as_ref().unwrap().motion().position(5.0).unwrap();
    assert!((x - v(0.2, 0.01 * (2.0 * PI).sin(), 0.01)).norm() <= ROUNDING);
    let rate = ramp.rate.as_ref().unwrap();
    assert_eq!(rate.rate(11.0).unwrap(), 0.0);
    assert!((rate.rate(1.5).unwrap() - 4e-6).abs() <= ROUNDING * 4e-6);

    let e = load_process_script(&example("missing.rhai")).unwrap_err();
    assert!(e.contains("missing.rhai: cannot read"), "{e}");
}
