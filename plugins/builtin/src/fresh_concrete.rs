//! `fresh_concrete`: the seed paper's aging log-strain elasto-viscoplastic law (numerics §2–6).
//!
//! Kinematics `F = F_e F_a F_p`; state `b_e = F_e F_eᵀ`. One update (Box 1), step n → n+1:
//! 1. age the committed state, `b_e,n ← b_e,n^(φ_n/φ_{n+1})` (operator split, aging first: at
//!    fixed `F` the stress does not change, since `φ ε_e` is kept);
//! 2. trial `b_e^tr = f b_e,n fᵀ = Σ (λ_A^tr)² n_A ⊗ n_A`, `ε_A^tr = ln λ_A^tr`;
//! 3. `τ_A^tr = K tr ε^tr + 2G (dev ε^tr)_A` with `K = φ K0`, `G = φ G0`;
//! 4. yield function `f = q + α p - √3 τ0(t)` with `q = √(3/2) |dev τ|`, `p = tr τ / 3`
//!    (`α = 0`: von Mises, the paper's Bingham model; `α > 0`: Drucker–Prager);
//! 5. if `f^tr > 0`: overstress (Perzyna) flow `γ̇ = ⟨f⟩/η'`, `η' = 3η`, flow direction
//!    `m = N + (β/3) I`, `N = (3/2) dev τ / q` (`β` the dilatancy; `β = α` associative), integrated
//!    by backward Euler in closed form: `Δγ = f^tr / (3G + αβK + η'/Δt)`,
//!    `ε_A = ε_A^tr - Δγ (N_A + β/3)`, `τ_A = τ_A^tr - Δγ (2G N_A + βK)`;
//! 6. `b_e = Σ exp(2ε_A) n_A ⊗ n_A`, `τ = Σ τ_A n_A ⊗ n_A`.
//!
//! Consistent principal tangent `a_AC = ∂τ_A/∂ε_C^tr`:
//! `a_AC = K + 2Gθ(δ_AC - ⅓) + (4G²Δγ/q^tr) N_A N_C - (2G N_A + βK)(2G N_C + αK)/D`,
//! `θ = 1 - 3GΔγ/q^tr`, `D = 3G + αβK + η'/Δt`; for `α = β = 0` this is numerics §6's
//! `K + 2Gθ(δ_AC - ⅓) - (4G/3) θ̄ N_A N_C`. The spatial tangent follows from
//! [`crate::principal::spatial_tangent`] with `Gθ`.

use crate::principal::{from_principal, spatial_tangent, spectral, tensor_power};
use nalgebra::{Matrix3, Vector3};
use std::sync::Arc;
use strata::plugin::{
    AgingLaw, Factory, MaterialFailure, MaterialLaw, Moduli, NamedLaw, ParamSpec, Registry, StateField,
    StressPointInput, StressUpdate,
};

/// The configured law.
#[derive(Clone)]
pub struct FreshConcrete {
    /// Bulk modulus at deposition `K0`, Pa.
    pub bulk_modulus: f64,
    /// Shear modulus at deposition `G0`, Pa.
    pub shear_modulus: f64,
    /// Density, kg/m³.
    pub density: f64,
    /// Yield stress `τ0`, Pa, used when the aging law defines none.
    pub yield_stress: f64,
    /// Plastic viscosity `η`, Pa·s, used when the aging law defines none.
    pub viscosity: f64,
    /// Pressure sensitivity `α` of the yield function (0: von Mises).
    pub friction: f64,
    /// Dilatancy `β` of the flow direction (0: isochoric flow).
    pub dilatancy: f64,
    /// The aging law (`None`: properties of age 0 forever).
    pub aging: Option<Arc<dyn AgingLaw>>,
    /// Whether viscoplastic flow is on (`effects.viscoplasticity`).
    pub viscoplastic: bool,
}

/// Internal variables of one stress point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreshConcreteState {
    /// Elastic left Cauchy–Green tensor `b_e`.
    pub b_e: Matrix3<f64>,
    /// Age at the last update, s.
    pub age: f64,
    /// Modulus factor `φ` at that age.
    pub modulus_factor: f64,
    /// Yield stress `τ0` at that age, Pa.
    pub yield_stress: f64,
    /// Accumulated viscoplastic strain `Σ Δγ`.
    pub viscoplastic_strain: f64,
    /// Whether the last update flowed.
    pub yielded: bool,
}

/// Bulk modulus at deposition of Wolfs, Bos & Salet 2018 (`E0` = 78.1 kPa, ν = 0.3), Pa.
pub const WOLFS_2018_BULK_MODULUS: f64 = 65.08e3;
/// Shear modulus at deposition of Wolfs, Bos & Salet 2018, Pa.
pub const WOLFS_2018_SHEAR_MODULUS: f64 = 30.04e3;
/// Density of Wolfs, Bos & Salet 2018, kg/m³.
pub const WOLFS_2018_DENSITY: f64 = 2070.0;
/// Placeholder yield stress of a printable mortar (shared/reference/parameters.md), Pa.
pub const PLACEHOLDER_YIELD_STRESS: f64 = 600.0;
/// Placeholder plastic viscosity of a printable mortar (shared/reference/parameters.md), Pa·s.
pub const PLACEHOLDER_VISCOSITY: f64 = 50.0;

impl FreshConcrete {
    /// The registry defaults: Wolfs 2018 moduli and density, placeholder `τ0` and `η`, von
    /// Mises, no aging, flow on.
    pub fn with_default_parameters() -> Self {
        Self {
            bulk_modulus: WOLFS_2018_BULK_MODULUS,
            shear_modulus: WOLFS_2018_SHEAR_MODULUS,
            density: WOLFS_2018_DENSITY,
            yield_stress: PLACEHOLDER_YIELD_STRESS,
            viscosity: PLACEHOLDER_VISCOSITY,
            friction: 0.0,
            dilatancy: 0.0,
            aging: None,
            viscoplastic: true,
        }
    }

    fn phi(&self, age: f64) -> f64 {
        self.aging.as_ref().map_or(1.0, |a| a.modulus_factor(age))
    }
    fn tau0(&self, age: f64) -> f64 {
        self.aging.as_ref().and_then(|a| a.yield_stress(age)).unwrap_or(self.yield_stress)
    }
    fn eta(&self, age: f64) -> f64 {
        self.aging.as_ref().and_then(|a| a.viscosity(age)).unwrap_or(self.viscosity)
    }
}

impl MaterialLaw for FreshConcrete {
    type State = FreshConcreteState;

    fn ages(&self) -> bool {
        self.aging.is_some()
    }

    fn flows(&self) -> bool {
        self.viscoplastic
    }

    fn initial_state(&self) -> FreshConcreteState {
        FreshConcreteState {
            b_e: Matrix3::identity(),
            age: 0.0,
            modulus_factor: self.phi(0.0),
            yield_stress: self.tau0(0.0),
            viscoplastic_strain: 0.0,
            yielded: false,
        }
    }

    fn update(
        &self,
        input: &StressPointInput,
        committed: &FreshConcreteState,
        want_tangent: bool,
    ) -> Result<StressUpdate<FreshConcreteState>, MaterialFailure> {
        let f = &input.incremental_deformation_gradient;
        let det_f = f.determinant();
        if det_f.is_nan() || det_f <= 0.0 {
            return Err(MaterialFailure { reason: format!("det f = {det_f:e} <= 0") });
        }
        let (phi_n, phi) = (self.phi(input.age_n), self.phi(input.age));
        if !(phi >= phi_n && phi_n > 0.0) {
            return Err(MaterialFailure {
                reason: format!("modulus factor decreases from {phi_n} to {phi}: the aging model needs φ̇ ≥ 0"),
            });
        }
        let aged = if phi == phi_n {
            committed.b_e
        } else {
            tensor_power(&committed.b_e, phi_n / phi)
                .ok_or_else(|| MaterialFailure { reason: "committed b_e is not positive definite".into() })?
        };
        let trial = f * aged * f.transpose();
        let (b, n) = spectral(&trial).ok_or_else(|| MaterialFailure {
            reason: format!("trial b_e is not positive definite (det f = {det_f:e})"),
        })?;
        let (k, g) = (phi * self.bulk_modulus, phi * self.shear_modulus);
        let eps_tr: Vector3<f64> = b.map(|x| 0.5 * x.ln());
        let vol = eps_tr.sum();
        let dev = eps_tr.map(|e| e - vol / 3.0);
        let tau_tr: Vector3<f64> = dev.map(|d| k * vol + 2.0 * g * d);
        let q_tr = (1.5f64).sqrt() * 2.0 * g * dev.norm();
        let p_tr = k * vol;
        let tau0 = self.tau0(input.age);
        let eta = self.eta(input.age);
        let (alpha, beta) = (self.friction, self.dilatancy);
        let f_tr = q_tr + alpha * p_tr - 3f64.sqrt() * tau0;
        let delta = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 };

        let flows = self.viscoplastic && f_tr > 0.0 && input.dt > 0.0;
        let (eps, tau, a, g_theta, dgamma) = if flows {
            let d = 3.0 * g + alpha * beta * k + 3.0 * eta / input.dt;
            let dgamma = f_tr / d;
            if q_tr - 3.0 * g * dgamma <= 0.0 {
                return Err(MaterialFailure {
                    reason: "the return passes the apex of the Drucker–Prager cone (not supported): reduce `friction`"
                        .into(),
                });
            }
            let normal = dev.map(|dv| 1.5 * 2.0 * g * dv / q_tr);
            let eps = Vector3::from_fn(|i, _| eps_tr[i] - dgamma * (normal[i] + beta / 3.0));
            let tau = Vector3::from_fn(|i, _| tau_tr[i] - dgamma * (2.0 * g * normal[i] + beta * k));
            let theta = 1.0 - 3.0 * g * dgamma / q_tr;
            let a = Matrix3::from_fn(|i, j| {
                k + 2.0 * g * theta * (delta(i, j) - 1.0 / 3.0) + 4.0 * g * g * dgamma / q_tr * normal[i] * normal[j]
                    - (2.0 * g * normal[i] + beta * k) * (2.0 * g * normal[j] + alpha * k) / d
            });
            (eps, tau, a, g * theta, dgamma)
        } else {
            let a = Matrix3::from_fn(|i, j| k + 2.0 * g * (delta(i, j) - 1.0 / 3.0));
            (eps_tr, tau_tr, a, g, 0.0)
        };
        let tangent = want_tangent.then(|| spatial_tangent(&n, &eps_tr, &tau, &a, g_theta));
        let state = FreshConcreteState {
            b_e: from_principal(&eps.map(|e| (2.0 * e).exp()), &n),
            age: input.age,
            modulus_factor: phi,
            yield_stress: tau0,
            viscoplastic_strain: committed.viscoplastic_strain + dgamma,
            yielded: flows,
        };
        Ok(StressUpdate { kirchhoff_stress: from_principal(&tau, &n), tangent, state })
    }

    fn moduli(&self, _state: &FreshConcreteState, age: f64) -> Moduli {
        let phi = self.phi(age);
        Moduli { bulk: phi * self.bulk_modulus, shear: phi * self.shear_modulus }
    }

    fn density(&self) -> f64 {
        self.density
    }

    /// `b_e ← ratio^{2/3} b_e`: the elastic volume ratio `J_e = √det b_e` scales by `ratio`,
    /// `b̄_e` is kept (every other internal variable is history carried by nearest neighbour).
    fn rescale_volume(&self, state: &mut FreshConcreteState, ratio: f64) {
        state.b_e *= (ratio * ratio).cbrt();
    }

    fn state_fields(&self) -> &'static [StateField] {
        &[
            StateField { name: "elastic_left_cauchy_green", components: 9 },
            StateField { name: "age", components: 1 },
            StateField { name: "modulus_factor", components: 1 },
            StateField { name: "yield_stress", components: 1 },
            StateField { name: "viscoplastic_strain", components: 1 },
            StateField { name: "yielded", components: 1 },
        ]
    }

    fn write_state(&self, s: &FreshConcreteState, out: &mut [f64]) {
        for i in 0..3 {
            for j in 0..3 {
                out[3 * i + j] = s.b_e[(i, j)];
            }
        }
        out[9] = s.age;
        out[10] = s.modulus_factor;
        out[11] = s.yield_stress;
        out[12] = s.viscoplastic_strain;
        out[13] = if s.yielded { 1.0 } else { 0.0 };
    }

    /// The whole state is the 14 components of the output fields.
    fn save_state(&self, s: &FreshConcreteState, out: &mut Vec<f64>) -> Result<(), String> {
        let at = out.len();
        out.resize(at + STATE_VALUES, 0.0);
        self.write_state(s, &mut out[at..]);
        Ok(())
    }

    /// The state from the 14 values of [`MaterialLaw::save_state`]; `yielded` must be 0 or 1.
    fn read_state(&self, values: &[f64]) -> Result<FreshConcreteState, String> {
        if values.len() != STATE_VALUES {
            return Err(format!(
                "a checkpointed state has {STATE_VALUES} values (b_e, age, φ, τ0, γ, yielded), got {}",
                values.len()
            ));
        }
        let yielded = match values[13] {
            0.0 => false,
            1.0 => true,
            other => return Err(format!("a checkpointed `yielded` flag must be 0 or 1, got {other}")),
        };
        Ok(FreshConcreteState {
            b_e: Matrix3::from_row_slice(&values[..9]),
            age: values[9],
            modulus_factor: values[10],
            yield_stress: values[11],
            viscoplastic_strain: values[12],
            yielded,
        })
    }
}

/// Values of one saved [`FreshConcreteState`]: `b_e` (9), age, `φ`, `τ0`, `Σ Δγ`, yielded.
const STATE_VALUES: usize = 14;

/// Defaults of `K0`, `G0`, `ρ`: Wolfs, Bos & Salet 2018 at deposition (`E0` = 78.1 kPa, ν = 0.3,
/// ρ = 2070 kg/m³); `τ0` and `η` are placeholders (see `shared/reference/parameters.md`).
pub fn register(registry: &mut Registry) {
    registry.register(
        "fresh_concrete",
        "Aging log-strain elasto-viscoplasticity of fresh concrete (numerics §2–6): moduli φ(t)K0, φ(t)G0, \
         Bingham overstress flow above q + α p = √3 τ0(t) (α = 0 von Mises, α > 0 Drucker–Prager), η' = 3η. \
         Defaults of K0, G0, ρ: Wolfs et al. 2018 at deposition; τ0, η defaults are placeholders.",
        vec![
            ParamSpec::number("bulk_modulus", "Pa", "K0, bulk modulus at deposition")
                .positive()
                .default_number(WOLFS_2018_BULK_MODULUS),
            ParamSpec::number("shear_modulus", "Pa", "G0, shear modulus at deposition")
                .positive()
                .default_number(WOLFS_2018_SHEAR_MODULUS),
            ParamSpec::number("density", "kg/m^3", "mass density").positive().default_number(WOLFS_2018_DENSITY),
            ParamSpec::number("yield_stress", "Pa", "τ0 when the aging law defines none")
                .non_negative()
                .default_number(PLACEHOLDER_YIELD_STRESS),
            ParamSpec::number("viscosity", "Pa s", "plastic viscosity η when the aging law defines none")
                .non_negative()
                .default_number(PLACEHOLDER_VISCOSITY),
            ParamSpec::choice("yield_criterion", "yield function", &["von_mises", "drucker_prager"])
                .default_word("von_mises"),
            ParamSpec::number("friction", "1", "α of the Drucker–Prager yield function (drucker_prager only)")
                .within(0.0, 3.0)
                .default_number(0.0),
            ParamSpec::number("dilatancy", "1", "β of the flow direction, β = α associative (drucker_prager only)")
                .within(0.0, 3.0)
                .default_number(0.0),
        ],
        Factory::Material(Box::new(|p, context| {
            let drucker_prager = p.word("yield_criterion") == "drucker_prager";
            if !drucker_prager && (p.number("friction") != 0.0 || p.number("dilatancy") != 0.0) {
                return Err("`friction` and `dilatancy` need yield_criterion = \"drucker_prager\"".into());
            }
            let law = FreshConcrete {
                bulk_modulus: p.number("bulk_modulus"),
                shear_modulus: p.number("shear_modulus"),
                density: p.number("density"),
                yield_stress: p.number("yield_stress"),
                viscosity: p.number("viscosity"),
                friction: p.number("friction"),
                dilatancy: p.number("dilatancy"),
                aging: context.aging.clone(),
                viscoplastic: context.viscoplasticity,
            };
            Ok(Arc::new(NamedLaw { name: "fresh_concrete".into(), law: Arc::new(law) }))
        })),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Checkpointed states read back bit for bit: a flowing, aged state from a real update (with
    /// `yielded` set) and one with values that decimal text would round.
    #[test]
    fn state_round_trips_exactly() {
        let law = FreshConcrete { yield_stress: 10.0, ..FreshConcrete::with_default_parameters() };
        let mut f = Matrix3::identity();
        f[(0, 1)] = 0.3;
        let input = StressPointInput { incremental_deformation_gradient: f, dt: 0.1, age_n: 0.0, age: 0.1 };
        let flowed = law.update(&input, &law.initial_state(), false).unwrap().state;
        assert!(flowed.yielded && flowed.viscoplastic_strain > 0.0);
        let odd = FreshConcreteState {
            b_e: Matrix3::from_fn(|i, j| (0.1 + 0.2) * (1 + i + 3 * j) as f64 / 3.0),
            age: 1e-300,
            modulus_factor: 1.0 + f64::EPSILON,
            yield_stress: -0.0,
            viscoplastic_strain: 5e-324,
            yielded: false,
        };
        for state in [flowed, odd, law.initial_state()] {
            let mut values = Vec::new();
            law.save_state(&state, &mut values).unwrap();
            let back = law.read_state(&values).unwrap();
            let mut again = Vec::new();
            law.save_state(&back, &mut again).unwrap();
            assert_eq!(back.yielded, state.yielded);
            assert!(values.iter().zip(&again).all(|(a, b)| a.to_bits() == b.to_bits()), "{state:?} vs {back:?}");
        }
        let mut values = Vec::new();
        law.save_state(&law.initial_state(), &mut values).unwrap();
        assert!(law.read_state(&values[..13]).unwrap_err().contains("14 values"));
        values[13] = 0.5;
        assert!(law.read_state(&values).unwrap_err().contains("`yielded`"));
    }
}
