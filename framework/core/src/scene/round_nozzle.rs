//! The 3D round nozzle of `[nozzle]` (numerics §12): its wall, the symmetry plane of the half
//! model, and the check of its inlet disk.
//!
//! The nozzle of diameter `d` (`nozzle.width`) is a tube, the hollow cylinder `nozzle_wall` with
//! the bore `r < d/2` (`inner_radius = d/2`, `outer_radius = d/2 + wall_thickness`), its axis
//! along `+z` from the outlet centre `x_o` up to `wall_height`, moving with the nozzle path.
//! The inlet is a horizontal disk of nodes across the bore at the inlet level
//! `z = z_o + inlet_height` (e.g. the facet set `top` of a `cylinder` mesh of the material in the
//! nozzle); it moves down at `v_in = Q/A`, `A` the area of the disk's triangles.
//!
//! **Half model** (`nozzle.symmetry = "y"`): the model is the half `y ≥ y_o` of a print whose
//! path stays in the plane `y = y_o` through the nozzle axis (e.g. a straight path, along +x); the
//! plane is the fixed obstacle `symmetry_plane` (a `plane` with normal `+y`, contact `symmetry`:
//! frictionless and bilateral, a node on it stays on it), the
//! inlet is the half disk, `A` half of the disk's area, and `Q` is the half model's rate (the
//! rate that follows the nozzle is `k_Q v h d/2`; a rate script gives it itself).

use super::process::LEVEL_TOLERANCE;
use super::schema::NozzleSpec;
use crate::mesh::{Mesh, facet_measure};
use crate::model::{ContactKind, RigidObstacle, Shape};
use crate::process::NozzleMotion;
use nalgebra::Vector3;
use std::f64::consts::PI;
use std::sync::Arc;

/// The fraction of the disk's area `πd²/4` that an inlet disk covers at least: the inscribed
/// regular hexagon, `3√3/(2π)` = 0.827 (the coarsest disk, one ring of a `cylinder` mesh; finer
/// ones cover more, `1 − π²/(54 n²)` for `n` rings).
const HEXAGON_FRACTION: f64 = 0.826_993_343_132_688;

/// The walls of a nozzle: outlet centre, bore, wall thickness and height above the outlet, contact.
#[derive(Clone, Copy)]
pub(super) struct Tube {
    /// The outlet centre at `t = 0`, m.
    pub origin: Vector3<f64>,
    /// Slot width or bore diameter `d`, m.
    pub diameter: f64,
    /// Wall thickness, m.
    pub wall: f64,
    /// Height of the walls above the outlet, m.
    pub height: f64,
    /// Contact on the walls.
    pub contact: ContactKind,
}

/// The round nozzle of a 3D scene (module doc).
pub(super) struct RoundNozzle {
    /// The tube `nozzle_wall` and, in the half model, the plane `symmetry_plane`.
    pub obstacles: Vec<RigidObstacle>,
    tube: Tube,
    half: bool,
}

impl RoundNozzle {
    /// The nozzle of `spec` with the walls `tube` moving along `motion`.
    pub fn new(spec: &NozzleSpec, tube: Tube, motion: &Arc<dyn NozzleMotion>) -> Result<Self, String> {
        let half = match spec.symmetry.as_deref() {
            None => false,
            Some("y") => true,
            Some(other) => {
                return Err(format!(
                    "`nozzle.symmetry` = \"{other}\": allowed is \"y\" (the half model y ≥ origin[1], cut by the \
                     plane y = origin[1] through the nozzle axis); leave it out for the whole nozzle"
                ));
            }
        };
        let r = tube.diameter / 2.0;
        let mut obstacles = vec![RigidObstacle {
            name: "nozzle_wall".into(),
            shape: Shape::Cylinder {
                base: tube.origin,
                axis: Vector3::z(),
                length: tube.height,
                inner_radius: r,
                outer_radius: r + tube.wall,
            },
            contact: tube.contact,
            motion: Some(motion.clone()),
        }];
        if half {
            obstacles.push(RigidObstacle {
                name: "symmetry_plane".into(),
                shape: Shape::HalfSpace { point: tube.origin, normal: Vector3::y() },
                contact: ContactKind::Symmetry,
                motion: None,
            });
        }
        Ok(Self { obstacles, tube, half })
    }

    /// The width `w` of the layer whose rate the model carries, `Q = k_Q v h w`: `d`, or `d/2`
    /// in the half model.
    pub fn layer_width(&self) -> f64 {
        if self.half { self.tube.diameter / 2.0 } else { self.tube.diameter }
    }

    /// The area `A` of the inlet disk `nodes` (node set `nozzle.inlet_set` of `mesh`), after
    /// checking that it is a disk at the inlet level `level`: every node at `z = level`, within
    /// the bore `r ≤ d/2` (and at `y ≥ y_o` in the half model), on a boundary triangle of nodes of
    /// the set, and the triangles covering at least the inscribed hexagon's share of the (half)
    /// disk ([`HEXAGON_FRACTION`]).
    pub fn disk_area(&self, spec: &NozzleSpec, mesh: &Mesh, nodes: &[usize], level: f64) -> Result<f64, String> {
        let set = &spec.inlet_set;
        let (o, r) = (self.tube.origin, self.tube.diameter / 2.0);
        let tolerance = LEVEL_TOLERANCE * level.abs().max(self.tube.diameter);
        for &n in nodes {
            let x = mesh.nodes[n];
            let off_level = (x.z - level).abs() > tolerance;
            let outside = (x.x - o.x).hypot(x.y - o.y) > r + tolerance;
            let wrong_side = self.half && x.y < o.y - tolerance;
            if off_level || outside || wrong_side {
                let side = if self.half { " and y ≥ origin[1]" } else { "" };
                return Err(format!(
                    "`nozzle.inlet_set` = \"{set}\": node at {:?} is not on the inlet disk z = origin[2] + \
                     inlet_height = {level}, within the bore r ≤ d/2 = {r} of the axis through [{}, {}]{side}",
                    x.as_slice(),
                    o.x,
                    o.y
                ));
            }
        }
        let mut member = vec![false; mesh.n_nodes()];
        nodes.iter().for_each(|&n| member[n] = true);
        let triangles = crate::engine::disk_triangles(mesh, &member);
        let mut on_triangle = vec![false; mesh.n_nodes()];
        triangles.iter().flatten().for_each(|&n| on_triangle[n] = true);
        if let Some(&n) = nodes.iter().find(|&&n| !on_triangle[n]) {
            return Err(format!(
                "`nozzle.inlet_set` = \"{set}\": node at {:?} is on no boundary triangle of the set: the inlet must \
                 be the surface of the material across the bore (e.g. the facet set `top` of a `cylinder` mesh)",
                mesh.nodes[n].as_slice()
            ));
        }
        let area: f64 = triangles.iter().map(|t| facet_measure(3, t, &mesh.nodes)).sum();
        let disk = PI * r * r * if self.half { 0.5 } else { 1.0 };
        if area < HEXAGON_FRACTION * disk * (1.0 - 1e-9) {
            let what = if self.half { "half disk" } else { "disk" };
            return Err(format!(
                "`nozzle.inlet_set` = \"{set}\": its triangles cover {area:e} m², {:.3} of the {what} of diameter \
                 d = {} m ({disk:e} m²); an inlet disk covers at least the inscribed hexagon's {HEXAGON_FRACTION:.3}",
                area / disk,
                self.tube.diameter
            ));
        }
        Ok(area)
    }
}
