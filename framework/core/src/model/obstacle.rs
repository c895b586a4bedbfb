//! Rigid obstacles: their shapes, the faces of a shape and the plane a face offers a touching
//! point, and their motion.
//!
//! Every shape is the intersection of the regions behind its faces, and the *depth* of a point
//! below face `f` is `d_f(x) ≥ 0` on the obstacle's side of it. A point lies in the obstacle when
//! `min_f d_f(x) ≥ 0`; the face of least depth is the one it is nearest to leaving through. The
//! contact of a point with face `f` is held on the face's tangent plane at the point's
//! projection, `n·(x − p) = 0` with `n` the outward unit normal (from the obstacle into the
//! material) and `p` the projection: exact for a plane face, and for a curved face of radius `R`
//! a point that slides by `s` along the plane leaves the surface by `s²/(2R)` (engine/contact.rs
//! takes the plane again at every step).

use crate::process::NozzleMotion;
use nalgebra::Vector3;
use std::sync::Arc;

/// The region a rigid obstacle occupies, at `t = 0`.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// The axis-aligned box `[lower, upper]` (in 2D the z extent is ignored). Faces `2k` (lower,
    /// `x_k = lower_k`, normal `−e_k`) and `2k + 1` (upper, normal `+e_k`), `k < dim`.
    Box {
        /// Lower corner, m.
        lower: Vector3<f64>,
        /// Upper corner, m.
        upper: Vector3<f64>,
    },
    /// The half-space `n·(x − p) ≤ 0` behind the plane through `point` with the unit normal
    /// `normal` (pointing out of the obstacle, into the material): an inclined bed, a symmetry
    /// plane. One face, depth `d_0 = −n·(x − p)`.
    HalfSpace {
        /// A point of the plane, m.
        point: Vector3<f64>,
        /// Unit outward normal.
        normal: Vector3<f64>,
    },
    /// The hollow circular cylinder `r_i ≤ r ≤ r_o`, `0 ≤ s ≤ L` around the axis through `base`
    /// along the unit vector `axis`, `s = a·(x − b)` the height along it and `r = |x − b − s a|`
    /// the distance from it (`r_i = 0`: a solid cylinder; `r_i > 0`: a tube, e.g. a round
    /// nozzle, whose material flows in the bore `r < r_i`). Faces: 0 the outer mantle
    /// (`d = r_o − r`, normal `+e_r`), 1 the inner mantle (`d = r − r_i`, normal `−e_r`; only for
    /// `r_i > 0`), 2 the base (`d = s`, normal `−a`), 3 the top (`d = L − s`, normal `+a`). In 2D
    /// the axis is `±e_z` and the shape a disc or ring (faces 0 and 1 only).
    Cylinder {
        /// Centre of the base, m.
        base: Vector3<f64>,
        /// Unit axis.
        axis: Vector3<f64>,
        /// Length `L` along the axis, m.
        length: f64,
        /// Inner radius `r_i` (0: solid), m.
        inner_radius: f64,
        /// Outer radius `r_o`, m.
        outer_radius: f64,
    },
}

/// The face of a shape nearest to a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaceHit {
    /// The face (numbered as in [`Shape`]).
    pub face: usize,
    /// Depth of the point below it (negative outside the obstacle), m.
    pub depth: f64,
}

/// The tangent plane `n·(x − p) = 0` a face offers a point that touches it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FacePlane {
    /// Outward unit normal `n`.
    pub normal: Vector3<f64>,
    /// The point's projection `p` onto the face, m.
    pub point: Vector3<f64>,
}

impl Shape {
    /// The faces of the shape in `dim` dimensions.
    pub fn faces(&self, dim: usize) -> Vec<usize> {
        match self {
            Shape::Box { .. } => (0..2 * dim).collect(),
            Shape::HalfSpace { .. } => vec![0],
            Shape::Cylinder { inner_radius, .. } => {
                let mantles = if *inner_radius > 0.0 { vec![0, 1] } else { vec![0] };
                if dim == 3 { mantles.into_iter().chain([2, 3]).collect() } else { mantles }
            }
        }
    }

    /// Depth `d_f(x)` of `x` below face `face`, m.
    pub fn depth(&self, face: usize, x: &Vector3<f64>) -> f64 {
        match self {
            Shape::Box { lower, upper } => {
                let k = face / 2;
                if face % 2 == 1 { upper[k] - x[k] } else { x[k] - lower[k] }
            }
            Shape::HalfSpace { point, normal } => -normal.dot(&(x - point)),
            Shape::Cylinder { length, inner_radius, outer_radius, .. } => {
                let (s, r, _) = self.cylinder_coordinates(x);
                match face {
                    0 => outer_radius - r,
                    1 => r - inner_radius,
                    2 => s,
                    _ => length - s,
                }
            }
        }
    }

    /// The face of least depth at `x` (`dim` dimensions).
    pub fn nearest_face(&self, x: &Vector3<f64>, dim: usize) -> FaceHit {
        self.faces(dim).into_iter().map(|face| FaceHit { face, depth: self.depth(face, x) }).fold(
            FaceHit { face: 0, depth: f64::INFINITY },
            |best, hit| if hit.depth < best.depth { hit } else { best },
        )
    }

    /// Whether `x` lies in the shape grown by `tol` (`dim` dimensions).
    pub fn contains(&self, x: &Vector3<f64>, dim: usize, tol: f64) -> bool {
        self.faces(dim).into_iter().all(|f| self.depth(f, x) >= -tol)
    }

    /// Whether the projection of `x` onto face `face` lies on the face, within `tol`: inside the
    /// extent of the face in its tangential directions (always for a half-space).
    pub fn on_face(&self, face: usize, x: &Vector3<f64>, dim: usize, tol: f64) -> bool {
        match self {
            Shape::Box { lower, upper } => {
                (0..dim).filter(|&k| k != face / 2).all(|k| x[k] >= lower[k] - tol && x[k] <= upper[k] + tol)
            }
            Shape::HalfSpace { .. } => true,
            Shape::Cylinder { length, inner_radius, outer_radius, .. } => {
                let (s, r, _) = self.cylinder_coordinates(x);
                if face < 2 {
                    dim == 2 || (s >= -tol && s <= length + tol)
                } else {
                    r >= inner_radius - tol && r <= outer_radius + tol
                }
            }
        }
    }

    /// The tangent plane of face `face` at the projection of `x`.
    pub fn plane(&self, face: usize, x: &Vector3<f64>) -> FacePlane {
        match self {
            Shape::Box { lower, upper } => {
                let k = face / 2;
                let mut normal = Vector3::zeros();
                let mut point = *x;
                if face % 2 == 1 {
                    normal[k] = 1.0;
                    point[k] = upper[k];
                } else {
                    normal[k] = -1.0;
                    point[k] = lower[k];
                }
                FacePlane { normal, point }
            }
            Shape::HalfSpace { point, normal } => {
                FacePlane { normal: *normal, point: x - normal * normal.dot(&(x - point)) }
            }
            Shape::Cylinder { base, axis, length, inner_radius, outer_radius } => {
                let (s, _, radial) = self.cylinder_coordinates(x);
                let on_axis = base + axis * s;
                match face {
                    0 => FacePlane { normal: radial, point: on_axis + radial * *outer_radius },
                    1 => FacePlane { normal: -radial, point: on_axis + radial * *inner_radius },
                    2 => FacePlane { normal: -axis, point: x - axis * s },
                    _ => FacePlane { normal: *axis, point: x + axis * (length - s) },
                }
            }
        }
    }

    /// `(s, r, e_r)` of a cylinder at `x`: height along the axis, distance from it and the unit
    /// radial direction (on the axis, a fixed direction normal to it).
    fn cylinder_coordinates(&self, x: &Vector3<f64>) -> (f64, f64, Vector3<f64>) {
        let Shape::Cylinder { base, axis, .. } = self else { unreachable!("cylinder coordinates of a cylinder") };
        let d = x - base;
        let s = axis.dot(&d);
        let radial = d - axis * s;
        let r = radial.norm();
        if r > 0.0 {
            return (s, r, radial / r);
        }
        let other = if axis.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
        (s, 0.0, axis.cross(&other).normalize())
    }

    /// Checks the shape in `dim` dimensions: finite numbers, `lower < upper`, unit vectors (to
    /// 1e-9: a normal read from a file is normalised before), positive sizes, `r_i < r_o`; in 2D
    /// normals and points in the plane (`n_z = 0`) and cylinder axes along `±e_z`.
    pub fn validate(&self, dim: usize) -> Result<(), String> {
        let unit = |v: &Vector3<f64>, what: &str| {
            if v.iter().all(|c| c.is_finite()) && (v.norm() - 1.0).abs() <= 1e-9 {
                Ok(())
            } else {
                Err(format!("{what} {:?} must be a unit vector", v.as_slice()))
            }
        };
        match self {
            Shape::Box { lower, upper } => {
                if (0..dim).any(|i| !(lower[i].is_finite() && upper[i].is_finite() && lower[i] < upper[i])) {
                    return Err(format!(
                        "lower corner {:?} must lie below upper corner {:?} in every component",
                        &lower.as_slice()[..dim],
                        &upper.as_slice()[..dim]
                    ));
                }
            }
            Shape::HalfSpace { point, normal } => {
                unit(normal, "normal")?;
                if point.iter().any(|c| !c.is_finite()) {
                    return Err(format!("point {:?} must be finite", point.as_slice()));
                }
                if dim == 2 && normal.z != 0.0 {
                    return Err(format!("normal {:?}: a 2D plane has no z component", normal.as_slice()));
                }
            }
            Shape::Cylinder { base, axis, length, inner_radius, outer_radius } => {
                unit(axis, "axis")?;
                if base.iter().any(|c| !c.is_finite()) {
                    return Err(format!("base {:?} must be finite", base.as_slice()));
                }
                if dim == 2 && axis.x.abs() + axis.y.abs() != 0.0 {
                    return Err(format!("axis {:?}: a 2D cylinder (a disc) has its axis along z", axis.as_slice()));
                }
                if !(length.is_finite() && *length > 0.0) {
                    return Err(format!("length {length} m must be positive"));
                }
                if !(inner_radius.is_finite() && *inner_radius >= 0.0 && outer_radius.is_finite())
                    || inner_radius >= outer_radius
                {
                    return Err(format!(
                        "radii {inner_radius} m (inner) and {outer_radius} m (outer) must satisfy 0 ≤ inner < outer"
                    ));
                }
            }
        }
        Ok(())
    }
}

/// What a rigid boundary does to the material that touches it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactKind {
    /// The material slides freely: only the normal displacement is constrained (`u·n = g`).
    Frictionless,
    /// No slip: a touching node moves with the obstacle in every direction.
    Sticking,
    /// A symmetry plane: frictionless, and bilateral: a node on the face stays on it whatever
    /// the sign of the reaction (the mirror half pulls as well as pushes).
    Symmetry,
}

impl ContactKind {
    /// Scene words, in the order of the variants.
    pub const WORDS: &'static [&'static str] = &["frictionless", "sticking", "symmetry"];

    /// The kind named by a scene word.
    pub fn from_word(word: &str) -> Option<Self> {
        match word {
            "frictionless" => Some(Self::Frictionless),
            "sticking" => Some(Self::Sticking),
            "symmetry" => Some(Self::Symmetry),
            _ => None,
        }
    }
}

/// A rigid obstacle of [`Shape`], fixed or carried by a nozzle motion: at time `t` it occupies
/// its shape translated by `x(t) − x(0)`, `x(t)` the motion's position.
#[derive(Clone)]
pub struct RigidObstacle {
    /// Name (reports, errors).
    pub name: String,
    /// The region it occupies at `t = 0`.
    pub shape: Shape,
    /// Contact condition on its faces.
    pub contact: ContactKind,
    /// The motion that carries it (`None`: fixed).
    pub motion: Option<Arc<dyn NozzleMotion>>,
}

impl RigidObstacle {
    /// A fixed axis-aligned box `[lower, upper]`.
    pub fn fixed(name: &str, lower: Vector3<f64>, upper: Vector3<f64>, contact: ContactKind) -> Self {
        Self::fixed_shape(name, Shape::Box { lower, upper }, contact)
    }

    /// A fixed obstacle of any shape.
    pub fn fixed_shape(name: &str, shape: Shape, contact: ContactKind) -> Self {
        Self { name: name.into(), shape, contact, motion: None }
    }

    /// The corners `(lower, upper)` of a box, `None` for other shapes.
    pub fn as_box(&self) -> Option<(Vector3<f64>, Vector3<f64>)> {
        match self.shape {
            Shape::Box { lower, upper } => Some((lower, upper)),
            _ => None,
        }
    }

    /// Rigid translation of the obstacle from `t = 0` to `t`.
    pub fn offset(&self, t: f64) -> Result<Vector3<f64>, String> {
        match &self.motion {
            None => Ok(Vector3::zeros()),
            Some(m) => Ok(m.position(t)? - m.position(0.0)?),
        }
    }

    /// Rigid translation from `t = 0` to the limit from before `t` (at a nozzle's change of
    /// layer: the position it leaves).
    pub fn offset_before(&self, t: f64) -> Result<Vector3<f64>, String> {
        match &self.motion {
            None => Ok(Vector3::zeros()),
            Some(m) => Ok(m.position_before(t)? - m.position(0.0)?),
        }
    }

    /// Checks the shape (see [`Shape::validate`]), naming the obstacle.
    pub fn validate(&self, dim: usize) -> Result<(), String> {
        self.shape.validate(dim).map_err(|e| format!("obstacle `{}`: {e}", self.name))
    }
}

impl std::fmt::Debug for RigidObstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RigidObstacle")
            .field("name", &self.name)
            .field("shape", &self.shape)
            .field("contact", &self.contact)
            .field("moving", &self.motion.is_some())
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shapes() -> Vec<Shape> {
        let axis = Vector3::new(1.0, 2.0, 2.0) / 3.0;
        vec![
            Shape::Box { lower: Vector3::new(-1.0, -0.5, 0.0), upper: Vector3::new(1.0, 0.5, 2.0) },
            Shape::HalfSpace { point: Vector3::new(0.1, 0.2, 0.3), normal: Vector3::new(0.0, 0.6, 0.8) },
            Shape::Cylinder {
                base: Vector3::new(0.2, -0.1, 0.0),
                axis,
                length: 1.5,
                inner_radius: 0.0,
                outer_radius: 0.4,
            },
            Shape::Cylinder { base: Vector3::zeros(), axis, length: 1.5, inner_radius: 0.3, outer_radius: 0.5 },
        ]
    }

    /// The outward normal of a face is minus the gradient of its depth, and the projection lies
    /// on the face (depth 0) with `x − p` along the normal: checked by central differences
    /// (step 1e-6 m on depths of order 1: truncation O(1e-12) for the mantles' curvature,
    /// round-off 1e-16/1e-6; tolerance 1e-8) at points near every face of every shape.
    #[test]
    fn normals_are_depth_gradients_and_projections_lie_on_the_faces() {
        let points = [Vector3::new(0.3, 0.1, 0.7), Vector3::new(-0.2, 0.35, 1.1), Vector3::new(0.45, -0.3, 0.2)];
        let eps = 1e-6;
        for shape in shapes() {
            for face in shape.faces(3) {
                for x in &points {
                    let plane = shape.plane(face, x);
                    assert!((plane.normal.norm() - 1.0).abs() < 1e-14, "{shape:?} face {face}: unit normal");
                    for k in 0..3 {
                        let mut e = Vector3::zeros();
                        e[k] = eps;
                        let grad = (shape.depth(face, &(x + e)) - shape.depth(face, &(x - e))) / (2.0 * eps);
                        assert!((grad + plane.normal[k]).abs() < 1e-8, "{shape:?} face {face} at {x:?}: ∂d/∂x_{k}");
                    }
                    assert!(shape.depth(face, &plane.point).abs() < 1e-14, "{shape:?} face {face}: p on the face");
                    let along = (x - plane.point).cross(&plane.normal).norm();
                    assert!(along < 1e-14, "{shape:?} face {face}: x − p along n");
                    assert!(((x - plane.point).dot(&plane.normal) + shape.depth(face, x)).abs() < 1e-14);
                }
            }
        }
    }

    /// Containment and the nearest face on points whose answers follow from the geometry: the
    /// box's centre is nearest its thin (y) faces; a point beyond the half-space's plane is
    /// outside by its distance; the tube holds points of its wall, not of its bore, and a point
    /// in the wall near the bore leaves through the inner mantle.
    #[test]
    fn containment_and_nearest_faces() {
        let s = shapes();
        let centre = Vector3::new(0.0, 0.1, 1.0);
        assert!(s[0].contains(&centre, 3, 0.0));
        assert_eq!(s[0].nearest_face(&centre, 3), FaceHit { face: 3, depth: 0.4 });
        let above = Vector3::new(0.1, 0.2 + 0.6 * 0.25, 0.3 + 0.8 * 0.25);
        let hit = s[1].nearest_face(&above, 3);
        assert!(!s[1].contains(&above, 3, 0.2) && s[1].contains(&above, 3, 0.3));
        assert!((hit.depth + 0.25).abs() < 1e-15);
        let axis = Vector3::new(1.0, 2.0, 2.0) / 3.0;
        let radial = axis.cross(&Vector3::x()).normalize();
        let in_wall = axis * 0.7 + radial * 0.32;
        let in_bore = axis * 0.7 + radial * 0.1;
        assert!(s[3].contains(&in_wall, 3, 0.0) && !s[3].contains(&in_bore, 3, 0.0));
        let hit = s[3].nearest_face(&in_wall, 3);
        assert_eq!(hit.face, 1);
        assert!((hit.depth - 0.02).abs() < 1e-14);
        assert!(s[3].on_face(1, &in_bore, 3, 0.0) && !s[3].on_face(1, &(axis * 1.6 + radial * 0.1), 3, 0.0));
        assert_eq!(s[3].faces(2), vec![0, 1]);
    }

    /// Shapes that are not what they claim are refused with what is wrong.
    #[test]
    fn invalid_shapes_are_refused() {
        let bad_normal = Shape::HalfSpace { point: Vector3::zeros(), normal: Vector3::new(0.0, 1.0, 1.0) };
        assert!(bad_normal.validate(3).unwrap_err().contains("unit vector"));
        let tilted = Shape::HalfSpace { point: Vector3::zeros(), normal: Vector3::new(0.0, 0.6, 0.8) };
        assert!(tilted.validate(2).unwrap_err().contains("no z component"));
        let c = |inner, outer| Shape::Cylinder {
            base: Vector3::zeros(),
            axis: Vector3::z(),
            length: 1.0,
            inner_radius: inner,
            outer_radius: outer,
        };
        assert!(c(0.5, 0.5).validate(3).unwrap_err().contains("0 ≤ inner < outer"));
        assert!(c(0.0, 0.5).validate(2).is_ok());
        let sideways = Shape::Cylinder {
            base: Vector3::zeros(),
            axis: Vector3::x(),
            length: 1.0,
            inner_radius: 0.0,
            outer_radius: 0.5,
        };
        assert!(sideways.validate(2).unwrap_err().contains("along z"));
    }
}
