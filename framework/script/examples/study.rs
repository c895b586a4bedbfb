//! Runs a study without the CLI: `cargo run --release -p strata-script --example study --
//! SCRIPT.rhai [--jobs N] [--out DIR] [--plot METRIC:PARAM]`.

use std::process::ExitCode;
use strata_script::{StudyOptions, parse_plot, run_study};

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let Some(script) = args.next() else {
        eprintln!("usage: study SCRIPT.rhai [--jobs N] [--out DIR] [--plot METRIC:PARAM]");
        return ExitCode::from(2);
    };
    let mut options = StudyOptions::new(script);
    while let Some(flag) = args.next() {
        let value = args.next().unwrap_or_default();
        match flag.as_str() {
            "--jobs" => options.jobs = value.parse().unwrap_or(0),
            "--out" => options.out = value.into(),
            "--plot" => match parse_plot(&value) {
                Ok(p) => options.plot = Some(p),
                Err(e) => {
                    eprintln!("{e}");
                    return ExitCode::from(2);
                }
            },
            other => {
                eprintln!("unknown option `{other}`");
                return ExitCode::from(2);
            }
        }
    }
    match run_study(&options, strata_builtin::builtin_registry) {
        Ok(report) => {
            println!(
                "{} runs: {} executed, {} skipped, {} failed; {} job(s) × {} thread(s); {:.2} s; table {}",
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
                println!("plot {}", p.display());
            }
            ExitCode::from(report.exit_status())
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.status)
        }
    }
}
