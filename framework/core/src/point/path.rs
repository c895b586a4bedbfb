//! Deformation-gradient histories `F(t)`, `t ∈ [0, T]`, of the point driver.
//!
//! Every path starts at `F(0) = I`: the point is deposited stress-free at `t = 0`. The analytic
//! paths are sampled at `steps` equal steps `t_n = n T / steps`; a [`PointPath::Table`] is sampled
//! at its own times.

use nalgebra::Matrix3;
use std::f64::consts::PI;
use std::path::Path;

/// Columns of a table file, in order (the header line must list exactly these).
pub const TABLE_HEADER: [&str; 10] = ["time", "F11", "F12", "F13", "F21", "F22", "F23", "F31", "F32", "F33"];

/// A deformation-gradient history. `T` is the duration of the drive.
#[derive(Debug, Clone, PartialEq)]
pub enum PointPath {
    /// Uniaxial strain (the lateral directions are held): `F(t) = diag(λ(t), 1, 1)` with
    /// `λ(t) = stretch^(t/T)`, so the axial log strain `ln λ = (t/T) ln stretch` grows linearly;
    /// `stretch < 1` is compression.
    Uniaxial {
        /// Final stretch `λ(T)` (> 0).
        stretch: f64,
    },
    /// Simple shear: `F(t) = I + γ(t) e1 ⊗ e2` with `γ(t) = rate · t`.
    SimpleShear {
        /// Shear rate `γ̇` in 1/s.
        rate: f64,
    },
    /// Isochoric pure shear: `F(t) = diag(λ(t), 1/λ(t), 1)` with `λ(t) = stretch^(t/T)`.
    PureShear {
        /// Final stretch `λ(T)` (> 0).
        stretch: f64,
    },
    /// Stretch and hold (aging or relaxation at fixed `F`): `F(0) = I`, and
    /// `F(t) = diag(stretch, 1, 1)` for every `t > 0`, so the stretch is reached in the first step
    /// and held for the rest of the drive.
    Hold {
        /// Held stretch (> 0).
        stretch: f64,
    },
    /// Cyclic simple shear: `F(t) = I + γ(t) e1 ⊗ e2` with `γ(t) = amplitude · sin(2π t / period)`.
    Cyclic {
        /// Shear amplitude `γ_max`.
        amplitude: f64,
        /// Period in s (> 0).
        period: f64,
    },
    /// A tabulated history `(t_i, F_i)`: strictly increasing times from `t_0 = 0` with `F_0 = I`
    /// and `det F_i > 0`. `F(t)` interpolates the components linearly between the rows (held
    /// constant outside the table); the driver samples the rows themselves.
    Table(Vec<(f64, Matrix3<f64>)>),
}

impl PointPath {
    /// The path's name on the command line (`uniaxial`, `simple_shear`, ..., `csv`).
    pub fn name(&self) -> &'static str {
        match self {
            Self::Uniaxial { .. } => "uniaxial",
            Self::SimpleShear { .. } => "simple_shear",
            Self::PureShear { .. } => "pure_shear",
            Self::Hold { .. } => "hold",
            Self::Cyclic { .. } => "cyclic",
            Self::Table(_) => "csv",
        }
    }

    /// Checks the path's parameters (stretches and periods `> 0`, everything finite; a table as
    /// described at [`PointPath::Table`]).
    pub fn check(&self) -> Result<(), String> {
        let positive = |name: &str, v: f64| {
            if v > 0.0 && v.is_finite() { Ok(()) } else { Err(format!("{name} = {v} must be a finite number > 0")) }
        };
        let finite =
            |name: &str, v: f64| if v.is_finite() { Ok(()) } else { Err(format!("{name} = {v} must be finite")) };
        match self {
            Self::Uniaxial { stretch } | Self::PureShear { stretch } | Self::Hold { stretch } => {
                positive("stretch", *stretch)
            }
            Self::SimpleShear { rate } => finite("rate", *rate),
            Self::Cyclic { amplitude, period } => {
                finite("amplitude", *amplitude)?;
                positive("period", *period)
            }
            Self::Table(rows) => {
                if rows.len() < 2 {
                    return Err(format!(
                        "a table needs at least two rows (t = 0 and a later time), got {}",
                        rows.len()
                    ));
                }
                for (i, (t, f)) in rows.iter().enumerate() {
                    check_row(i, *t, f, (i > 0).then(|| rows[i - 1].0))?;
                }
                Ok(())
            }
        }
    }

    /// The deformation gradient at time `t` of a drive of duration `duration` (see the variants).
    pub fn gradient(&self, t: f64, duration: f64) -> Matrix3<f64> {
        let diag = |a: f64, b: f64| Matrix3::from_diagonal(&nalgebra::Vector3::new(a, b, 1.0));
        let shear = |g: f64| {
            let mut f = Matrix3::identity();
            f[(0, 1)] = g;
            f
        };
        match self {
            Self::Uniaxial { stretch } => diag(stretch.powf(t / duration), 1.0),
            Self::PureShear { stretch } => {
                let l = stretch.powf(t / duration);
                diag(l, 1.0 / l)
            }
            Self::Hold { stretch } => {
                if t > 0.0 {
                    diag(*stretch, 1.0)
                } else {
                    Matrix3::identity()
                }
            }
            Self::SimpleShear { rate } => shear(rate * t),
            Self::Cyclic { amplitude, period } => shear(amplitude * (2.0 * PI * t / period).sin()),
            Self::Table(rows) => {
                let i = rows.partition_point(|(ti, _)| *ti <= t);
                match i {
                    0 => rows.first().map_or_else(Matrix3::identity, |r| r.1),
                    i if i == rows.len() => rows[i - 1].1,
                    i => {
                        let ((t0, f0), (t1, f1)) = (&rows[i - 1], &rows[i]);
                        let s = (t - t0) / (t1 - t0);
                        f0 * (1.0 - s) + f1 * s
                    }
                }
            }
        }
    }

    /// The sampled times `t_0 = 0, ..., t_steps = duration` (equal steps); for a table, its own
    /// times (`duration` and `steps` are not used).
    pub fn times(&self, duration: f64, steps: usize) -> Vec<f64> {
        match self {
            Self::Table(rows) => rows.iter().map(|(t, _)| *t).collect(),
            _ => (0..=steps).map(|n| if n == steps { duration } else { duration * n as f64 / steps as f64 }).collect(),
        }
    }

    /// Reads a table file (see [`PointPath::parse_table`]).
    pub fn read_table(path: &Path) -> Result<Self, String> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| format!("{file}: cannot read: {e}"))?;
        Self::parse_table(&text, &file)
    }

    /// Parses a table: a header line `time,F11,F12,F13,F21,F22,F23,F31,F32,F33`, then one row per
    /// time (blank lines are skipped). Errors read `FILE:LINE: what is wrong`.
    pub fn parse_table(text: &str, file: &str) -> Result<Self, String> {
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())).filter(|(_, l)| !l.is_empty());
        let (line, header) = lines.next().ok_or_else(|| format!("{file}: empty; expected the header line"))?;
        let columns: Vec<&str> = header.split(',').map(str::trim).collect();
        if columns != TABLE_HEADER {
            return Err(format!("{file}:{line}: the header must be `{}`, got `{header}`", TABLE_HEADER.join(",")));
        }
        let mut rows: Vec<(f64, Matrix3<f64>)> = Vec::new();
        for (line, text) in lines {
            let cells: Vec<&str> = text.split(',').map(str::trim).collect();
            if cells.len() != TABLE_HEADER.len() {
                return Err(format!(
                    "{file}:{line}: expected {} columns ({}), got {}",
                    TABLE_HEADER.len(),
                    TABLE_HEADER.join(","),
                    cells.len()
                ));
            }
            let mut v = [0.0; 10];
            for (k, cell) in cells.iter().enumerate() {
                v[k] = cell.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| {
                    format!("{file}:{line}: column `{}`: `{cell}` is not a finite number", TABLE_HEADER[k])
                })?;
            }
            let f = Matrix3::from_row_slice(&v[1..]);
            check_row(rows.len(), v[0], &f, rows.last().map(|r| r.0)).map_err(|e| format!("{file}:{line}: {e}"))?;
            rows.push((v[0], f));
        }
        if rows.len() < 2 {
            return Err(format!("{file}: needs at least two rows (t = 0 and a later time), got {}", rows.len()));
        }
        Ok(Self::Table(rows))
    }
}

/// Checks row `i` of a table with time `t` and gradient `f`, after a row at time `previous`.
fn check_row(i: usize, t: f64, f: &Matrix3<f64>, previous: Option<f64>) -> Result<(), String> {
    if !t.is_finite() || f.iter().any(|x| !x.is_finite()) {
        return Err(format!("row {i}: non-finite time or gradient"));
    }
    match previous {
        None if t != 0.0 => return Err(format!("the first time must be 0 (the point is deposited at t = 0), got {t}")),
        None if (f - Matrix3::identity()).amax() > 1e-12 => {
            return Err(format!("F at t = 0 must be the identity (the point is deposited stress-free), got {f}"));
        }
        Some(p) if t <= p => {
            return Err(format!("time {t} is not greater than the previous time {p} (times must increase strictly)"));
        }
        _ => {}
    }
    let det = f.determinant();
    if det <= 0.0 {
        return Err(format!("det F = {det:e} at t = {t} must be > 0"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Matrix3<f64>, b: &Matrix3<f64>) -> bool {
        (a - b).amax() <= 1e-14 * (1.0 + b.amax())
    }

    #[test]
    fn analytic_paths_start_at_identity_and_end_at_the_stated_value() {
        let t = 2.5;
        let d = |a: f64, b: f64| Matrix3::from_diagonal(&nalgebra::Vector3::new(a, b, 1.0));
        let sh = |g: f64| Matrix3::new(1.0, g, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        let cases = [
            (PointPath::Uniaxial { stretch: 1.1 }, d(1.1, 1.0)),
            (PointPath::Uniaxial { stretch: 0.8 }, d(0.8, 1.0)),
            (PointPath::SimpleShear { rate: 0.2 }, sh(0.2 * t)),
            (PointPath::PureShear { stretch: 1.3 }, d(1.3, 1.0 / 1.3)),
            (PointPath::Hold { stretch: 0.9 }, d(0.9, 1.0)),
            (PointPath::Cyclic { amplitude: 0.05, period: 2.0 }, sh(0.05 * (2.0 * PI * t / 2.0).sin())),
        ];
        for (path, end) in &cases {
            path.check().unwrap();
            assert_eq!(path.gradient(0.0, t), Matrix3::identity(), "{path:?}");
            assert!(close(&path.gradient(t, t), end), "{path:?}: {}", path.gradient(t, t));
            let times = path.times(t, 4);
            assert_eq!(times, vec![0.0, 0.625, 1.25, 1.875, 2.5]);
        }
        // Log-linear stretch: half-way, λ = √stretch; hold reaches the stretch in the first step.
        assert!((PointPath::Uniaxial { stretch: 1.21 }.gradient(0.5, 1.0)[(0, 0)] - 1.1).abs() < 1e-15);
        assert_eq!(PointPath::Hold { stretch: 0.9 }.gradient(0.1, 1.0), d(0.9, 1.0));
        // Pure shear is isochoric.
        assert!((PointPath::PureShear { stretch: 1.7 }.gradient(0.3, 1.0).determinant() - 1.0).abs() < 1e-15);
        // A quarter period of the cycle is the amplitude.
        let c = PointPath::Cyclic { amplitude: 0.05, period: 2.0 };
        assert!((c.gradient(0.5, 10.0)[(0, 1)] - 0.05).abs() < 1e-15);
        assert!(PointPath::Uniaxial { stretch: 0.0 }.check().is_err());
        assert!(PointPath::Cyclic { amplitude: 1.0, period: -1.0 }.check().is_err());
    }

    const HEADER: &str = "time,F11,F12,F13,F21,F22,F23,F31,F32,F33\n";

    #[test]
    fn table_parses_and_interpolates() {
        let text = format!("{HEADER}0,1,0,0,0,1,0,0,0,1\n\n1, 1.2,0.1,0, 0,1,0, 0,0,1\n3,1.4,0.3,0,0,1,0,0,0,1\n");
        let path = PointPath::parse_table(&text, "t.csv").unwrap();
        path.check().unwrap();
        assert_eq!(path.times(99.0, 7), vec![0.0, 1.0, 3.0]);
        assert_eq!(path.gradient(0.0, 3.0), Matrix3::identity());
        let end = Matrix3::new(1.4, 0.3, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        assert_eq!(path.gradient(3.0, 3.0), end);
        assert!((path.gradient(2.0, 3.0)[(0, 1)] - 0.2).abs() < 1e-15);
        assert_eq!(path.gradient(5.0, 3.0), end);
    }

    #[test]
    fn table_errors_name_file_line_and_problem() {
        let id = "0,1,0,0,0,1,0,0,0,1\n";
        let cases = [
            (String::new(), "t.csv: empty"),
            ("time,F11\n".to_string(), "t.csv:1: the header must be"),
            (format!("{HEADER}{id}"), "at least two rows"),
            (format!("{HEADER}{id}1,1,0,0\n"), "t.csv:3: expected 10 columns"),
            (format!("{HEADER}{id}1,1,x,0,0,1,0,0,0,1\n"), "t.csv:3: column `F12`: `x` is not a finite number"),
            (format!("{HEADER}0.5,1,0,0,0,1,0,0,0,1\n"), "t.csv:2: the first time must be 0"),
            (format!("{HEADER}0,1.1,0,0,0,1,0,0,0,1\n"), "t.csv:2: F at t = 0 must be the identity"),
            (format!("{HEADER}{id}2,1,0,0,0,1,0,0,0,1\n1,1,0,0,0,1,0,0,0,1\n"), "t.csv:4: time 1 is not greater"),
            (format!("{HEADER}{id}1,1,0,0,0,1,0,0,0,1\n1,1,0,0,0,1,0,0,0,1\n"), "t.csv:4: time 1 is not greater"),
            (format!("{HEADER}{id}1,-1,0,0,0,1,0,0,0,1\n"), "t.csv:3: det F"),
        ];
        for (text, expected) in &cases {
            let e = PointPath::parse_table(text, "t.csv").unwrap_err();
            assert!(e.contains(expected), "{text:?}: got {e:?}, expected {expected:?}");
        }
        let e = PointPath::read_table(Path::new("/nonexistent/strata/t.csv")).unwrap_err();
        assert!(e.contains("/nonexistent/strata/t.csv: cannot read"), "{e}");
    }
}
