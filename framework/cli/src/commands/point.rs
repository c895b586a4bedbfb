//! `strata point MATERIAL.toml --path ...`: drive one material point and write its response.

use crate::Failure;
use clap::Args;
use std::path::PathBuf;
use strata::plugin::Registry;
use strata::point::{PointPath, drive, load_material_with_libraries, write_csv};

/// Options of `strata point`.
#[derive(Args)]
pub struct PointArgs {
    /// Material file (TOML: `law`, `[parameters]`, optional `[aging]`, `viscoplasticity`).
    pub material: PathBuf,
    /// Deformation path: uniaxial, simple_shear, pure_shear, hold, cyclic or csv:FILE.
    #[arg(long, value_name = "PATH")]
    pub path: String,
    /// Final (uniaxial, pure_shear) or held (hold) stretch, > 0.
    #[arg(long, allow_negative_numbers = true)]
    pub stretch: Option<f64>,
    /// Shear rate of simple_shear, 1/s.
    #[arg(long, allow_negative_numbers = true)]
    pub rate: Option<f64>,
    /// Shear amplitude of cyclic.
    #[arg(long, allow_negative_numbers = true)]
    pub amplitude: Option<f64>,
    /// Period of cyclic, s.
    #[arg(long, allow_negative_numbers = true)]
    pub period: Option<f64>,
    /// Duration T in s (not with csv:, which has its own times).
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Number of equal steps (not with csv:).
    #[arg(long)]
    pub steps: Option<usize>,
    /// Output CSV file.
    #[arg(long, value_name = "FILE.csv")]
    pub out: PathBuf,
}

const PATHS: &str = "uniaxial, simple_shear, pure_shear, hold, cyclic, csv:FILE";

fn invalid(message: String) -> Failure {
    Failure { status: crate::exit::INVALID_INPUT, message }
}

/// Builds the path from the options, rejecting missing and extra ones.
fn build_path(a: &PointArgs) -> Result<(PointPath, f64, usize), Failure> {
    let given = [("stretch", a.stretch), ("rate", a.rate), ("amplitude", a.amplitude), ("period", a.period)];
    let (needs, path): (&[&str], Option<PointPath>) = match a.path.as_str() {
        "uniaxial" => (&["stretch"], a.stretch.map(|stretch| PointPath::Uniaxial { stretch })),
        "pure_shear" => (&["stretch"], a.stretch.map(|stretch| PointPath::PureShear { stretch })),
        "hold" => (&["stretch"], a.stretch.map(|stretch| PointPath::Hold { stretch })),
        "simple_shear" => (&["rate"], a.rate.map(|rate| PointPath::SimpleShear { rate })),
        "cyclic" => (
            &["amplitude", "period"],
            a.amplitude.zip(a.period).map(|(amplitude, period)| PointPath::Cyclic { amplitude, period }),
        ),
        p if p.starts_with("csv:") => (&[], None),
        other => return Err(invalid(format!("`--path {other}` is not a path; allowed: {PATHS}"))),
    };
    let takes = if needs.is_empty() {
        "none".to_string()
    } else {
        needs.iter().map(|n| format!("--{n}")).collect::<Vec<_>>().join(", ")
    };
    let name = a.path.split(':').next().unwrap_or_default();
    for (option, value) in given {
        let needed = needs.contains(&option);
        if needed && value.is_none() {
            return Err(invalid(format!("`--path {name}` needs `--{option}` (it takes: {takes})")));
        }
        if !needed && value.is_some() {
            return Err(invalid(format!("`--{option}` is not used by `--path {name}` (it takes: {takes})")));
        }
    }
    if let Some(file) = a.path.strip_prefix("csv:") {
        for (option, given) in [("duration", a.duration.is_some()), ("steps", a.steps.is_some())] {
            if given {
                return Err(invalid(format!(
                    "`--{option}` is not allowed with `--path csv:FILE`: the table's own times are used"
                )));
            }
        }
        if file.is_empty() {
            return Err(invalid("`--path csv:FILE` needs a file name after `csv:`".into()));
        }
        let table = PointPath::read_table(std::path::Path::new(file)).map_err(invalid)?;
        return Ok((table, 0.0, 0));
    }
    let path = path.expect("every needed option is present");
    path.check().map_err(|e| invalid(format!("`--path {name}`: --{e}")))?;
    let duration = a.duration.ok_or_else(|| invalid(format!("`--path {name}` needs `--duration` (s, > 0)")))?;
    if !(duration > 0.0 && duration.is_finite()) {
        return Err(invalid(format!("`--duration` = {duration} must be a finite number > 0 (s)")));
    }
    let steps = a.steps.ok_or_else(|| invalid(format!("`--path {name}` needs `--steps` (>= 1)")))?;
    if steps == 0 {
        return Err(invalid("`--steps` = 0 must be >= 1".into()));
    }
    Ok((path, duration, steps))
}

/// Runs the point driver: invalid options or material file → status 2, material failure or
/// output error → status 1.
pub fn point(a: &PointArgs, mut registry: Registry) -> Result<(), Failure> {
    let (path, duration, steps) = build_path(a)?;
    let (spec, model) = load_material_with_libraries(&a.material, &mut registry).map_err(|e| invalid(e.to_string()))?;
    let records = drive(&*model, &path, duration, steps).map_err(|e| Failure {
        status: crate::exit::RUN_STOPPED,
        message: format!("{} on `--path {}`: {e}", spec.law, path.name()),
    })?;
    let fields = model.new_block(0).state_fields();
    write_csv(&records, fields, &a.out).map_err(|e| Failure {
        status: crate::exit::RUN_STOPPED,
        message: format!("writing {}: {e}", a.out.display()),
    })?;
    let last = records.last().expect("a drive records at least two times");
    println!(
        "{} on {}: {} step{} to t = {:e} s, final von Mises stress {:e} Pa; wrote {}",
        spec.law,
        path.name(),
        records.len() - 1,
        if records.len() == 2 { "" } else { "s" },
        last.time,
        last.von_mises,
        a.out.display()
    );
    Ok(())
}
