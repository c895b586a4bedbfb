//! Free longitudinal vibration of an elastic bar with α-Bossak.
//!
//! A bar of length `L` fixed at `x = 0` (ν = 0, so the motion is exactly one-dimensional) starts
//! stress-free with the velocity of its fundamental mode, `v(x) = V sin(πx/2L)`. Closed form:
//! `ω = (π/2L) √(E/ρ)`, period `T = 2π/ω`, tip displacement `(V/ω) sin ωt`.
//!
//! Checks: the measured period (from zero crossings of the tip displacement) is within 1 % of
//! `T`; the amplitude decay over the run equals the one the chosen α predicts, `ρ_B^n` with `ρ_B`
//! the spectral radius of the Bossak amplification matrix for `Ω = ω Δt` (derived here
//! independently from the scheme's defining equations, not from the integrator's code).

use nalgebra::{Complex, Matrix3, Vector3};
use std::f64::consts::PI;
use strata::engine::{RunControl, run};
use strata::mesh::rectangle_mesh;
use strata::model::{Amplitude, Model, Prescribed};
use strata_tests::{dynamic, elastic};

const L: f64 = 1.0;
const E: f64 = 1.0e4;
const RHO: f64 = 1.0;
const V: f64 = 1.0e-3;

/// Amplification matrix of α-Bossak for `ü + ω² u = 0` on `(u, Δt v, Δt² a)`, from
/// `(1-α) a' + α a + ω² u' = 0`, `u' = u + Δt v + Δt² ((½-β) a + β a')`,
/// `v' = v + Δt ((1-γ) a + γ a')`. Returns the complex eigenvalue of the oscillating pair.
fn bossak_eigenvalue(alpha: f64, omega_dt: f64) -> Complex<f64> {
    let beta = (1.0 - alpha).powi(2) / 4.0;
    let gamma = 0.5 - alpha;
    let w2 = omega_dt * omega_dt;
    // Solve for a' (scaled): (1-α) a' + α a + w2 (u + v + (½-β) a + β a') = 0.
    let denom = 1.0 - alpha + w2 * beta;
    let a_row = [-w2 / denom, -w2 / denom, -(alpha + w2 * (0.5 - beta)) / denom];
    let mut m = Matrix3::zeros();
    for j in 0..3 {
        let unit = [(j == 0) as i32 as f64, (j == 1) as i32 as f64, (j == 2) as i32 as f64];
        let a_new = a_row[j];
        m[(0, j)] = unit[0] + unit[1] + (0.5 - beta) * unit[2] + beta * a_new;
        m[(1, j)] = unit[1] + (1.0 - gamma) * unit[2] + gamma * a_new;
        m[(2, j)] = a_new;
    }
    m.complex_eigenvalues().iter().copied().max_by(|a, b| a.im.abs().total_cmp(&b.im.abs())).expect("3 eigenvalues")
}

/// Tip displacement and velocity over `periods` periods at `steps_per_period` steps.
struct Run {
    omega: f64,
    dt: f64,
    history: Vec<(f64, f64, f64)>,
}

fn vibrate(alpha: f64, steps_per_period: f64, periods: f64) -> Run {
    let n = 40;
    let mesh = rectangle_mesh([0.0, 0.0], [L, 0.05], [n, 1]);
    // ν = 0: K = E/3, G = E/2.
    let mut model = Model::new(mesh, elastic(E / 3.0, E / 2.0, RHO));
    let zero = || Prescribed::Displacement { value: 0.0, amplitude: Amplitude::constant() };
    model.prescribe("left", 0, zero()).unwrap();
    model.prescribe("bottom", 1, zero()).unwrap();
    let omega = PI / (2.0 * L) * (E / RHO).sqrt();
    let dt = 2.0 * PI / omega / steps_per_period;
    let mut sim = dynamic(model, alpha);
    for (node, x) in sim.initial_positions.clone().iter().enumerate() {
        sim.velocity[node * 2] = V * (PI * x.x / (2.0 * L)).sin();
    }
    let tip = (0..sim.initial_positions.len())
        .find(|&i| (sim.initial_positions[i] - Vector3::new(L, 0.0, 0.0)).norm() < 1e-12)
        .expect("tip node");
    let mut history = vec![(0.0, 0.0, V)];
    for _ in 0..(periods * steps_per_period).round() as usize {
        let end_time = sim.time + dt;
        run(&mut sim, RunControl { end_time, dt }, &mut ()).unwrap();
        history.push((sim.time, sim.displacement[tip].x, sim.velocity[tip * 2]));
    }
    Run { omega, dt, history }
}

/// Mean spacing of the downward zero crossings of the tip displacement (linear interpolation).
fn measured_period(run: &Run) -> f64 {
    let h = &run.history;
    let crossings: Vec<f64> = h
        .windows(2)
        .filter(|w| w[0].1 > 0.0 && w[1].1 <= 0.0)
        .map(|w| w[0].0 + (w[1].0 - w[0].0) * w[0].1 / (w[0].1 - w[1].1))
        .collect();
    (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64
}

/// Modal amplitude `√(u² + (v/ω)²)` of the tip averaged over steps `range`.
fn mean_amplitude(run: &Run, range: std::ops::Range<usize>) -> f64 {
    let n = range.len() as f64;
    range.map(|i| (run.history[i].1.powi(2) + (run.history[i].2 / run.omega).powi(2)).sqrt()).sum::<f64>() / n
}

/// The period is within 1 % of the closed form at 40 steps per period (the scheme's own
/// elongation there is 0.2–0.4 %, and the measured period agrees with the Bossak prediction to
/// 0.05 %).
#[test]
fn period_matches_closed_form() {
    for alpha in [0.0, -0.1, -0.3] {
        let r = vibrate(alpha, 40.0, 4.0);
        let period = 2.0 * PI / r.omega;
        let measured = measured_period(&r) / period;
        let lambda = bossak_eigenvalue(alpha, r.omega * r.dt);
        let predicted = 2.0 * PI * r.dt / lambda.arg().abs() / period;
        eprintln!("alpha {alpha}: period/T = {measured:.5} (Bossak predicts {predicted:.5})");
        assert!((measured - 1.0).abs() < 0.01, "alpha {alpha}: period ratio {measured}");
        // 5e-4: the spatial discretisation (40 cells, (kh)²/24 ≈ 6e-5) and the crossing
        // interpolation; a wrong β or γ shifts the period by more than 1e-3 here.
        assert!((measured - predicted).abs() < 5e-4, "alpha {alpha}: period {measured} vs Bossak {predicted}");
    }
}

/// At 10 steps per period the numerical damping of α-Bossak is large enough to measure: the
/// amplitude after 5 periods matches `|λ|^n` of the amplification matrix for α = -0.1 and -0.3,
/// and α = 0 (trapezoidal rule) conserves it.
#[test]
fn amplitude_decay_matches_bossak_theory() {
    let steps = 10;
    for alpha in [0.0, -0.1, -0.3] {
        let r = vibrate(alpha, steps as f64, 6.0);
        let first = mean_amplitude(&r, 0..steps);
        let last = mean_amplitude(&r, 5 * steps..6 * steps);
        let lambda = bossak_eigenvalue(alpha, r.omega * r.dt);
        let predicted = lambda.norm().powi(5 * steps as i32);
        eprintln!("alpha {alpha}: amplitude ratio over 5 periods {:.4} (Bossak predicts {predicted:.4})", last / first);
        // 1 % of the amplitude: the per-period averaging leaves an O(Ω²) ripple that cancels
        // between the two windows; the decays tested are 9 % (α = -0.1) and 28 % (α = -0.3).
        assert!((last / first - predicted).abs() < 0.01, "alpha {alpha}: {} vs {predicted}", last / first);
    }
}
