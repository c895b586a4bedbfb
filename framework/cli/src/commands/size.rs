//! The size guard of `strata check` and `strata run`: the mesh size and run memory estimated
//! from the scene ([`strata::scene::estimate_size`]) against the machine's memory, before the
//! mesh is built.

use crate::Failure;
use crate::exit::INVALID_INPUT;
use strata::scene::SizeEstimate;

/// Total memory of this machine, bytes (`MemTotal` of `/proc/meminfo`); `None` where it cannot
/// be read.
fn machine_memory() -> Option<f64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// `Err` (invalid input) when a run of `estimate` needs more memory than the machine has and
/// `allow_large` is not set; `file` names the scene.
pub fn check_size(estimate: Option<SizeEstimate>, file: &str, allow_large: bool) -> Result<(), Failure> {
    let (Some(estimate), Some(memory)) = (estimate, machine_memory()) else { return Ok(()) };
    let bytes = estimate.run_bytes();
    if bytes > memory && !allow_large {
        return Err(Failure {
            status: INVALID_INPUT,
            message: format!(
                "{file}: `mesh`: about {:.3e} cells, which need about {:.3e} GB to run; this machine has {:.3e} GB. \
                 Coarsen the mesh (mesh.divisions, mesh.sweep.spacing), or pass --no-size-limit to build it anyway",
                estimate.cells,
                bytes / 1e9,
                memory / 1e9
            ),
        });
    }
    Ok(())
}

/// `size estimate: …` for the plan.
pub fn describe(estimate: Option<SizeEstimate>) -> String {
    match (estimate, machine_memory()) {
        (Some(e), memory) => format!(
            "size estimate: about {:.3e} cells, about {:.2} GB to run{}",
            e.cells,
            e.run_bytes() / 1e9,
            memory.map_or_else(String::new, |m| format!(" (this machine: {:.1} GB)", m / 1e9))
        ),
        (None, _) => "size estimate: none (a Gmsh mesh is as large as its file)".into(),
    }
}
