//! Results do not depend on the number of threads beyond round-off: the example wall is run on
//! a 1-thread and a 2-thread rayon pool and the displacements agree to 1e-12 relative (the cell
//! kernels are scattered in a fixed order; only the sparse LU may reorder floating-point sums).

use std::path::Path;
use strata::engine::{Simulation, run};
use strata::scene::{build, load_scene, scene_dir};

fn settle(threads: usize) -> Vec<f64> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/01_elastic_wall/scene.toml");
    let scene = load_scene(&path, &["mesh.divisions=[8,2,4]".into(), "time.dt=0.5".into()]).unwrap();
    let built = build(&scene, "scene.toml", &scene_dir(&path), &strata_builtin::builtin_registry()).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut sim = Simulation::new(built.model, built.plugins, built.settings).unwrap();
        run(&mut sim, built.control, &mut ()).unwrap();
        sim.displacement.iter().flat_map(|u| [u.x, u.y, u.z]).collect()
    })
}

#[test]
fn one_and_two_threads_agree() {
    let a = settle(1);
    let b = settle(2);
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let diff = a.iter().zip(&b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(scale > 0.0);
    assert!(diff <= 1e-12 * scale, "max difference {diff:e} of max displacement {scale:e}");
}
