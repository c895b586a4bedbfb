//! `strata`: run, check and inspect PFEM scenes.
//!
//! Exit status: 0 success, 1 a run that stopped (diverged, output failure), 2 invalid input.

mod commands;
mod progress;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "strata", version, about = "Simulate 3D concrete printing with the particle finite element method")]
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
        /// Override a scene value by its dotted key path, e.g. --set time.dt=0.5 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
    },
    /// Validate a scene without running it and print the plan.
    Check {
        /// Scene file (TOML).
        scene: PathBuf,
        /// Override a scene value by its dotted key path (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
    },
    /// List the plugins, or print one plugin's parameter table.
    Plugins {
        /// Plugin name.
        name: Option<String>,
    },
    /// Drive one material point along a deformation-gradient path and write its response as CSV.
    Point(commands::point::PointArgs),
}

/// A failure with its exit status.
pub struct Failure {
    /// 1: the run stopped; 2: invalid input.
    pub status: u8,
    /// What to print.
    pub message: String,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run { scene, out, overrides } => commands::run::run(&scene, out, &overrides),
        Command::Check { scene, overrides } => commands::check::check(&scene, &overrides),
        Command::Plugins { name } => commands::plugins::plugins(name.as_deref()),
        Command::Point(args) => commands::point::point(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.status)
        }
    }
}
