//! The plan of a run: which plugins run at which point of a step, and the problem sizes.

use super::build::BuiltScene;
use std::fmt::Write;

/// `x` as plain decimals when `1e-3 <= |x| < 1e6` (or 0), in scientific notation otherwise (so
/// that `1e-300` is not printed with 300 digits).
fn number(x: f64) -> String {
    if x == 0.0 || (1e-3..1e6).contains(&x.abs()) { format!("{x}") } else { format!("{x:e}") }
}

/// Human-readable plan printed by `strata check`.
pub fn plan(built: &BuiltScene) -> String {
    let mesh = &built.model.mesh;
    let fx = &built.effects;
    let name = |role: &str| {
        built.plugin_names.iter().find(|(r, _)| r == role).map_or_else(|| "-".to_string(), |(_, n)| n.clone())
    };
    let constrained: usize = {
        let mut flags = vec![false; mesh.n_nodes() * (mesh.dim + 1)];
        for d in &built.model.dirichlet {
            for &n in &d.nodes {
                flags[n * (mesh.dim + 1) + d.component] = true;
            }
        }
        flags.iter().filter(|f| **f).count()
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "sizes: {}D, {} nodes, {} cells, {} blocks",
        mesh.dim,
        mesh.n_nodes(),
        mesh.n_cells(),
        mesh.block_names.len()
    );
    let _ = writeln!(
        s,
        "unknowns: {} ({} per node: {} displacements + pressure), {} prescribed, {} equations",
        mesh.n_nodes() * (mesh.dim + 1),
        mesh.dim + 1,
        mesh.dim,
        constrained,
        mesh.n_nodes() * (mesh.dim + 1) - constrained
    );
    let _ = writeln!(
        s,
        "time: 0 → {} s, dt = {} s ({} steps nominal)",
        number(built.control.end_time),
        number(built.control.dt),
        number((built.control.end_time / built.control.dt).ceil())
    );
    let _ = writeln!(s, "materials:");
    for (role, law) in built.plugin_names.iter().filter(|(r, _)| r.starts_with("material")) {
        let _ = writeln!(s, "  {role}: {law}");
    }
    let on = |b: bool| if b { "on" } else { "off" };
    let _ = writeln!(
        s,
        "effects: inertia {}, gravity {}, aging {}, viscoplasticity {}, remeshing {}, tying {}, contact {}, inlet {}, activation {}",
        on(fx.inertia),
        on(fx.gravity),
        on(fx.aging),
        on(fx.viscoplasticity),
        on(fx.remeshing),
        on(fx.tying),
        on(fx.contact),
        on(fx.inlet),
        on(fx.activation)
    );
    let _ = writeln!(s, "step sequence:");
    let mut k = 1;
    let mut line = |text: String| {
        let _ = writeln!(s, "  {k}. {text}");
        k += 1;
    };
    if let Some(a) = &built.model.activation {
        let last = a.cell_time.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        line(format!(
            "activate the cells the nozzle has passed ({} cells in {} layers, the last at t = {last:.6e} s), new nodes placed on the deformed state",
            a.cell_time.len(),
            a.n_layers()
        ));
    }
    let process = &built.model.process;
    if let Some(inlet) = &process.inlet {
        if let Some(plan) = &inlet.layers {
            let times: Vec<String> = plan.changes.iter().map(|t| format!("{t}")).collect();
            line(format!(
                "start a layer at t = {} s: cut the layer left flat along the outlet, fill the nozzle with the \
                 next layer's body (layer_2 … layer_{})",
                times.join(", "),
                plan.blocks.len()
            ));
        }
        if mesh.dim == 2 {
            let across = mesh.node_sets.get(&inlet.set).map_or(0, |row| row.len().saturating_sub(1));
            line(format!(
                "inlet: create a row of {across} × 2 cells (height {} m) when the inlet row has moved that far below the inlet level",
                inlet.spacing
            ));
        } else {
            line(format!(
                "inlet: create a layer of 3 tetrahedra per triangle of the inlet disk (area {:e} m², height {} m) when \
                 the disk has moved that far below the inlet level",
                inlet.area, inlet.spacing
            ));
        }
    }
    if fx.remeshing {
        let bodies: Vec<&str> = built.plugins.bodies.iter().filter_map(|b| b.name.as_deref()).collect();
        let each = if bodies.is_empty() { String::new() } else { format!(" for each body ({})", bodies.join(", ")) };
        line(format!("remesh if due: {}{each}", name("remesher")));
    }
    if !process.obstacles.is_empty() {
        let names: Vec<String> = process
            .obstacles
            .iter()
            .map(|o| {
                let kind = match o.contact {
                    crate::model::ContactKind::Frictionless => "frictionless",
                    crate::model::ContactKind::Sticking => "sticking",
                    crate::model::ContactKind::Symmetry => "symmetry",
                };
                let shape = match o.shape {
                    crate::model::Shape::Box { .. } => "box",
                    crate::model::Shape::HalfSpace { .. } => "plane",
                    crate::model::Shape::Cylinder { .. } => "cylinder",
                };
                format!("{} ({shape}, {kind}{})", o.name, if o.motion.is_some() { ", moving" } else { "" })
            })
            .collect();
        line(format!("detect contact with {}: touching nodes held on the faces", names.join(", ")));
    }
    if fx.tying {
        let pairs: Vec<String> =
            built.plugin_names.iter().filter(|(r, _)| r.starts_with("tying")).map(|(_, n)| n.clone()).collect();
        line(format!("build tying constraint: {}", pairs.join(" + ")));
    }
    line(format!(
        "predict: {} (+ Dirichlet increments of {} conditions{})",
        name("integrator"),
        built.model.dirichlet.len(),
        if fx.contact || fx.inlet { ", the contact set and the inlet's nodes" } else { "" }
    ));
    line(format!(
        "Newton (rtol {:e}, cap {}): stress update → assemble (mixed u–p, {} gradients, {}{}{}) → solve: {}",
        built.settings.relative_tolerance,
        built.settings.max_iterations,
        built.model.formulation.gradient.name(),
        if built.model.formulation.pressure_stabilization { "pressure-projection stabilised" } else { "unstabilised" },
        if fx.gravity { ", gravity" } else { "" },
        if fx.inertia { ", lumped inertia" } else { "" },
        name("linear solver")
    ));
    if fx.contact {
        line(
            "after convergence: nodes that went through an obstacle join the contact set and the step is solved again"
                .into(),
        );
    }
    line(format!(
        "on failure: cut dt × {} and retry (at most {} cuts)",
        built.settings.cut_factor, built.settings.max_cuts
    ));
    line(format!(
        "commit; output every {} step(s){}; {} probe(s), {} surface load(s)",
        built.output_every,
        if built.output_at.is_empty() {
            String::new()
        } else {
            format!(" and at t = {:?} s (steps land on them)", built.output_at)
        },
        built.probes.len(),
        built.model.neumann.len()
    ));
    if let Some(a) = &built.model.activation {
        let f = a.failure;
        line(format!(
            "watch for failure: stability {}, plastic collapse {}; {} at the first failure",
            if f.stability { "on (LDLᵀ inertia)" } else { "off" },
            f.collapse_fraction.map_or("off".to_string(), |c| format!("at {:.0} % of a layer yielded", 100.0 * c)),
            if f.stop { "stop" } else { "record and go on" }
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::number;

    #[test]
    fn numbers_are_printed_sanely() {
        assert_eq!(number(1e-300), "1e-300");
        assert_eq!(number(1e300), "1e300");
        assert_eq!(number(0.1), "0.1");
        assert_eq!(number(3051.0), "3051");
        assert_eq!(number(0.0), "0");
    }
}
