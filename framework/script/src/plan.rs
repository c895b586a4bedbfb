//! From the script's declaration to validated runs: labels, overrides as `KEY=VALUE` strings, the
//! resume hash, and the `load_scene` + `build` checks of `strata check` for every run.

use crate::StudyError;
use crate::host::{Host, to_toml};
use rhai::{Array, Dynamic, Map};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use strata::plugin::Registry;
use strata::scene::{SceneError, build, load_libraries, load_scene, scene_dir};

/// One run of the study, as declared.
#[derive(Debug, Clone)]
pub(crate) struct RunSpec {
    /// Folder name under `<out>/runs/`.
    pub label: String,
    /// Overrides by dotted key path, sorted by key.
    pub set: BTreeMap<String, toml::Value>,
    /// The overrides as `KEY=VALUE` (TOML syntax), the `--set` form.
    pub overrides: Vec<String>,
    /// Hash of the base scene text and the overrides.
    pub hash: String,
}

/// The declared study.
pub(crate) struct Declaration {
    /// The base scene, resolved against the script's directory.
    pub base: PathBuf,
    /// Text of the base scene (hashed for resume).
    pub base_text: String,
    /// The runs in declaration order.
    pub runs: Vec<RunSpec>,
    /// The script's `slurm` map (Slurm resources of `strata study --slurm`), if it sets one.
    pub slurm: Option<Map>,
}

fn invalid(message: impl Into<String>) -> StudyError {
    StudyError { status: 2, message: message.into() }
}

/// Reads `base` and `runs` from the script's top-level variables.
pub(crate) fn declare(host: &Host, script: &Path) -> Result<Declaration, StudyError> {
    let file = script.display().to_string();
    let scope = host.run().map_err(invalid)?;
    let base: String = match scope.get("base") {
        Some(v) if v.is_string() => v.clone().into_string().unwrap_or_default(),
        Some(v) => return Err(invalid(format!("{file}: `base` is a {}, expected the scene path", v.type_name()))),
        None => return Err(invalid(format!("{file}: the script sets no `base` (let base = \"scene.toml\";)"))),
    };
    let runs: Array = match scope.get("runs") {
        Some(v) => v
            .read_lock::<Array>()
            .map(|a| a.clone())
            .ok_or_else(|| invalid(format!("{file}: `runs` is a {}, expected an array of maps", v.type_name())))?,
        None => return Err(invalid(format!("{file}: the script sets no `runs` (let runs = grid(#{{...}});)"))),
    };
    if runs.is_empty() {
        return Err(invalid(format!("{file}: `runs` is empty")));
    }
    let base = match script.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(dir) => dir.join(base),
        None => PathBuf::from(base),
    };
    let base_text = std::fs::read_to_string(&base)
        .map_err(|e| invalid(format!("{file}: base scene `{}`: cannot read: {e}", base.display())))?;
    let mut specs = Vec::with_capacity(runs.len());
    let mut seen = BTreeSet::new();
    for (i, run) in runs.iter().enumerate() {
        let spec = run_spec(i, run, &base_text).map_err(|m| invalid(format!("{file}: runs[{i}]: {m}")))?;
        if !seen.insert(spec.label.clone()) {
            return Err(invalid(format!("{file}: runs[{i}]: label `{}` is used twice", spec.label)));
        }
        specs.push(spec);
    }
    let slurm = match scope.get("slurm") {
        None => None,
        Some(v) => Some(v.read_lock::<Map>().map(|m| m.clone()).ok_or_else(|| {
            invalid(format!(
                "{file}: `slurm` is a {}, expected a map of Slurm resources (docs/studies.md)",
                v.type_name()
            ))
        })?),
    };
    Ok(Declaration { base, base_text, runs: specs, slurm })
}

/// A run from `#{label: "...", set: #{...}}` or from a bare map of overrides (label `run_NNN`).
fn run_spec(index: usize, run: &Dynamic, base_text: &str) -> Result<RunSpec, String> {
    let map = run.read_lock::<Map>().ok_or_else(|| format!("a {}, expected a map", run.type_name()))?.clone();
    let structured = map.get("set").is_some_and(|s| s.is_map());
    let (label, set) = if structured {
        if let Some(k) = map.keys().find(|k| !matches!(k.as_str(), "label" | "set")) {
            return Err(format!("unknown key `{k}` (a run is #{{label: \"...\", set: #{{...}}}})"));
        }
        let label = match map.get("label") {
            None => format!("run_{index:03}"),
            Some(l) if l.is_string() => l.clone().into_string().unwrap_or_default(),
            Some(l) => return Err(format!("`label` is a {}, expected a string", l.type_name())),
        };
        (label, map["set"].read_lock::<Map>().map(|m| m.clone()).unwrap_or_default())
    } else {
        (format!("run_{index:03}"), map)
    };
    check_label(&label)?;
    let mut values = BTreeMap::new();
    for (key, value) in &set {
        let key = key.to_string();
        if key.is_empty() || key.contains('=') || key.split('.').any(str::is_empty) {
            return Err(format!("run `{label}`: `{key}` is not a dotted key path"));
        }
        values.insert(key.clone(), to_toml(value, &key).map_err(|m| format!("run `{label}`: {m}"))?);
    }
    let overrides: Vec<String> = values.iter().map(|(k, v)| format!("{k}={v}")).collect();
    let hash = run_hash(base_text, &overrides);
    Ok(RunSpec { label, set: values, overrides, hash })
}

/// Checks that a label can name a run folder: 1 to 120 of `A-Z a-z 0-9 . _ - + = ,`, not starting
/// with `.`.
pub(crate) fn check_label(label: &str) -> Result<(), String> {
    let ok = !label.is_empty()
        && label.len() <= 120
        && !label.starts_with('.')
        && label.chars().all(|c| c.is_ascii_alphanumeric() || "._-+=,".contains(c));
    if ok {
        Ok(())
    } else {
        Err(format!("label `{label}` must be 1 to 120 of A-Z a-z 0-9 . _ - + = , and not start with `.`"))
    }
}

/// FNV-1a, 64 bit: a stable hash (the standard library's is randomised per process).
pub(crate) fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Hash of a run: FNV-1a 64 over the canonical JSON `{"scene": TEXT, "set": ["K=V", ...]}` (the
/// overrides sorted by key), as 16 hex digits.
pub(crate) fn run_hash(base_text: &str, overrides: &[String]) -> String {
    let canonical = serde_json::json!({ "scene": base_text, "set": overrides }).to_string();
    format!("{:016x}", fnv1a64(canonical.as_bytes()))
}

/// Loads and builds every run as `strata check` would (the scene's libraries loaded into one
/// registry), so that an unknown key path or a bad value stops the study before any run starts.
pub(crate) fn validate(decl: &Declaration, registry: &(dyn Fn() -> Registry + Sync)) -> Result<(), StudyError> {
    let mut registry = registry();
    let file = decl.base.display().to_string();
    let dir = scene_dir(&decl.base);
    let mut errors = Vec::new();
    for run in &decl.runs {
        let result = load_scene(&decl.base, &run.overrides).and_then(|scene| {
            load_libraries(&scene.libraries, &file, &dir, &mut registry)?;
            build(&scene, &file, &dir, &registry).map(drop)
        });
        if let Err(SceneError { file, message }) = result {
            errors.push(format!("run `{}`: {file}: {message}", run.label));
        }
    }
    match errors.len() {
        0 => Ok(()),
        n => {
            let shown = errors.iter().take(10).cloned().collect::<Vec<_>>().join("\n");
            let more = if n > 10 { format!("\n… and {} more", n - 10) } else { String::new() };
            Err(invalid(format!("{n} of {} runs are invalid; no run was started:\n{shown}{more}", decl.runs.len())))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_the_reference_vectors() {
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x85944171f73967e8);
    }

    #[test]
    fn labels_are_checked() {
        assert!(check_label("H0.1_G15k").is_ok());
        assert!(check_label("../x").is_err());
        assert!(check_label("a b").is_err());
        assert!(check_label("").is_err());
    }
}
