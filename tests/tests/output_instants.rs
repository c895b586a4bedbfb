//! User-named output instants (`output.at`): the time loop lands a step on each, and the run
//! writer writes a VTU frame there, whatever `output.every` says; a step shortened to land on an
//! instant does not shorten the steps after it.
//!
//! What fails: a frame missing at an instant or at a time other than it (the pvd's time steps
//! are compared with the instants to 1e-12 s, the round-off of summing four steps), a history
//! row at a time the nominal steps would not reach (the steps after the landing must return to
//! `time.dt` at once).

use std::path::Path;
use strata::engine::{Simulation, run};
use strata::output::RunWriter;
use strata::scene::{build, parse_scene};

/// An elastic square on a fixed base under gravity, quasi-static: every step converges, so only
/// the time control decides the step sizes.
const SQUARE: &str = r#"
[mesh]
generator = "rectangle"
size = [0.1, 0.1]
divisions = [2, 2]
[materials.paste]
law = "log_strain_elastic"
blocks = ["domain"]
parameters = { bulk_modulus = 65.08e3, shear_modulus = 30.04e3, density = 2070.0 }
[effects]
gravity = true
[[boundary]]
set = "bottom"
type = "fixed"
[time]
end = 1.0
dt = 0.25
[output]
every = 0
at = [0.1, 0.6]
"#;

/// The `timestep` attributes of `result.pvd`, in order.
fn pvd_times(dir: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(dir.join("result.pvd")).expect("result.pvd");
    text.split("timestep=\"").skip(1).map(|s| s[..s.find('"').unwrap()].parse().expect("a time")).collect()
}

/// The `time` column of `history.csv`.
fn history_times(dir: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(dir.join("history.csv")).expect("history.csv");
    let mut lines = text.lines();
    let column = lines.next().unwrap().split(',').position(|c| c == "time").expect("a time column");
    lines.map(|l| l.split(',').nth(column).unwrap().parse().unwrap()).collect()
}

#[test]
fn steps_land_on_the_named_instants_and_frames_are_written_there() {
    let scene = parse_scene(SQUARE, "inline.toml", &[]).expect("valid scene");
    let b = build(&scene, "inline.toml", Path::new("."), &strata_builtin::builtin_registry()).expect("valid scene");
    assert_eq!(b.output_at, [0.1, 0.6]);
    let dir = std::env::temp_dir().join(format!("strata-output-instants-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut writer =
        RunWriter::new(&dir, b.output_every, b.probes, b.effects, b.plugin_names).with_instants(&b.output_at);
    let mut sim = Simulation::new(b.model, b.plugins, b.settings).expect("simulation");
    run(&mut sim, b.control, &mut writer).expect("the square stands");
    let close = |a: &[f64], b: &[f64]| a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
    let frames = pvd_times(&dir);
    assert!(close(&frames, &[0.0, 0.1, 0.6, 1.0]), "frames at {frames:?}: the initial state, both instants, the end");
    let steps = history_times(&dir);
    assert!(close(&steps, &[0.1, 0.35, 0.6, 0.85, 1.0]), "steps ending at {steps:?}");
    std::fs::remove_dir_all(&dir).ok();
}
