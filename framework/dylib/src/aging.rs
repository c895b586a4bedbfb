//! A loaded aging law as an [`AgingLaw`], checked against the aging contract when configured.

use crate::abi;
use crate::library::AgingEntry;
use crate::material::message;
use std::ffi::c_char;
use std::sync::Arc;
use strata::plugin::{AgingLaw, Params};

/// A configured aging law of a plugin library.
pub struct PluginAging {
    entry: Arc<AgingEntry>,
    properties: Vec<f64>,
}

impl std::fmt::Debug for PluginAging {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "PluginAging({} from {}, properties {:?})",
            self.entry.name,
            self.entry.path.display(),
            self.properties
        )
    }
}

impl AgingEntry {
    /// Configures the law with validated parameters: runs the plugin's `check`, then
    /// [`check_aging_law`] over ages up to ten days.
    pub fn configure(self: &Arc<Self>, params: &Params) -> Result<PluginAging, String> {
        let properties: Vec<f64> = self.params.iter().map(|p| params.number(p.name)).collect();
        if let Some(check) = self.check {
            let mut buffer = [0 as c_char; abi::MESSAGE_LEN];
            // SAFETY: `n_properties` values and a MESSAGE_LEN buffer, as the header specifies;
            // the library is held by the entry.
            let status = unsafe { check(properties.as_ptr(), buffer.as_mut_ptr()) };
            if status != abi::OK {
                return Err(format!("`{}` rejects its parameters: {}", self.name, message(&buffer)));
            }
        }
        let law = PluginAging { entry: self.clone(), properties };
        check_aging_law(&law, 864_000.0)
            .map_err(|e| format!("aging law `{}` ({}): {e}", self.name, self.path.display()))?;
        Ok(law)
    }
}

impl PluginAging {
    /// The plugin's values at `age`; a failure status gives NaN values (the material laws
    /// reject a non-finite modulus factor with a [`strata::plugin::MaterialFailure`]).
    pub fn values(&self, age: f64) -> abi::AgingValues {
        let mut v = abi::AgingValues::NONE;
        // SAFETY: `n_properties` values in, one AgingValues out (size checked at load).
        let status = unsafe { (self.entry.evaluate)(self.properties.as_ptr(), age, &mut v) };
        if status != abi::OK {
            return abi::AgingValues { modulus_factor: f64::NAN, yield_stress: f64::NAN, viscosity: f64::NAN, ..v };
        }
        v
    }
}

impl AgingLaw for PluginAging {
    fn modulus_factor(&self, age: f64) -> f64 {
        self.values(age).modulus_factor
    }
    fn yield_stress(&self, age: f64) -> Option<f64> {
        let v = self.values(age);
        (v.has_yield_stress != 0).then_some(v.yield_stress)
    }
    fn viscosity(&self, age: f64) -> Option<f64> {
        let v = self.values(age);
        (v.has_viscosity != 0).then_some(v.viscosity)
    }
}

/// Checks the [`AgingLaw`] contract on 0 and 400 ages spread logarithmically over
/// `[1 ms, horizon]`: `φ(0) = 1` (to 1e-12), `φ` finite, at least 1 and non-decreasing (to 1e-12
/// relative), yield stress and viscosity finite and non-negative where defined.
pub fn check_aging_law(law: &dyn AgingLaw, horizon: f64) -> Result<(), String> {
    let phi0 = law.modulus_factor(0.0);
    if (phi0 - 1.0).abs() > 1e-12 {
        return Err(format!("modulus_factor(0) = {phi0}, must be 1"));
    }
    let mut previous = phi0;
    let ages = std::iter::once(0.0).chain((0..400).map(|k| 1e-3 * (horizon / 1e-3).powf(k as f64 / 399.0)));
    for age in ages {
        let phi = law.modulus_factor(age);
        if !phi.is_finite() || phi < 1.0 - 1e-12 {
            return Err(format!("modulus_factor({age:e} s) = {phi}: must be finite and >= 1"));
        }
        if phi < previous * (1.0 - 1e-12) {
            return Err(format!(
                "modulus_factor decreases to {phi} at {age:e} s (from {previous}): the aging model needs φ̇ >= 0"
            ));
        }
        previous = phi;
        for (what, value) in [("yield_stress", law.yield_stress(age)), ("viscosity", law.viscosity(age))] {
            if let Some(v) = value
                && !(v >= 0.0 && v.is_finite())
            {
                return Err(format!("{what}({age:e} s) = {v}: must be finite and >= 0"));
            }
        }
    }
    Ok(())
}
