//! # strata-cli
//!
//! The `strata` command line (run, check, plugins, point, study, accuracy) as a library, so that a user crate with
//! compiled-in plugins gets the same commands with its own registry:
//!
//! ```no_run
//! use std::process::ExitCode;
//!
//! fn main() -> ExitCode {
//!     strata_cli::main_with(|| {
//!         let registry = strata_cli::default_registry(); // built-ins + the plugin-library loader
//!         // registry.add_plugin(&MyPlugins);
//!         registry
//!     })
//! }
//! ```
//!
//! Exit status ([`exit`]): 0 success (a physical failure of a printed structure is a result), 1 a
//! numerical failure or a run that stopped (set-up, process, linear-solver error, kinetic energy
//! the loads did not supply, no convergence without evidence of a limit point, output failure), 2
//! invalid input, 130 interrupted (Ctrl-C or SIGTERM: checkpoint and `summary.json` written,
//! resumable).

mod commands;
pub mod exit;
mod interrupt;
mod progress;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use strata::plugin::Registry;

#[derive(Parser)]
#[command(
    name = "strata",
    version,
    about = "Simulate 3D concrete printing: finite-strain finite elements in 2D and 3D, PFEM remeshing and \
             extrusion in 2D, layer activation in 2D and 3D"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene: writes result.pvd + steps/*.vtu, history.csv and summary.json.
    Run {
        /// Scene file (TOML).
        scene: PathBuf,
        /// Output directory (default: out/<scene stem>/, or out/<parent dir>/ for scene.toml).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Continue the run in this output directory from its newest checkpoint (same scene and
        /// --set overrides as the run that wrote it; see docs/robustness.md).
        #[arg(long, value_name = "DIR", conflicts_with = "out")]
        resume: Option<PathBuf>,
        /// Override a scene value by its dotted key path, e.g. --set time.dt=0.5 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// Build and run a mesh even when its estimated memory exceeds this machine's.
        #[arg(long)]
        no_size_limit: bool,
    },
    /// Validate a scene without running it and print the plan.
    Check {
        /// Scene file (TOML).
        scene: PathBuf,
        /// Override a scene value by its dotted key path (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// Build the mesh even when its estimated memory exceeds this machine's.
        #[arg(long)]
        no_size_limit: bool,
    },
    /// List the plugins, or print one plugin's parameter table.
    Plugins {
        /// Plugin name.
        name: Option<String>,
        /// Load this plugin library (C ABI, see docs/plugins.md) first (repeatable).
        #[arg(long = "library", value_name = "FILE")]
        libraries: Vec<PathBuf>,
    },
    /// Drive one material point along a deformation-gradient path and write its response as CSV.
    Point(commands::point::PointArgs),
    /// Run a parameter study scripted in rhai (docs/studies.md); resumes completed runs.
    Study {
        /// Study script (`.rhai`).
        script: PathBuf,
        /// Runs at a time (0: one per core).
        #[arg(long, default_value_t = 0)]
        jobs: usize,
        /// Output directory (default: out/<script stem>/, or out/<parent dir>/ for study.rhai).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Plot METRIC against PARAM into <out>/<metric>_vs_<param>.svg (repeatable).
        #[arg(long, value_name = "METRIC:PARAM")]
        plot: Vec<String>,
        /// Slurm: write a job array of the runs not completed (<out>/slurm/) instead of running them.
        #[command(flatten)]
        slurm: commands::study::SlurmArgs,
    },
    /// Run one run of a study written by `strata study --slurm` (what its sbatch scripts call).
    StudyJob {
        /// The run's job file, <out>/slurm/<label>/job.json.
        job: PathBuf,
    },
    /// Run a scene at several resolutions and measure error against wall time (docs/accuracy.md).
    Accuracy(commands::accuracy::AccuracyArgs),
}

/// A failure with its exit status.
pub struct Failure {
    /// One of the statuses of [`exit`].
    pub status: u8,
    /// What to print.
    pub message: String,
}

/// The registry of the `strata` binary: the built-in plugins, with the loader of plugin
/// libraries installed (scenes' and material files' `libraries = [...]`) and the rhai host of
/// process scripts (scenes' nozzle paths and inlet rates).
pub fn default_registry() -> Registry {
    let mut registry = strata_builtin::builtin_registry();
    strata_dylib::install(&mut registry);
    registry.set_process_scripts(std::sync::Arc::new(strata_script::RhaiProcessScripts));
    registry
}

/// Parses the command line and runs it with the registries made by `registry` (called once per
/// command); returns the exit status.
pub fn main_with(registry: impl Fn() -> Registry + Sync) -> ExitCode {
    let cli = Cli::parse();
    // The main thread is a worker of rayon's global pool: the engine's parallel loops, started
    // from it, run their first part on it and wake no other thread for it (with one thread, none
    // at all; measured in docs/performance.md). An error means the pool exists already (a caller
    // built it), and then it is used as it is.
    let _ = rayon::ThreadPoolBuilder::new().use_current_thread().build_global();
    let result = match cli.command {
        Command::Run { scene, out, resume, overrides, no_size_limit } => {
            commands::run::run(&scene, out, resume, &overrides, registry(), no_size_limit)
        }
        Command::Check { scene, overrides, no_size_limit } => {
            commands::check::check(&scene, &overrides, registry(), no_size_limit)
        }
        Command::Plugins { name, libraries } => commands::plugins::plugins(name.as_deref(), &libraries, registry()),
        Command::Point(args) => commands::point::point(&args, registry()),
        Command::Study { script, jobs, out, plot, slurm } => {
            commands::study::study(script, jobs, out, plot, &slurm, &registry)
        }
        Command::StudyJob { job } => commands::study::study_job(&job, &registry),
        Command::Accuracy(args) => commands::accuracy::accuracy(args, &registry),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.status)
        }
    }
}
