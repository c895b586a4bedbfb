//! The sandboxed rhai engine of a study script: limits, the registered helpers (`grid`, `zip`,
//! `cross`, `one_at_a_time`, `linspace`), error messages with `file:line:column`, and value
//! conversions between rhai, TOML and JSON.

use rhai::{AST, Array, CallFnOptions, Dynamic, Engine, EvalAltResult, Map, ParseError, Position, Scope};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Most operations one evaluation (the script body, or one `metrics` call) may take.
pub const MAX_OPERATIONS: u64 = 20_000_000;
/// Deepest nesting of function calls.
pub const MAX_CALL_LEVELS: usize = 64;
/// Longest string, in bytes.
pub const MAX_STRING_SIZE: usize = 1 << 20;
/// Largest array or object map.
pub const MAX_COLLECTION_SIZE: usize = 100_000;
/// Wall-clock limit of one evaluation.
pub const WALL_CLOCK_LIMIT: Duration = Duration::from_secs(20);

/// A compiled study script in its sandboxed engine.
pub(crate) struct Host {
    engine: Engine,
    ast: AST,
    /// The script's path as shown in messages.
    file: String,
    /// End of the current evaluation's wall-clock budget.
    deadline: Arc<Mutex<Instant>>,
}

impl Host {
    /// Compiles `source` (from `file`, used in messages).
    pub fn compile(source: &str, file: &str) -> Result<Self, String> {
        let deadline = Arc::new(Mutex::new(Instant::now() + WALL_CLOCK_LIMIT));
        let engine = sandboxed_engine(file, deadline.clone());
        let ast = engine.compile(source).map_err(|e| describe_parse(file, &e))?;
        Ok(Self { engine, ast, file: file.to_string(), deadline })
    }

    fn start_clock(&self) {
        *self.deadline.lock().unwrap_or_else(|e| e.into_inner()) = Instant::now() + WALL_CLOCK_LIMIT;
    }

    /// Runs the script body and returns its top-level variables.
    pub fn run(&self) -> Result<Scope<'static>, String> {
        self.start_clock();
        let mut scope = Scope::new();
        self.engine.run_ast_with_scope(&mut scope, &self.ast).map_err(|e| describe_eval(&self.file, &e))?;
        Ok(scope)
    }

    /// Whether the script defines a function `name` taking `arity` arguments.
    pub fn has_fn(&self, name: &str, arity: usize) -> bool {
        self.ast.iter_functions().any(|f| f.name == name && f.params.len() == arity)
    }

    /// Calls the script function `name` with one argument, without re-running the script body.
    pub fn call1(&self, name: &str, arg: Dynamic) -> Result<Dynamic, String> {
        self.start_clock();
        let mut scope = Scope::new();
        let options = CallFnOptions::new().eval_ast(false).rewind_scope(true);
        self.engine
            .call_fn_with_options::<Dynamic>(options, &mut scope, &self.ast, name, (arg,))
            .map_err(|e| describe_eval(&self.file, &e))
    }
}

/// An engine with the operation, call-depth, size and expression-depth limits of every strata
/// script, and `eval` and modules disabled (study and process scripts share it).
pub(crate) fn limited_engine() -> Engine {
    let mut engine = Engine::new();
    engine
        .set_max_operations(MAX_OPERATIONS)
        .set_max_call_levels(MAX_CALL_LEVELS)
        .set_max_string_size(MAX_STRING_SIZE)
        .set_max_array_size(MAX_COLLECTION_SIZE)
        .set_max_map_size(MAX_COLLECTION_SIZE)
        .set_max_expr_depths(128, 64)
        .set_max_modules(0);
    engine.disable_symbol("eval");
    engine
}

/// An engine with the sandbox limits, `eval` and modules disabled, `print`/`debug` to stderr and
/// the study helpers registered; reading a property a map does not have is an error ("Property
/// not found: NAME") instead of `()`, so that a mistyped metric or probe name is named where it
/// is used.
fn sandboxed_engine(file: &str, deadline: Arc<Mutex<Instant>>) -> Engine {
    let mut engine = limited_engine();
    engine.set_fail_on_invalid_map_property(true);
    engine.on_progress(move |ops| {
        if ops.is_multiple_of(4096) && Instant::now() > *deadline.lock().unwrap_or_else(|e| e.into_inner()) {
            return Some(format!("wall-clock limit of {} s exceeded", WALL_CLOCK_LIMIT.as_secs()).into());
        }
        None
    });
    let name = file.to_string();
    engine.on_print(move |s| eprintln!("{name}: {s}"));
    let name = file.to_string();
    engine.on_debug(move |s, _, pos| eprintln!("{name}:{}: {s}", show_position(pos)));
    register_helpers(&mut engine);
    engine
}

fn show_position(pos: Position) -> String {
    match (pos.line(), pos.position()) {
        (Some(l), Some(c)) => format!("{l}:{c}"),
        (Some(l), None) => format!("{l}"),
        _ => "?".into(),
    }
}

/// `file:line:column: message` of a compile error.
pub(crate) fn describe_parse(file: &str, e: &ParseError) -> String {
    format!("{file}:{}: {}", show_position(e.1), e.0)
}

/// `file:line:column: message` of a run-time error, at the innermost position, with the chain of
/// script functions it happened in.
pub(crate) fn describe_eval(file: &str, e: &EvalAltResult) -> String {
    let mut functions = Vec::new();
    let mut current = e;
    while let EvalAltResult::ErrorInFunctionCall(name, _, inner, _) = current {
        functions.push(name.clone());
        current = inner;
    }
    let pos = current.position();
    let text = current.to_string();
    let suffix = format!(" ({pos})");
    let inner = if pos.is_none() { text.as_str() } else { text.strip_suffix(&suffix).unwrap_or(&text) };
    let context =
        if functions.is_empty() { String::new() } else { format!(" (in function `{}`)", functions.join("` ← `")) };
    let pos = if pos.is_none() { e.position() } else { pos };
    format!("{file}:{}: {inner}{context}", show_position(pos))
}

type Fallible<T> = Result<T, Box<EvalAltResult>>;

fn fail<T>(message: String) -> Fallible<T> {
    Err(message.into())
}

/// An array value is a list of alternatives; anything else is one fixed value.
fn alternatives(key: &str, value: &Dynamic, function: &str) -> Fallible<Array> {
    match value.read_lock::<Array>() {
        Some(a) if a.is_empty() => fail(format!("{function}: `{key}` has an empty list of values")),
        Some(a) => Ok(a.clone()),
        None => Ok(vec![value.clone()]),
    }
}

/// Cartesian product of the value lists of `axes` (keys in sorted order, the last key fastest).
pub(crate) fn grid(axes: &Map) -> Fallible<Array> {
    let mut runs: Vec<Map> = vec![Map::new()];
    for (key, value) in axes {
        let values = alternatives(key, value, "grid")?;
        if runs.len().saturating_mul(values.len()) > MAX_COLLECTION_SIZE {
            return fail(format!("grid: more than {MAX_COLLECTION_SIZE} runs"));
        }
        runs = runs
            .into_iter()
            .flat_map(|r| {
                values.iter().map(move |v| {
                    let mut r = r.clone();
                    r.insert(key.clone(), v.clone());
                    r
                })
            })
            .collect();
    }
    Ok(runs.into_iter().map(Dynamic::from_map).collect())
}

/// Element-wise combination: the `i`-th run takes the `i`-th value of every list (lists must
/// have one length; a non-array value is repeated).
pub(crate) fn zip(axes: &Map) -> Fallible<Array> {
    let mut n: Option<(usize, &str)> = None;
    for (key, value) in axes {
        if let Some(a) = value.read_lock::<Array>() {
            match n {
                None => n = Some((a.len(), key.as_str())),
                Some((len, first)) if len != a.len() => {
                    return fail(format!("zip: `{first}` has {len} values but `{key}` has {}", a.len()));
                }
                _ => {}
            }
        }
    }
    let n = n.map_or(1, |(len, _)| len);
    let mut runs = vec![Map::new(); n];
    for (key, value) in axes {
        let list = value.read_lock::<Array>().map(|a| a.clone());
        for (i, run) in runs.iter_mut().enumerate() {
            let v = list.as_ref().map_or_else(|| value.clone(), |a| a[i].clone());
            run.insert(key.clone(), v);
        }
    }
    Ok(runs.into_iter().map(Dynamic::from_map).collect())
}

/// Every combination of a run of `a` with a run of `b` (maps merged, `b` wins; `a` slowest).
pub(crate) fn cross(a: &Array, b: &Array) -> Fallible<Array> {
    let as_map = |d: &Dynamic, which: &str| -> Fallible<Map> {
        d.read_lock::<Map>()
            .map(|m| m.clone())
            .ok_or_else(|| format!("cross: the {which} list holds a {}, not a map", d.type_name()).into())
    };
    if a.len().saturating_mul(b.len()) > MAX_COLLECTION_SIZE {
        return fail(format!("cross: more than {MAX_COLLECTION_SIZE} runs"));
    }
    let mut out = Array::new();
    for x in a {
        let x = as_map(x, "first")?;
        for y in b {
            let mut m = x.clone();
            m.extend(as_map(y, "second")?);
            out.push(Dynamic::from_map(m));
        }
    }
    Ok(out)
}

/// The reference run, then one run per value of each varied key (keys in sorted order) with all
/// other keys at the reference; values equal to the reference are not repeated.
pub(crate) fn one_at_a_time(reference: &Map, variations: &Map) -> Fallible<Array> {
    let mut out = vec![Dynamic::from_map(reference.clone())];
    for (key, value) in variations {
        let reference_value = reference.get(key).map(|v| to_toml(v, key));
        for v in alternatives(key, value, "one_at_a_time")? {
            let same = match (&reference_value, to_toml(&v, key)) {
                (Some(Ok(r)), Ok(x)) => *r == x,
                _ => false,
            };
            if !same {
                let mut m = reference.clone();
                m.insert(key.clone(), v);
                out.push(Dynamic::from_map(m));
            }
        }
    }
    Ok(out)
}

/// `n` evenly spaced values from `start` to `end` inclusive.
pub(crate) fn linspace(start: f64, end: f64, n: i64) -> Fallible<Array> {
    if !(1..=MAX_COLLECTION_SIZE as i64).contains(&n) {
        return fail(format!("linspace: n = {n} must be in 1..={MAX_COLLECTION_SIZE}"));
    }
    if n == 1 {
        return Ok(vec![Dynamic::from_float(start)]);
    }
    let step = (end - start) / (n - 1) as f64;
    Ok((0..n).map(|i| Dynamic::from_float(if i == n - 1 { end } else { start + step * i as f64 })).collect())
}

fn number(d: &Dynamic, what: &str) -> Fallible<f64> {
    d.as_float()
        .or_else(|_| d.as_int().map(|i| i as f64))
        .map_err(|t| format!("{what} must be a number, not {t}").into())
}

fn register_helpers(engine: &mut Engine) {
    engine.register_fn("grid", |axes: Map| grid(&axes));
    engine.register_fn("zip", |axes: Map| zip(&axes));
    engine.register_fn("cross", |a: Array, b: Array| cross(&a, &b));
    engine.register_fn("one_at_a_time", |reference: Map, variations: Map| one_at_a_time(&reference, &variations));
    engine.register_fn("linspace", |start: Dynamic, end: Dynamic, n: i64| {
        linspace(number(&start, "linspace: start")?, number(&end, "linspace: end")?, n)
    });
}

/// A rhai value as a TOML value (`key` names it in errors).
pub(crate) fn to_toml(d: &Dynamic, key: &str) -> Result<toml::Value, String> {
    if let Ok(i) = d.as_int() {
        return Ok(toml::Value::Integer(i));
    }
    if let Ok(f) = d.as_float() {
        return Ok(toml::Value::Float(f));
    }
    if let Ok(b) = d.as_bool() {
        return Ok(toml::Value::Boolean(b));
    }
    if let Ok(c) = d.as_char() {
        return Ok(toml::Value::String(c.to_string()));
    }
    if d.is_string() {
        return Ok(toml::Value::String(d.clone().into_string().unwrap_or_default()));
    }
    if let Some(a) = d.read_lock::<Array>() {
        return a
            .iter()
            .enumerate()
            .map(|(i, v)| to_toml(v, &format!("{key}[{i}]")))
            .collect::<Result<_, _>>()
            .map(toml::Value::Array);
    }
    if let Some(m) = d.read_lock::<Map>() {
        let mut t = toml::Table::new();
        for (k, v) in m.iter() {
            t.insert(k.to_string(), to_toml(v, &format!("{key}.{k}"))?);
        }
        return Ok(toml::Value::Table(t));
    }
    Err(format!(
        "`{key}`: a {} cannot be a scene value (numbers, booleans, strings, arrays and maps can)",
        d.type_name()
    ))
}

/// A TOML value as JSON (non-finite floats become `null`).
pub(crate) fn toml_to_json(v: &toml::Value) -> serde_json::Value {
    use serde_json::Value as J;
    match v {
        toml::Value::String(s) => J::String(s.clone()),
        toml::Value::Integer(i) => J::from(*i),
        toml::Value::Float(f) => serde_json::Number::from_f64(*f).map_or(J::Null, J::Number),
        toml::Value::Boolean(b) => J::Bool(*b),
        toml::Value::Datetime(d) => J::String(d.to_string()),
        toml::Value::Array(a) => J::Array(a.iter().map(toml_to_json).collect()),
        toml::Value::Table(t) => J::Object(t.iter().map(|(k, v)| (k.clone(), toml_to_json(v))).collect()),
    }
}

/// A TOML value as a rhai value.
pub(crate) fn toml_to_dynamic(v: &toml::Value) -> Dynamic {
    match v {
        toml::Value::String(s) => s.clone().into(),
        toml::Value::Integer(i) => Dynamic::from_int(*i),
        toml::Value::Float(f) => Dynamic::from_float(*f),
        toml::Value::Boolean(b) => Dynamic::from_bool(*b),
        toml::Value::Datetime(d) => d.to_string().into(),
        toml::Value::Array(a) => Dynamic::from_array(a.iter().map(toml_to_dynamic).collect()),
        toml::Value::Table(t) => {
            Dynamic::from_map(t.iter().map(|(k, v)| (k.as_str().into(), toml_to_dynamic(v))).collect())
        }
    }
}

/// A JSON value as a rhai value (`null` is `()`).
pub(crate) fn json_to_dynamic(v: &serde_json::Value) -> Dynamic {
    use serde_json::Value as J;
    match v {
        J::Null => Dynamic::UNIT,
        J::Bool(b) => Dynamic::from_bool(*b),
        J::Number(n) => {
            n.as_i64().map_or_else(|| Dynamic::from_float(n.as_f64().unwrap_or(f64::NAN)), Dynamic::from_int)
        }
        J::String(s) => s.clone().into(),
        J::Array(a) => Dynamic::from_array(a.iter().map(json_to_dynamic).collect()),
        J::Object(o) => Dynamic::from_map(o.iter().map(|(k, v)| (k.as_str().into(), json_to_dynamic(v))).collect()),
    }
}

/// A rhai value as JSON, for the result table (`()` is `null`; other types by their text).
pub(crate) fn dynamic_to_json(d: &Dynamic) -> serde_json::Value {
    use serde_json::Value as J;
    if d.is_unit() {
        return J::Null;
    }
    if let Ok(i) = d.as_int() {
        return J::from(i);
    }
    if let Ok(f) = d.as_float() {
        return serde_json::Number::from_f64(f).map_or(J::Null, J::Number);
    }
    if let Ok(b) = d.as_bool() {
        return J::Bool(b);
    }
    if let Some(a) = d.read_lock::<Array>() {
        return J::Array(a.iter().map(dynamic_to_json).collect());
    }
    if let Some(m) = d.read_lock::<Map>() {
        return J::Object(m.iter().map(|(k, v)| (k.to_string(), dynamic_to_json(v))).collect());
    }
    J::String(d.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linspace_ends_exactly() {
        let v = linspace(0.1, 0.3, 3).unwrap();
        assert_eq!(v.len(), 3);
        assert_eq!(v[2].as_float().unwrap(), 0.3);
        assert!(linspace(0.0, 1.0, 0).is_err());
    }
}
