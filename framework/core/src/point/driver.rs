//! Driving one stress point along a [`PointPath`] and writing the records as CSV.

use super::PointPath;
use crate::output::write_atomic;
use crate::plugin::{MaterialModel, Moduli, PointResponse, StateField, StressPointInput};
use crate::tensor::{Tangent6, von_mises};
use nalgebra::Matrix3;
use std::fmt::Write as _;
use std::io;
use std::path::Path;

/// The state of the point at one sampled time.
#[derive(Debug, Clone, PartialEq)]
pub struct PointRecord {
    /// Time `t_n` = age of the point, s.
    pub time: f64,
    /// Deformation gradient `F(t_n)`.
    pub deformation_gradient: Matrix3<f64>,
    /// Kirchhoff stress `τ`, Pa.
    pub kirchhoff_stress: Matrix3<f64>,
    /// Cauchy stress `σ = τ / det F`, Pa.
    pub cauchy_stress: Matrix3<f64>,
    /// Von Mises equivalent of `σ`, Pa.
    pub von_mises: f64,
    /// The committed state fields of the law, concatenated (see [`write_csv`]).
    pub state: Vec<f64>,
}

/// Drives one fresh stress point of `model` along `path` over `[0, duration]` in `steps` equal
/// steps (a table path uses its own times and ignores both).
///
/// The point is deposited stress-free at `t = 0`, so its age is the time. Step `n → n+1` hands
/// the law `f = F(t_{n+1}) F(t_n)^{-1}`, `Δt = t_{n+1} - t_n`, `age_n = t_n`, `age = t_{n+1}`
/// (no tangent) and commits the new state. The records start with `t = 0` (the law's response
/// to `f = I`, `Δt = 0` from its initial state), so there are `steps + 1` of them. A material
/// failure stops the drive with an error naming the time and the law's reason.
pub fn drive(
    model: &dyn MaterialModel,
    path: &PointPath,
    duration: f64,
    steps: usize,
) -> Result<Vec<PointRecord>, String> {
    path.check()?;
    if !matches!(path, PointPath::Table(_)) {
        if !(duration > 0.0 && duration.is_finite()) {
            return Err(format!("the duration {duration} must be a finite number > 0 (s)"));
        }
        if steps == 0 {
            return Err("the number of steps must be >= 1".into());
        }
    }
    let times = path.times(duration, steps);
    let horizon = *times.last().expect("a path has at least two times");
    let mut block = model.new_block(1);
    let n_state: usize = block.state_fields().iter().map(|f| f.components).sum();
    let mut out = [PointResponse {
        kirchhoff_stress: Matrix3::zeros(),
        tangent: Tangent6::zeros(),
        moduli: Moduli { bulk: 0.0, shear: 0.0 },
    }];
    let mut records = Vec::with_capacity(times.len());
    let mut record = |time: f64, f: &Matrix3<f64>, tau: &Matrix3<f64>, block: &dyn crate::plugin::MaterialBlock| {
        if tau.iter().any(|x| !x.is_finite()) {
            return Err(format!("material failure at t = {time:e} s: the law returned a non-finite stress {tau}"));
        }
        let sigma = tau / f.determinant();
        let mut state = vec![0.0; n_state];
        block.write_state(0, &mut state);
        records.push(PointRecord {
            time,
            deformation_gradient: *f,
            kirchhoff_stress: *tau,
            cauchy_stress: sigma,
            von_mises: von_mises(&sigma),
            state,
        });
        Ok(())
    };

    let mut f_n = path.gradient(times[0], horizon);
    let start =
        StressPointInput { incremental_deformation_gradient: Matrix3::identity(), dt: 0.0, age_n: 0.0, age: 0.0 };
    block
        .update_all(&[start], false, &mut out)
        .map_err(|(_, e)| format!("material failure at t = 0 s (initial state): {}", e.reason))?;
    record(times[0], &f_n, &out[0].kirchhoff_stress, &*block)?;
    for w in times.windows(2) {
        let (t_n, t) = (w[0], w[1]);
        let f_next = path.gradient(t, horizon);
        let inverse = f_n.try_inverse().ok_or_else(|| format!("F(t = {t_n:e} s) is singular: {f_n}"))?;
        let input =
            StressPointInput { incremental_deformation_gradient: f_next * inverse, dt: t - t_n, age_n: t_n, age: t };
        block
            .update_all(&[input], false, &mut out)
            .map_err(|(_, e)| format!("material failure at t = {t:e} s (step from t = {t_n:e} s): {}", e.reason))?;
        block.commit();
        record(t, &f_next, &out[0].kirchhoff_stress, &*block)?;
        f_n = f_next;
    }
    Ok(records)
}

/// The CSV header of [`write_csv`]: `time`, `F11..F33`, `cauchy_11..cauchy_33`,
/// `kirchhoff_11..kirchhoff_33` (row-major), `von_mises`, then one column per state-field
/// component (`name` for a scalar field, `name_1..name_k` otherwise).
pub fn csv_header(fields: &[StateField]) -> Vec<String> {
    let ij = |prefix: &str| -> Vec<String> {
        (1..=3).flat_map(|i| (1..=3).map(move |j| (i, j))).map(|(i, j)| format!("{prefix}{i}{j}")).collect()
    };
    let mut h = vec!["time".to_string()];
    h.extend(ij("F"));
    h.extend(ij("cauchy_"));
    h.extend(ij("kirchhoff_"));
    h.push("von_mises".into());
    for f in fields {
        if f.components == 1 {
            h.push(f.name.to_string());
        } else {
            h.extend((1..=f.components).map(|k| format!("{}_{k}", f.name)));
        }
    }
    h
}

/// Writes `records` to `path` atomically, one row per record, every number at full precision
/// (`{:e}`, which round-trips); columns as in [`csv_header`].
pub fn write_csv(records: &[PointRecord], fields: &[StateField], path: &Path) -> io::Result<()> {
    let n_state: usize = fields.iter().map(|f| f.components).sum();
    let mut text = csv_header(fields).join(",");
    text.push('\n');
    for r in records {
        if r.state.len() != n_state {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("a record at t = {:e} has {} state values, the fields need {n_state}", r.time, r.state.len()),
            ));
        }
        let _ = write!(text, "{:e}", r.time);
        for m in [&r.deformation_gradient, &r.cauchy_stress, &r.kirchhoff_stress] {
            for i in 0..3 {
                for j in 0..3 {
                    let _ = write!(text, ",{:e}", m[(i, j)]);
                }
            }
        }
        let _ = write!(text, ",{:e}", r.von_mises);
        for v in &r.state {
            let _ = write!(text, ",{v:e}");
        }
        text.push('\n');
    }
    write_atomic(path, text.as_bytes())
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::plugin::{MaterialFailure, MaterialLaw, NamedLaw, StressUpdate};
    use std::sync::Arc;

    /// A small-strain-like test law `τ = μ (F Fᵀ - I)`, whose state accumulates
    /// `F_{n+1} = f F_n` (so the composition of the increments is visible), counts the committed
    /// updates and records the age; fails once the age exceeds `fail_after`.
    pub(crate) struct TestLaw {
        pub(crate) mu: f64,
        pub(crate) fail_after: f64,
    }

    const FIELDS: &[StateField] = &[
        StateField { name: "F_acc", components: 9 },
        StateField { name: "updates", components: 1 },
        StateField { name: "age", components: 1 },
    ];

    impl MaterialLaw for TestLaw {
        type State = (Matrix3<f64>, f64, f64);
        fn initial_state(&self) -> Self::State {
            (Matrix3::identity(), 0.0, 0.0)
        }
        fn update(
            &self,
            input: &StressPointInput,
            committed: &Self::State,
            _want_tangent: bool,
        ) -> Result<StressUpdate<Self::State>, MaterialFailure> {
            if input.age > self.fail_after {
                return Err(MaterialFailure { reason: "too old".into() });
            }
            let f = input.incremental_deformation_gradient * committed.0;
            let tau = (f * f.transpose() - Matrix3::identity()) * self.mu;
            let updates = committed.1 + if input.dt > 0.0 { 1.0 } else { 0.0 };
            Ok(StressUpdate { kirchhoff_stress: tau, tangent: None, state: (f, updates, input.age) })
        }
        fn moduli(&self, _state: &Self::State, _age: f64) -> Moduli {
            Moduli { bulk: self.mu, shear: self.mu }
        }
        fn density(&self) -> f64 {
            1.0
        }
        fn state_fields(&self) -> &'static [StateField] {
            FIELDS
        }
        fn write_state(&self, state: &Self::State, out: &mut [f64]) {
            for i in 0..3 {
                for j in 0..3 {
                    out[3 * i + j] = state.0[(i, j)];
                }
            }
            out[9] = state.1;
            out[10] = state.2;
        }
    }

    fn model(fail_after: f64) -> NamedLaw<TestLaw> {
        NamedLaw { name: "test_law".into(), law: Arc::new(TestLaw { mu: 3.0e4, fail_after }) }
    }

    #[test]
    fn records_the_law_evaluated_at_f_of_t() {
        let m = model(f64::MAX);
        let paths = [
            PointPath::Uniaxial { stretch: 1.1 },
            PointPath::Uniaxial { stretch: 0.7 },
            PointPath::SimpleShear { rate: 0.3 },
            PointPath::PureShear { stretch: 1.2 },
            PointPath::Hold { stretch: 0.95 },
            PointPath::Cyclic { amplitude: 0.1, period: 0.7 },
        ];
        for path in &paths {
            let records = drive(&m, path, 2.0, 10).unwrap();
            assert_eq!(records.len(), 11, "{path:?}");
            for (n, r) in records.iter().enumerate() {
                assert_eq!(r.time, path.times(2.0, 10)[n]);
                let f = path.gradient(r.time, 2.0);
                assert_eq!(r.deformation_gradient, f);
                // The product of the increments is F(t_n).
                let acc = Matrix3::from_row_slice(&r.state[..9]);
                assert!((acc - f).amax() <= 1e-12, "{path:?} t = {}: {acc} vs {f}", r.time);
                let tau = (f * f.transpose() - Matrix3::identity()) * 3.0e4;
                assert!((r.kirchhoff_stress - tau).amax() <= 1e-12 * 3.0e4, "{path:?} t = {}", r.time);
                let sigma = tau / f.determinant();
                assert!((r.cauchy_stress - sigma).amax() <= 1e-12 * 3.0e4);
                assert!((r.von_mises - von_mises(&sigma)).abs() <= 1e-12 * 3.0e4);
                // Committed once per step; age = time.
                assert_eq!(r.state[9], n as f64);
                assert_eq!(r.state[10], r.time);
            }
        }
        let last = drive(&m, &PointPath::Uniaxial { stretch: 1.1 }, 2.0, 10).unwrap().pop().unwrap();
        assert!((last.deformation_gradient[(0, 0)] - 1.1).abs() < 1e-15);
    }

    #[test]
    fn drives_a_table_at_its_own_times() {
        let text = "time,F11,F12,F13,F21,F22,F23,F31,F32,F33\n0,1,0,0,0,1,0,0,0,1\n0.5,1.1,0.2,0,0,1,0,0,0,0.9\n\
                    2,0.9,-0.1,0,0.05,1.1,0,0,0,1\n";
        let path = PointPath::parse_table(text, "t.csv").unwrap();
        let records = drive(&model(f64::MAX), &path, -1.0, 0).unwrap();
        assert_eq!(records.iter().map(|r| r.time).collect::<Vec<_>>(), vec![0.0, 0.5, 2.0]);
        let f = Matrix3::new(0.9, -0.1, 0.0, 0.05, 1.1, 0.0, 0.0, 0.0, 1.0);
        assert!((Matrix3::from_row_slice(&records[2].state[..9]) - f).amax() <= 1e-12);
    }

    #[test]
    fn a_material_failure_names_the_time_and_the_reason() {
        let e = drive(&model(0.35), &PointPath::SimpleShear { rate: 1.0 }, 1.0, 10).unwrap_err();
        assert!(e.contains("t = 4e-1 s") && e.contains("too old"), "{e}");
        assert!(drive(&model(1.0), &PointPath::SimpleShear { rate: 1.0 }, 0.0, 10).is_err());
        assert!(drive(&model(1.0), &PointPath::SimpleShear { rate: 1.0 }, 1.0, 0).is_err());
    }

    #[test]
    fn writes_the_csv_header_and_full_precision_rows() {
        let m = model(f64::MAX);
        let records = drive(&m, &PointPath::SimpleShear { rate: 0.1 }, 1.0, 3).unwrap();
        let dir = std::env::temp_dir().join(format!("strata_point_driver_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("point.csv");
        write_csv(&records, FIELDS, &file).unwrap();
        let text = std::fs::read_to_string(&file).unwrap();
        let mut lines = text.lines();
        let header = lines.next().unwrap();
        let expected = "time,F11,F12,F13,F21,F22,F23,F31,F32,F33,\
            cauchy_11,cauchy_12,cauchy_13,cauchy_21,cauchy_22,cauchy_23,cauchy_31,cauchy_32,cauchy_33,\
            kirchhoff_11,kirchhoff_12,kirchhoff_13,kirchhoff_21,kirchhoff_22,kirchhoff_23,kirchhoff_31,\
            kirchhoff_32,kirchhoff_33,von_mises,\
            F_acc_1,F_acc_2,F_acc_3,F_acc_4,F_acc_5,F_acc_6,F_acc_7,F_acc_8,F_acc_9,updates,age";
        assert_eq!(header, expected);
        let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|c| c.parse::<f64>().unwrap()).collect()).collect();
        assert_eq!(rows.len(), 4);
        for (row, r) in rows.iter().zip(&records) {
            assert_eq!(row.len(), 40);
            assert_eq!(row[0], r.time);
            assert_eq!(row[2], r.deformation_gradient[(0, 1)]);
            assert_eq!(row[11], r.cauchy_stress[(0, 1)]);
            assert_eq!(row[20], r.kirchhoff_stress[(0, 1)]);
            assert_eq!(row[28], r.von_mises);
            assert_eq!(&row[29..], r.state.as_slice());
        }
        assert!(write_csv(&records, &FIELDS[..1], &file).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
