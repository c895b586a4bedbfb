//! One piece of a nozzle path: a straight line, a circular arc in a horizontal plane, or a dwell,
//! each traversed at constant speed.

use nalgebra::Vector3;

/// One piece of a nozzle path. Local time `τ ∈ [0, T]` runs from the start of the segment; `T` is
/// its [`duration`](Segment::duration).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Segment {
    /// Straight move at constant speed: `x(τ) = from + (to − from) τ/T`, `T = |to − from| / speed`.
    /// The move may be inclined; it must not be vertical where horizontal tangents are needed
    /// ([`NozzlePath::stations`](super::NozzlePath::stations)).
    Line {
        /// Start point, m.
        from: Vector3<f64>,
        /// End point, m.
        to: Vector3<f64>,
        /// Nozzle speed, m/s (> 0).
        speed: f64,
    },
    /// Circular arc in the horizontal plane `z = center.z`, at constant speed:
    /// `x(τ) = center + r (cos θ, sin θ, 0)`, `θ(τ) = start_angle + sweep τ/T`, `T = r |sweep| / speed`.
    Arc {
        /// Centre; its z is the height of the arc, m.
        center: Vector3<f64>,
        /// Radius, m (> 0).
        radius: f64,
        /// Angle of the start point from the +x axis, rad.
        start_angle: f64,
        /// Signed swept angle, rad: positive is counter-clockwise seen from +z.
        sweep: f64,
        /// Nozzle speed, m/s (> 0).
        speed: f64,
    },
    /// Pause: the nozzle rests where it is for `duration` s (a time gap).
    Dwell {
        /// Length of the pause, s (> 0).
        duration: f64,
    },
}

impl Segment {
    /// `line`, `arc` or `dwell`, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Line { .. } => "line",
            Self::Arc { .. } => "arc",
            Self::Dwell { .. } => "dwell",
        }
    }

    /// Whether the nozzle moves along this segment (a line or an arc).
    pub fn is_motion(&self) -> bool {
        !matches!(self, Self::Dwell { .. })
    }

    /// Path length: `|to − from|` for a line, `r |sweep|` for an arc, 0 for a dwell.
    pub fn length(&self) -> f64 {
        match *self {
            Self::Line { from, to, .. } => (to - from).norm(),
            Self::Arc { radius, sweep, .. } => radius * sweep.abs(),
            Self::Dwell { .. } => 0.0,
        }
    }

    /// Nozzle speed, m/s (0 for a dwell).
    pub fn speed(&self) -> f64 {
        match *self {
            Self::Line { speed, .. } | Self::Arc { speed, .. } => speed,
            Self::Dwell { .. } => 0.0,
        }
    }

    /// Time to traverse the segment: `length / speed`, or the dwell's duration.
    pub fn duration(&self) -> f64 {
        match *self {
            Self::Dwell { duration } => duration,
            _ => self.length() / self.speed(),
        }
    }

    /// Angle `θ(τ) = start_angle + sweep τ/T` of an arc (`τ` clamped to `[0, T]`); `None` otherwise.
    fn angle_at(&self, tau: f64) -> Option<f64> {
        match *self {
            Self::Arc { start_angle, sweep, .. } => {
                let fraction = (tau / self.duration()).clamp(0.0, 1.0);
                Some(if fraction == 1.0 { start_angle + sweep } else { start_angle + sweep * fraction })
            }
            _ => None,
        }
    }

    /// Position at local time `τ` (clamped to `[0, T]`); `None` for a dwell, which has no position
    /// of its own.
    pub fn position_at(&self, tau: f64) -> Option<Vector3<f64>> {
        match *self {
            Self::Line { from, to, .. } => {
                let fraction = (tau / self.duration()).clamp(0.0, 1.0);
                Some(if fraction == 1.0 { to } else { from + (to - from) * fraction })
            }
            Self::Arc { center, radius, .. } => {
                let theta = self.angle_at(tau)?;
                Some(center + Vector3::new(radius * theta.cos(), radius * theta.sin(), 0.0))
            }
            Self::Dwell { .. } => None,
        }
    }

    /// Start point (`None` for a dwell).
    pub fn start(&self) -> Option<Vector3<f64>> {
        self.position_at(0.0)
    }

    /// End point (`None` for a dwell).
    pub fn end(&self) -> Option<Vector3<f64>> {
        self.position_at(self.duration())
    }

    /// Velocity at local time `τ`: `(to − from)/T` on a line, `r ω (−sin θ, cos θ, 0)` with
    /// `ω = sweep/T` on an arc, zero during a dwell.
    pub fn velocity_at(&self, tau: f64) -> Vector3<f64> {
        match *self {
            Self::Line { from, to, .. } => (to - from) / self.duration(),
            Self::Arc { radius, sweep, .. } => {
                let theta = self.angle_at(tau).unwrap_or(0.0);
                let omega = sweep / self.duration();
                Vector3::new(-theta.sin(), theta.cos(), 0.0) * (radius * omega)
            }
            Self::Dwell { .. } => Vector3::zeros(),
        }
    }

    /// Unit horizontal tangent at local time `τ`: the direction of motion with its z component
    /// dropped, normalised. `None` for a dwell and for a line whose horizontal extent is below
    /// `1e-9` of its length (vertical: no horizontal direction).
    pub fn horizontal_tangent(&self, tau: f64) -> Option<Vector3<f64>> {
        match *self {
            Self::Line { from, to, .. } => {
                let d = to - from;
                let h = Vector3::new(d.x, d.y, 0.0);
                (h.norm() > 1e-9 * d.norm()).then(|| h.normalize())
            }
            Self::Arc { sweep, .. } => {
                let theta = self.angle_at(tau)?;
                Some(Vector3::new(-theta.sin(), theta.cos(), 0.0) * sweep.signum())
            }
            Self::Dwell { .. } => None,
        }
    }

    /// The segment moved by `offset` (a dwell is unchanged).
    pub fn translated(&self, offset: Vector3<f64>) -> Self {
        match *self {
            Self::Line { from, to, speed } => Self::Line { from: from + offset, to: to + offset, speed },
            Self::Arc { center, radius, start_angle, sweep, speed } => {
                Self::Arc { center: center + offset, radius, start_angle, sweep, speed }
            }
            dwell @ Self::Dwell { .. } => dwell,
        }
    }

    /// Checks the numbers: all finite; speed > 0; a line of non-zero length; an arc of radius > 0
    /// and non-zero sweep; a dwell of duration > 0; and a finite, positive traversal time. The
    /// message names the offending value and what is allowed.
    pub fn validate(&self) -> Result<(), String> {
        let finite = |name: &str, v: f64| {
            if v.is_finite() { Ok(()) } else { Err(format!("{name} = {v}, expected a finite number")) }
        };
        let point = |name: &str, p: &Vector3<f64>| {
            if p.iter().all(|c| c.is_finite()) {
                Ok(())
            } else {
                Err(format!("{name} = {}, expected finite coordinates", show_point(p)))
            }
        };
        let positive = |name: &str, unit: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} = {v} {unit}, expected a finite {name} > 0"))
            }
        };
        match self {
            Self::Line { from, to, speed } => {
                point("from", from)?;
                point("to", to)?;
                positive("speed", "m/s", *speed)?;
                if from == to {
                    return Err(format!(
                        "zero length: from = to = {}, expected two different points",
                        show_point(from)
                    ));
                }
            }
            Self::Arc { center, radius, start_angle, sweep, speed } => {
                point("center", center)?;
                positive("radius", "m", *radius)?;
                finite("start_angle", *start_angle)?;
                finite("sweep", *sweep)?;
                positive("speed", "m/s", *speed)?;
                if *sweep == 0.0 {
                    return Err("sweep = 0 rad: zero length, expected a non-zero signed angle".into());
                }
            }
            Self::Dwell { duration } => positive("duration", "s", *duration)?,
        }
        let t = self.duration();
        if !(t.is_finite() && t > 0.0) {
            return Err(format!(
                "traversal time length/speed = {t} s (length {} m, speed {} m/s), expected a finite time > 0",
                self.length(),
                self.speed()
            ));
        }
        Ok(())
    }
}

/// `(x, y, z)` for messages.
pub(crate) fn show_point(p: &Vector3<f64>) -> String {
    format!("({}, {}, {})", p.x, p.y, p.z)
}
