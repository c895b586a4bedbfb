//! Scripted functions of time (`fn path(t)`, `fn rate(t)`, or closures `|t| ...`) as the core's
//! [`NozzleMotion`] and [`InletRate`]: each evaluation calls the script, nothing is cached.

use super::sandbox::with_deadline;
use crate::host::describe_eval;
use rhai::{AST, Array, CallFnOptions, Dynamic, Engine, FnPtr, Scope};
use std::sync::Arc;
use strata::process::Vector3;
use strata::process::{InletRate, NozzleMotion};

/// A compiled process script: its engine and AST, shared by its path and rate.
pub(crate) struct Compiled {
    pub engine: Engine,
    pub ast: AST,
    /// The script's path as shown in messages.
    pub file: String,
}

/// What to call: a script function of one argument, or a closure.
pub(crate) enum Callee {
    /// `fn name(t)`.
    Function(&'static str),
    /// A closure `|t| ...` (with its captured variables).
    Closure(FnPtr),
}

/// A script function of time, with where it is defined (`file:line:column`) for messages
/// about the values it returns.
pub(crate) struct ScriptedFunction {
    pub compiled: Arc<Compiled>,
    pub callee: Callee,
    /// `path` or `rate`.
    pub name: &'static str,
    /// `file:line:column` of its definition.
    pub origin: String,
}

impl ScriptedFunction {
    /// Calls the function at `t` (a fresh operation count and wall-clock budget per call).
    fn call(&self, t: f64) -> Result<Dynamic, String> {
        let c = &self.compiled;
        let result = with_deadline(|| match &self.callee {
            Callee::Function(name) => {
                let options = CallFnOptions::new().eval_ast(false).rewind_scope(true);
                c.engine.call_fn_with_options::<Dynamic>(options, &mut Scope::new(), &c.ast, name, (t,))
            }
            Callee::Closure(f) => f.call::<Dynamic>(&c.engine, &c.ast, (t,)),
        });
        result.map_err(|e| {
            // rhai gives a limit hit inside a function called from Rust (operations, wall clock)
            // the position of the call, which is none: report the definition instead.
            let message = describe_eval(&c.file, &e);
            let message = match message.strip_prefix(&format!("{}:?:", c.file)) {
                Some(rest) => format!("{}:{rest}", self.origin),
                None => message,
            };
            format!("{message} (evaluating {}(t) at t = {t} s)", self.name)
        })
    }

    /// `origin: name(t) at t = ... returned ...` for a value of the wrong kind.
    fn wrong(&self, t: f64, what: String, expected: &str) -> String {
        format!("{}: {}(t) at t = {t} s returned {what}, expected {expected}", self.origin, self.name)
    }

    fn finite(&self, t: f64, value: &Dynamic, what: &str, expected: &str) -> Result<f64, String> {
        let x = value
            .as_float()
            .or_else(|_| value.as_int().map(|i| i as f64))
            .map_err(|_| self.wrong(t, format!("{} as {what}", a_type(value)), expected))?;
        if !x.is_finite() {
            return Err(self.wrong(t, format!("{x} as {what}"), expected));
        }
        Ok(x)
    }
}

/// `a string`, `an array`, ... for messages.
fn a_type(value: &Dynamic) -> String {
    let name = value.type_name();
    let name = match name {
        "i64" => "integer",
        "f64" => "float",
        "()" => "nothing (())",
        other => other,
    };
    if name.starts_with(['a', 'e', 'i', 'o', 'u']) { format!("an {name}") } else { format!("a {name}") }
}

const POINT: &str = "an array [x, y, z] of 3 finite numbers";
const FLOW: &str = "a finite number ≥ 0 (the flow rate)";

impl NozzleMotion for ScriptedFunction {
    fn position(&self, t: f64) -> Result<Vector3<f64>, String> {
        let value = self.call(t)?;
        let Some(a) = value.read_lock::<Array>() else {
            return Err(self.wrong(t, a_type(&value), POINT));
        };
        if a.len() != 3 {
            return Err(self.wrong(t, format!("an array of {} elements", a.len()), POINT));
        }
        let c = |k: usize| self.finite(t, &a[k], &format!("element {k}"), POINT);
        Ok(Vector3::new(c(0)?, c(1)?, c(2)?))
    }
}

impl InletRate for ScriptedFunction {
    fn rate(&self, t: f64) -> Result<f64, String> {
        let value = self.call(t)?;
        let q = self.finite(t, &value, "the rate", FLOW)?;
        if q < 0.0 {
            return Err(self.wrong(t, format!("{q}"), FLOW));
        }
        Ok(q)
    }
}
