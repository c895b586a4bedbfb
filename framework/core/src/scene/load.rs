//! Reading a scene file: TOML parse, `--set` overrides, deserialisation with key paths.

use super::Scene;
use super::overrides::apply_override;
use std::path::{Path, PathBuf};

/// An invalid scene: the file, and a message naming the line/column or key path and what is
/// allowed.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneError {
    /// The scene file (or `<override>` for a bad `--set`).
    pub file: String,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for SceneError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.file, self.message)
    }
}

impl std::error::Error for SceneError {}

impl SceneError {
    /// An error about `file`.
    pub fn new(file: impl Into<String>, message: impl Into<String>) -> Self {
        Self { file: file.into(), message: message.into() }
    }
}

/// Reads and parses a scene file, applying `KEY=VALUE` overrides (dotted key paths).
pub fn load_scene(path: &Path, overrides: &[String]) -> Result<Scene, SceneError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| SceneError::new(&file, format!("cannot read: {e}")))?;
    parse_scene(&text, &file, overrides)
}

/// The table of a scene file after the `--set` overrides: the values [`load_scene`] reads (a
/// checkpoint identifies its scene by them, `output::SceneIdentity`).
pub fn load_scene_table(path: &Path, overrides: &[String]) -> Result<toml::Table, SceneError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| SceneError::new(&file, format!("cannot read: {e}")))?;
    scene_table(&text, &file, overrides)
}

/// The table of scene text `text` of `file` after `overrides`. An override under
/// `materials.NAME` where the scene has no material `NAME` is an error naming the scene's
/// materials (a typo would otherwise create a material without a `law`).
fn scene_table(text: &str, file: &str, overrides: &[String]) -> Result<toml::Table, SceneError> {
    let mut table: toml::Table = toml::from_str(text).map_err(|e| SceneError::new(file, e.to_string()))?;
    let materials: Vec<String> =
        table.get("materials").and_then(toml::Value::as_table).map_or_else(Vec::new, |m| m.keys().cloned().collect());
    for o in overrides {
        if let Some(name) = o.strip_prefix("materials.").and_then(|rest| rest.split(['.', '=']).next())
            && !materials.iter().any(|m| m == name)
        {
            let known = if materials.is_empty() { "none".to_string() } else { materials.join(", ") };
            return Err(SceneError::new(
                format!("--set {o}"),
                format!(
                    "the scene has no material `{name}` (its materials: {known}){}",
                    super::suggest::did_you_mean(name, materials.iter().map(String::as_str))
                ),
            ));
        }
        apply_override(&mut table, o).map_err(|m| SceneError::new(format!("--set {o}"), m))?;
    }
    Ok(table)
}

/// Parses scene text. Without overrides, errors carry the line and column of the offending
/// key; with overrides, the document is edited as a table first and errors carry the key path.
pub fn parse_scene(text: &str, file: &str, overrides: &[String]) -> Result<Scene, SceneError> {
    if overrides.is_empty() {
        let de = toml::Deserializer::parse(text).map_err(|e| SceneError::new(file, e.to_string()))?;
        return serde_path_to_error::deserialize(de).map_err(|e| describe(file, &e));
    }
    let table = scene_table(text, file, overrides)?;
    serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| describe(file, &e))
}

/// A deserialisation error of `file` with its key path.
pub(crate) fn describe<E: std::fmt::Display>(file: &str, e: &serde_path_to_error::Error<E>) -> SceneError {
    let path = e.path().to_string();
    let inner = e.inner().to_string();
    if path.is_empty() || path == "." {
        return SceneError::new(file, inner);
    }
    // An error of a deserialised table (after `--set`) ends with "\nin `KEY`", which repeats the
    // key path given in front.
    let inner = inner.trim_end();
    let inner = inner.rsplit_once('\n').filter(|(_, last)| last.starts_with("in `")).map_or(inner, |(head, _)| head);
    SceneError::new(file, format!("at key `{path}`: {inner}"))
}

/// Directory that relative paths in a scene are resolved against.
pub fn scene_dir(path: &Path) -> PathBuf {
    path.parent().map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}
