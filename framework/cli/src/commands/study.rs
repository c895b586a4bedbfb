//! `strata study SCRIPT.rhai`: a parameter study scripted in rhai (docs/studies.md), run here,
//! written as a Slurm job array (`--slurm`), or gathered from finished runs (`--gather`); and
//! `strata study-job JOB.json`, one run of such an array.

use crate::Failure;
use std::path::{Path, PathBuf};
use strata::plugin::Registry;
use strata_script::{
    JobEnd, SlurmOptions, StudyError, StudyOptions, StudyReport, default_out, gather_study, parse_plot, run_study,
    run_study_job, write_slurm_study,
};

/// The Slurm options of `strata study`.
#[derive(Debug, Clone, clap::Args)]
pub struct SlurmArgs {
    /// Write a Slurm job array of the runs not completed (<out>/slurm/array.sh) instead of running them.
    #[arg(long, conflicts_with = "gather")]
    pub slurm: bool,
    /// Build study.csv/study.json (and --plot) from the finished runs in <out>/runs; run nothing.
    #[arg(long)]
    pub gather: bool,
    /// With --slurm: submit the array with `sbatch`.
    #[arg(long, requires = "slurm")]
    pub submit: bool,
    /// With --slurm: `#SBATCH --partition`.
    #[arg(long, requires = "slurm")]
    pub partition: Option<String>,
    /// With --slurm: `#SBATCH --time` per run (e.g. 00:30:00).
    #[arg(long, requires = "slurm")]
    pub time: Option<String>,
    /// With --slurm: `#SBATCH --cpus-per-task` (default 1), also the threads of each run.
    #[arg(long, requires = "slurm")]
    pub cpus_per_task: Option<usize>,
    /// With --slurm: `#SBATCH --mem` (e.g. 2G).
    #[arg(long, requires = "slurm")]
    pub mem: Option<String>,
    /// With --slurm: `#SBATCH --account`.
    #[arg(long, requires = "slurm")]
    pub account: Option<String>,
    /// With --slurm: one more `#SBATCH` option, verbatim (repeatable), e.g. --sbatch=--qos=short.
    #[arg(long = "sbatch", value_name = "OPTION", requires = "slurm", allow_hyphen_values = true)]
    pub sbatch: Vec<String>,
}

/// A study error with the script's name in front of invalid-input messages.
fn failure(file: &str, e: StudyError) -> Failure {
    // Every invalid-input message names the script: those about its runs name the base scene.
    let message = if e.status == crate::exit::INVALID_INPUT && !e.message.starts_with(file) {
        format!("{file}: {}", e.message)
    } else {
        e.message
    };
    Failure { status: e.status, message }
}

/// Runs the study (or writes its job array, or gathers it) and prints where its table is; exit
/// status 1 if any run failed (or, gathering, is not finished).
pub fn study(
    script: PathBuf,
    jobs: usize,
    out: Option<PathBuf>,
    plot: Vec<String>,
    slurm: &SlurmArgs,
    registry: impl Fn() -> Registry + Sync,
) -> Result<(), Failure> {
    let plot = plot
        .iter()
        .map(|p| parse_plot(p))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|message| Failure { status: crate::exit::INVALID_INPUT, message })?;
    let out = out.unwrap_or_else(|| default_out(&script));
    let file = script.display().to_string();
    let options = StudyOptions { script, jobs, out, plot, stop: crate::interrupt::requested };
    if slurm.slurm {
        return write_slurm(&options, slurm, registry).map_err(|e| failure(&file, e));
    }
    if !slurm.gather {
        crate::interrupt::install("the summary.json of the runs and the study's tables");
    }
    let report = if slurm.gather { gather_study(&options, registry) } else { run_study(&options, registry) }
        .map_err(|e| failure(&file, e))?;
    if slurm.gather {
        eprintln!(
            "study: gathered {} runs: {} completed, {} failed, {} not finished; table {}",
            report.runs.len(),
            report.skipped,
            report.failed,
            report.pending(),
            report.csv.display()
        );
    } else {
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
    }
    for p in &report.plot {
        eprintln!("plot: {}", p.display());
    }
    if report.interrupted {
        return Err(interrupted(&report, &options.script));
    }
    match report.exit_status() {
        0 => Ok(()),
        status => Err(Failure {
            status,
            message: format!(
                "{} run(s) failed or had no metrics, {} not finished; see {}",
                report.failed + report.metric_errors,
                report.pending(),
                report.csv.display()
            ),
        }),
    }
}

/// The message of an interrupted study: what finished, and how to go on.
fn interrupted(report: &StudyReport, script: &Path) -> Failure {
    Failure {
        status: crate::exit::INTERRUPTED,
        message: format!(
            "interrupted: {} of {} runs completed, {} failed, {} interrupted or not started (tables {}); \
             `strata study {}` again runs those (the completed ones are kept)",
            report.runs.iter().filter(|r| r.status == strata_script::RunStatus::Completed).count(),
            report.runs.len(),
            report.failed,
            report.pending(),
            report.csv.display(),
            script.display()
        ),
    }
}

fn write_slurm(
    options: &StudyOptions,
    args: &SlurmArgs,
    registry: impl Fn() -> Registry + Sync,
) -> Result<(), StudyError> {
    let strata = std::env::current_exe()
        .map_err(|e| StudyError { status: crate::exit::RUN_STOPPED, message: format!("this program's path: {e}") })?;
    let slurm = SlurmOptions {
        partition: args.partition.clone(),
        time: args.time.clone(),
        cpus_per_task: args.cpus_per_task,
        mem: args.mem.clone(),
        account: args.account.clone(),
        extra: args.sbatch.clone(),
        submit: args.submit,
        strata,
    };
    let report = write_slurm_study(options, &slurm, registry)?;
    match (&report.array, &report.job_id) {
        (None, _) => eprintln!(
            "study: all {} runs completed before; nothing to submit (gather: strata study {} --gather)",
            report.skipped,
            options.script.display()
        ),
        (Some(array), Some(id)) => eprintln!(
            "study: submitted job array {id} of {} runs ({} completed before): {}; when it has finished: strata study {} --gather",
            report.tasks,
            report.skipped,
            array.display(),
            options.script.display()
        ),
        (Some(array), None) => eprintln!(
            "study: wrote a job array of {} runs ({} completed before); submit it with: sbatch {}; when it has finished: strata study {} --gather",
            report.tasks,
            report.skipped,
            array.display(),
            options.script.display()
        ),
    }
    Ok(())
}

/// Runs one run of a Slurm study; exit status 1 if it failed, 130 if SIGTERM (the time limit)
/// or SIGINT stopped it (its `run.json` then says `interrupted`, and the study's next
/// `--slurm` writes it again).
pub fn study_job(job: &Path, registry: impl Fn() -> Registry + Sync) -> Result<(), Failure> {
    crate::interrupt::install("the run's summary.json");
    match run_study_job(job, registry, crate::interrupt::requested) {
        Ok(JobEnd::Completed) => Ok(()),
        Ok(JobEnd::Failed(error)) => Err(Failure {
            status: crate::exit::RUN_STOPPED,
            message: format!("{}: the run failed: {error}", job.display()),
        }),
        Ok(JobEnd::Interrupted(when)) => Err(Failure {
            status: crate::exit::INTERRUPTED,
            message: format!("{}: the run was {when}; a new `strata study --slurm` runs it again", job.display()),
        }),
        Err(e) => Err(Failure { status: e.status, message: e.message }),
    }
}
