//! Shared helpers of the verification tests: model construction, closed-form integration over
//! cells, observed orders of convergence.

pub mod martin_moyce;

use nalgebra::Vector3;
use std::sync::Arc;
use strata::engine::{NewtonSettings, Plugins, RunControl, Simulation};
use strata::model::Model;
use strata::plugin::{MaterialModel, NamedLaw};
use strata_builtin::alpha_bossak::AlphaBossak;
use strata_builtin::log_strain_elastic::LogStrainElastic;
use strata_builtin::quasi_static::QuasiStatic;

/// A log-strain elastic material.
pub fn elastic(bulk_modulus: f64, shear_modulus: f64, density: f64) -> Arc<dyn MaterialModel> {
    Arc::new(NamedLaw {
        name: "log_strain_elastic".into(),
        law: Arc::new(LogStrainElastic { bulk_modulus, shear_modulus, density }),
    })
}

/// A quasi-static simulation with the direct LU solver and default Newton settings.
pub fn quasi_static(model: Model) -> Simulation {
    quasi_static_with(model, Box::new(strata::solver::FaerLu::new()))
}

/// A quasi-static simulation with the default LDLᵀ solver (which reports the inertia of the
/// tangent) and default Newton settings.
pub fn quasi_static_ldlt(model: Model) -> Simulation {
    quasi_static_with(model, Box::new(strata::solver::FaerLdlt::new()))
}

fn quasi_static_with(model: Model, linear_solver: Box<dyn strata::plugin::LinearSolver>) -> Simulation {
    let plugins = Plugins { integrator: Box::new(QuasiStatic), linear_solver, bodies: Vec::new(), tying: Vec::new() };
    Simulation::new(model, plugins, NewtonSettings::default()).expect("valid model")
}

/// An α-Bossak simulation with the direct solver.
pub fn dynamic(model: Model, alpha: f64) -> Simulation {
    let plugins = Plugins {
        integrator: Box::new(AlphaBossak::new(alpha)),
        linear_solver: Box::new(strata::solver::FaerLu::new()),
        bodies: Vec::new(),
        tying: Vec::new(),
    };
    Simulation::new(model, plugins, NewtonSettings::default()).expect("valid model")
}

/// Adds a dead traction `value` (Pa, per initial area) on the facet set `set`.
pub fn add_traction(model: &mut Model, set: &str, value: Vector3<f64>) {
    let dim = model.mesh.dim;
    let facets = model.mesh.facet_sets[set].clone();
    let initial_measure =
        (0..facets.len()).map(|f| strata::mesh::facet_measure(dim, facets.facet(f), &model.mesh.nodes)).collect();
    model.neumann.push(strata::model::Neumann::Traction {
        set: set.into(),
        facets,
        initial_measure,
        value,
        amplitude: strata::model::Amplitude::constant(),
    });
}

/// Settlement `∫_0^H (λ(Z) - 1) dZ` of a column of height `h` in finite-strain uniaxial strain under
/// self-weight (Hencky: `ln λ = -c (H - Z) λ`, `c = ρ0 g / M`, `M = K + 4G/3`), solved by Newton, midpoint rule on 2000
/// intervals (error ~1e-8 relative).
pub fn finite_strain_settlement(h: f64, c: f64) -> f64 {
    let n = 2000;
    (0..n)
        .map(|i| {
            let z = (i as f64 + 0.5) * h / n as f64;
            let a = c * (h - z);
            let mut l = 1.0f64;
            for _ in 0..50 {
                l -= (l.ln() + a * l) / (1.0 / l + a);
            }
            (l - 1.0) * h / n as f64
        })
        .sum()
}

/// Deterministic pseudo-random numbers in [-1, 1] (a linear congruential generator), so that
/// "irregular" test meshes are the same on every run.
pub fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

/// Moves every node that is on no facet set by up to `fraction × h` in each direction (an
/// irregular mesh with the same boundary); `h` is the smallest edge length of the input.
pub fn perturb_interior(mesh: &mut strata::mesh::Mesh, fraction: f64, seed: u64) {
    let mut on_boundary = vec![false; mesh.n_nodes()];
    for set in mesh.facet_sets.values() {
        for n in set.nodes() {
            on_boundary[n] = true;
        }
    }
    let mut h = f64::INFINITY;
    for c in 0..mesh.n_cells() {
        let cell = mesh.cell(c);
        for i in 0..cell.len() {
            for j in i + 1..cell.len() {
                h = h.min((mesh.nodes[cell[i]] - mesh.nodes[cell[j]]).norm());
            }
        }
    }
    let mut seed = seed;
    for n in 0..mesh.n_nodes() {
        if !on_boundary[n] {
            for i in 0..mesh.dim {
                mesh.nodes[n][i] += fraction * h * lcg(&mut seed);
            }
        }
    }
    mesh.validate().expect("perturbation keeps the cells valid");
}

/// Nodes on any facet set.
pub fn boundary_nodes(mesh: &strata::mesh::Mesh) -> Vec<usize> {
    let mut nodes: Vec<usize> = mesh.facet_sets.values().flat_map(|s| s.nodes()).collect();
    nodes.sort_unstable();
    nodes.dedup();
    nodes
}

/// Prescribes every displacement component of `nodes` as `u(t, X)` (a closure per component).
pub fn prescribe_field(
    model: &mut Model,
    nodes: &[usize],
    field: impl Fn(f64, &Vector3<f64>) -> Vector3<f64> + Send + Sync + Clone + 'static,
) {
    for c in 0..model.mesh.dim {
        let f = field.clone();
        model.dirichlet.push(strata::model::Dirichlet {
            set: "prescribed".into(),
            nodes: nodes.to_vec(),
            component: c,
            value: strata::model::Prescribed::Field(Arc::new(move |t, x| f(t, x)[c])),
        });
    }
}

/// Cauchy stress of the homogeneous deformation `F` for the log-strain law: `σ = τ(F Fᵀ) / det F`.
pub fn homogeneous_cauchy(law: &LogStrainElastic, f: &nalgebra::Matrix3<f64>) -> nalgebra::Matrix3<f64> {
    use strata::plugin::{MaterialLaw, StressPointInput};
    let input = StressPointInput { incremental_deformation_gradient: *f, dt: 1.0, age_n: 0.0, age: 1.0 };
    law.update(&input, &nalgebra::Matrix3::identity(), false).expect("valid F").kirchhoff_stress / f.determinant()
}

/// Gauss–Legendre points and weights on [0, 1] (4 points: exact for degree 7).
const GAUSS4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// `∫_cell g(λ, x) dV` over a simplex with vertices `v`, by the collapsed (Duffy) tensor product
/// of 4-point Gauss rules: exact for polynomials of degree ≤ 5 in 2D and ≤ 4 in 3D. `g` receives
/// the barycentric coordinates and the point.
pub fn integrate_simplex(dim: usize, v: &[Vector3<f64>], g: impl Fn(&[f64; 4], &Vector3<f64>) -> f64) -> f64 {
    let measure = strata::fem::simplex::signed_measure(dim, &(0..=dim).collect::<Vec<_>>(), v);
    let mut sum = 0.0;
    for &(s, ws) in &GAUSS4 {
        for &(t, wt) in &GAUSS4 {
            if dim == 2 {
                let l = [1.0 - s - (1.0 - s) * t, s, (1.0 - s) * t, 0.0];
                let x = v[0] * l[0] + v[1] * l[1] + v[2] * l[2];
                sum += ws * wt * (1.0 - s) * 2.0 * g(&l, &x);
            } else {
                for &(r, wr) in &GAUSS4 {
                    let (l1, l2, l3) = (s, (1.0 - s) * t, (1.0 - s) * (1.0 - t) * r);
                    let l = [1.0 - l1 - l2 - l3, l1, l2, l3];
                    let x = v[0] * l[0] + v[1] * l[1] + v[2] * l[2] + v[3] * l[3];
                    sum += ws * wt * wr * (1.0 - s).powi(2) * (1.0 - t) * 6.0 * g(&l, &x);
                }
            }
        }
    }
    sum * measure
}

/// Observed orders `log(e_i/e_{i+1}) / log(h_i/h_{i+1})` of a refinement sequence.
pub fn observed_orders(h: &[f64], e: &[f64]) -> Vec<f64> {
    (1..h.len()).map(|i| (e[i - 1] / e[i]).ln() / (h[i - 1] / h[i]).ln()).collect()
}

/// L2 norm over the initial configuration of `u_h - u_exact` for the displacement field of a
/// simulation (`u_h` linear per cell from the nodal values).
pub fn displacement_l2_error(sim: &Simulation, exact: impl Fn(&Vector3<f64>) -> Vector3<f64>) -> f64 {
    let mesh = &sim.model.mesh;
    let dim = mesh.dim;
    let mut sum = 0.0;
    for c in 0..mesh.n_cells() {
        let nodes = mesh.cell(c);
        let x0: Vec<Vector3<f64>> = nodes.iter().map(|&n| sim.initial_positions[n]).collect();
        sum += integrate_simplex(dim, &x0, |l, x| {
            let mut uh = Vector3::zeros();
            for (k, &n) in nodes.iter().enumerate() {
                uh += sim.displacement[n] * l[k];
            }
            (uh - exact(x)).norm_squared()
        });
    }
    sum.sqrt()
}

/// Bulk modulus of [`bingham_fluid`], Pa.
pub const FLUID_BULK_MODULUS: f64 = 1.0e7;
/// Shear modulus of [`bingham_fluid`], Pa (nearly incompressible: `K/G = 100`).
pub const FLUID_SHEAR_MODULUS: f64 = 1.0e5;
/// Density of [`bingham_fluid`], kg/m³.
pub const FLUID_DENSITY: f64 = 2070.0;

/// The fresh-concrete law as a Bingham fluid (no aging) with [`FLUID_BULK_MODULUS`],
/// [`FLUID_SHEAR_MODULUS`], [`FLUID_DENSITY`], yield stress `tau0` (Pa) and viscosity `eta` (Pa s).
pub fn bingham_fluid(tau0: f64, eta: f64) -> Arc<NamedLaw<strata_builtin::fresh_concrete::FreshConcrete>> {
    bingham_material(FLUID_BULK_MODULUS, FLUID_SHEAR_MODULUS, FLUID_DENSITY, tau0, eta)
}

/// The fresh-concrete law without aging as a Bingham material: bulk and shear modulus (Pa),
/// density (kg/m³), yield stress `tau0` (Pa) and plastic viscosity `eta` (Pa s).
pub fn bingham_material(
    bulk: f64,
    shear: f64,
    density: f64,
    tau0: f64,
    eta: f64,
) -> Arc<NamedLaw<strata_builtin::fresh_concrete::FreshConcrete>> {
    let law = strata_builtin::fresh_concrete::FreshConcrete {
        bulk_modulus: bulk,
        shear_modulus: shear,
        density,
        yield_stress: tau0,
        viscosity: eta,
        ..strata_builtin::fresh_concrete::FreshConcrete::with_default_parameters()
    };
    Arc::new(NamedLaw { name: "fresh_concrete".into(), law: Arc::new(law) })
}

/// A plane-strain column `width × height` of `material` meshed at `spacing`, on a fixed bed
/// between roller walls (x fixed on the sides), under gravity `g = 9.81` along −y.
pub fn walled_column(material: Arc<dyn MaterialModel>, width: f64, height: f64, spacing: f64) -> Model {
    let divisions = [(width / spacing).round() as usize, (height / spacing).round() as usize];
    let mut model = Model::new(strata::mesh::rectangle_mesh([0.0, 0.0], [width, height], divisions), material);
    model.gravity = Some(Vector3::new(0.0, -9.81, 0.0));
    for (set, c) in [("left", 0), ("right", 0), ("bottom", 0), ("bottom", 1)] {
        let fixed =
            strata::model::Prescribed::Displacement { value: 0.0, amplitude: strata::model::Amplitude::constant() };
        model.prescribe(set, c, fixed).expect("the rectangle has the sets left, right and bottom");
    }
    model
}

/// Median of `v` (the mean of the two middle values for an even count); benches report medians
/// because single timings on a shared machine are noisy.
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) }
}

/// The simulation of the scene file `path` (relative to this crate's folder, e.g.
/// `../examples/04_three_layers_2d/scene.toml` or `data/tied_layers/scene.toml`) with `--set`
/// style `overrides` and `output.every = 0`, built as `strata run` builds it (built-in registry,
/// rhai process scripts), and its time control.
pub fn scene_simulation(path: &str, overrides: &[&str]) -> (Simulation, RunControl) {
    let mut overrides = overrides.to_vec();
    overrides.push("output.every=0");
    try_scene_simulation(path, &overrides).unwrap_or_else(|e| panic!("{e}"))
}

/// [`scene_simulation`] without the `output.every` override, or the message of the error that
/// loading or building the scene gave (prefixed by the scene's path), for the tests of bad input.
pub fn try_scene_simulation(path: &str, overrides: &[&str]) -> Result<(Simulation, RunControl), String> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let scene = strata::scene::load_scene(&path, &overrides).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut registry = strata_builtin::builtin_registry();
    registry.set_process_scripts(Arc::new(strata_script::RhaiProcessScripts));
    let file = path.file_name().and_then(|f| f.to_str()).unwrap_or("scene.toml");
    let built = strata::scene::build(&scene, file, &strata::scene::scene_dir(&path), &registry)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let sim = Simulation::new(built.model, built.plugins, built.settings).map_err(|e| format!("invalid model: {e}"))?;
    Ok((sim, built.control))
}

/// `(max |ln J − p̄/K|, max |ln J|)` over the cells of `sim` (one stress point per cell, `p̄` the
/// mean of the cell's nodal pressures): how far the volume state is from the total pressure law
/// `ln J_e = p/K` of fem/mixed_up.rs, and how far `J` is from 1.
pub fn volume_state_mismatch(sim: &Simulation, bulk_modulus: f64) -> (f64, f64) {
    let mesh = &sim.model.mesh;
    let per_cell = (mesh.dim + 1) as f64;
    (0..mesh.n_cells()).fold((0.0f64, 0.0f64), |(mismatch, log_j), c| {
        let l = sim.jacobian[c].ln();
        let p_mean = mesh.cell(c).iter().map(|&n| sim.pressure[n]).sum::<f64>() / per_cell;
        (mismatch.max((l - p_mean / bulk_modulus).abs()), log_j.max(l.abs()))
    })
}

/// The vertical force balance of a print at its last accepted step, `(Σ obstacles + inlet)_up /
/// W` with the weight `W = ρ g Σ V/J` of every body (`up` = y in 2D, z in 3D): 1 when the bed, the
/// nozzle and the inlet carry all the layers (quasi-static). Returns it with the bodies'
/// stress-free measures `Σ V/J`.
pub fn vertical_balance(sim: &Simulation, density: f64, gravity: f64) -> (f64, Vec<f64>) {
    let masses = sim.body_stress_free_measures();
    let weight = density * gravity * masses.iter().sum::<f64>();
    let obstacles: Vector3<f64> = sim.obstacle_forces().iter().sum();
    let up = sim.dim() - 1;
    ((obstacles[up] + sim.inlet_force()[up]) / weight, masses)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The collapsed rule integrates `x² y` exactly over a triangle and `x y z` over a tetrahedron
    /// (independent values: the unit simplex moments `∫ x²y = 2!1!/5! ·2·½ = 1/60`, `∫ xyz = 1/720`).
    #[test]
    fn collapsed_rule_is_exact_for_monomials() {
        let v = [Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z()];
        let tri = integrate_simplex(2, &v[..3], |_, x| x.x * x.x * x.y);
        assert!((tri - 1.0 / 60.0).abs() < 1e-15);
        let tet = integrate_simplex(3, &v, |_, x| x.x * x.y * x.z);
        assert!((tet - 1.0 / 720.0).abs() < 1e-15);
    }
}
