//! Wall time of one `pfem_2d` remesh of a jittered square of about 10k nodes (100 × 100 squares,
//! interior nodes moved by up to 0.25 of the spacing): the first remesh of a run (alpha shape) and
//! a later one (current boundary), median of several repetitions. Prints one CSV line per case:
//! `case,nodes_in,nodes_out,cells_out,repetitions,median_seconds,min_quality_out`.
//!
//! Run: `cargo bench -p strata-builtin --bench remesh_2d`.

use std::time::Instant;
use strata::mesh::{Mesh, rectangle_mesh};
use strata::plugin::Remesher;
use strata_builtin::remesh::pfem_2d::Pfem2d;
use strata_builtin::remesh::settings::{AlphaShapeUse, Pfem2dSettings};

const N: usize = 100;
const REPETITIONS: usize = 11;

fn jittered_square() -> Mesh {
    let mut mesh = rectangle_mesh([0.0, 0.0], [1.0, 1.0], [N, N]);
    let a = 1.0 / N as f64;
    let mut seed = 3u64;
    let mut next = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    for x in &mut mesh.nodes {
        if x.x > 0.0 && x.x < 1.0 && x.y > 0.0 && x.y < 1.0 {
            x.x += 0.25 * a * next();
            x.y += 0.25 * a * next();
        }
    }
    mesh
}

fn main() -> Result<(), String> {
    let mesh = jittered_square();
    // Equal node density of the square lattice and the equilateral one: (2/√3)/h² = 1/a².
    let spacing = (2.0 / 3f64.sqrt()).sqrt() / N as f64;
    println!("case,nodes_in,nodes_out,cells_out,repetitions,median_seconds,min_quality_out");
    for (case, alpha_shape) in [("first_alpha_shape", AlphaShapeUse::First), ("kept_boundary", AlphaShapeUse::Never)] {
        let mut times = Vec::with_capacity(REPETITIONS);
        let mut last = None;
        for _ in 0..REPETITIONS {
            let mut remesher = Pfem2d::new(Pfem2dSettings { alpha_shape, ..Pfem2dSettings::new(spacing) })?;
            let start = Instant::now();
            let out = remesher.remesh(&mesh)?;
            times.push(start.elapsed().as_secs_f64());
            last = Some(out);
        }
        times.sort_by(f64::total_cmp);
        let out = last.ok_or("no repetition ran")?;
        println!(
            "{case},{},{},{},{REPETITIONS},{:.6},{:.4}",
            mesh.n_nodes(),
            out.mesh.n_nodes(),
            out.mesh.n_cells(),
            times[REPETITIONS / 2],
            out.report.min_quality
        );
    }
    Ok(())
}
