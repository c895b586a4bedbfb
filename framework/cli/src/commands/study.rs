//! `strata study SCRIPT.rhai`: a parameter study scripted in rhai (docs/studies.md).

use crate::Failure;
use std::path::PathBuf;
use strata::plugin::Registry;
use strata_script::{StudyOptions, default_out, parse_plot, run_study};

/// Runs the study and prints where its table is; exit status 1 if any run failed.
pub fn study(
    script: PathBuf,
    jobs: usize,
    out: Option<PathBuf>,
    plot: Option<String>,
    registry: impl Fn() -> Registry + Sync,
) -> Result<(), Failure> {
    let plot = plot
        .map(|p| parse_plot(&p))
        .transpose()
        .map_err(|message| Failure { status: crate::exit::INVALID_INPUT, message })?;
    let out = out.unwrap_or_else(|| default_out(&script));
    let file = script.display().to_string();
    let options = StudyOptions { script, jobs, out, plot };
    let report = run_study(&options, registry).map_err(|e| {
        // Every invalid-input message names the script: those about its runs name the base scene.
        let message = if e.status == crate::exit::INVALID_INPUT && !e.message.starts_with(&file) {
            format!("{file}: {}", e.message)
        } else {
            e.message
        };
        Failure { status: e.status, message }
    })?;
    eprintln!(
        "study: {} runs ({} executed, {} skipped as completed before, {} failed) with {} jobs × {} threads in {:.1} s; table {}",
        report.runs.len(),
        report.executed,
        report.skipped,
        report.failed,
        report.jobs,
        report.threads_per_job,
        report.wall_seconds,
        report.csv.display()
    );
    if let Some(p) = &report.plot {
        eprintln!("plot: {}", p.display());
    }
    match report.exit_status() {
        0 => Ok(()),
        status => Err(Failure {
            status,
            message: format!(
                "{} run(s) failed or had no metrics; see {}",
                report.failed + report.metric_errors,
                report.csv.display()
            ),
        }),
    }
}
