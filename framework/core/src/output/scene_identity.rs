//! Which scene a checkpoint belongs to, and what changed when a resumed run's scene is another.
//!
//! The identity is made of the scene's *values*: the TOML table after the `--set` overrides,
//! flattened to one `dotted.key = value` line per leaf, sorted by key. Comments, formatting and
//! key order therefore do not change it, and neither do the keys in [`RESUMABLE_KEYS`] (how often
//! checkpoints are written), which a resumed run may set differently. Any other change of a value
//! does, and [`SceneIdentity::changes`] names each changed key with its two values.

use std::collections::BTreeMap;

/// Keys that may differ between a run and its resume: they decide when checkpoints are written,
/// not what is computed.
pub const RESUMABLE_KEYS: &[&str] = &["output.checkpoint_every", "output.checkpoint_minutes"];

/// FNV-1a, 64 bits: a stable hash of the scene values and of checkpoint payloads (any change of a
/// single byte changes it).
pub(super) fn fnv1a(bytes: impl IntoIterator<Item = u8>, mut hash: u64) -> u64 {
    for b in bytes {
        hash = (hash ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

/// Initial value of [`fnv1a`].
pub(super) const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// Which scene a checkpoint belongs to: a resumed run must have the same scene values.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SceneIdentity {
    /// The scene file as given on the command line (for messages).
    pub scene: String,
    /// The `--set` overrides, in order (for messages).
    pub overrides: Vec<String>,
    /// The scene values, one `dotted.key = value` line per leaf, sorted by key, without
    /// [`RESUMABLE_KEYS`].
    pub values: String,
    /// FNV-1a 64 of `values`.
    pub hash: u64,
}

impl SceneIdentity {
    /// The identity of scene file `scene` whose table, after `overrides`, is `table`.
    pub fn new(scene: &str, table: &toml::Table, overrides: &[String]) -> Self {
        let mut leaves = BTreeMap::new();
        flatten(table, "", &mut leaves);
        let values: String = leaves
            .iter()
            .filter(|(key, _)| !RESUMABLE_KEYS.contains(&key.as_str()))
            .map(|(key, value)| format!("{key} = {value}\n"))
            .collect();
        let hash = fnv1a(values.bytes(), FNV_OFFSET);
        Self { scene: scene.to_string(), overrides: overrides.to_vec(), values, hash }
    }

    /// `scene` with its `--set` overrides: for messages.
    pub fn describe(&self) -> String {
        let sets: String = self.overrides.iter().map(|o| format!(" --set {o}")).collect();
        format!("`{}`{sets}", self.scene)
    }

    /// Every key whose value differs between `self` (the checkpoint's scene) and `now`, as
    /// ``"`key`: OLD → NOW"`` (`(none)` for a key only one of them has), sorted by key.
    pub fn changes(&self, now: &SceneIdentity) -> Vec<String> {
        let (before, after) = (leaves(&self.values), leaves(&now.values));
        let keys: std::collections::BTreeSet<&str> = before.keys().chain(after.keys()).copied().collect();
        keys.into_iter()
            .filter(|key| before.get(key) != after.get(key))
            .map(|key| {
                let show = |v: Option<&&str>| v.map_or_else(|| "(none)".to_string(), |v| v.to_string());
                format!("`{key}`: {} → {}", show(before.get(key)), show(after.get(key)))
            })
            .collect()
    }
}

/// The `key = value` lines of [`SceneIdentity::values`] as a map.
fn leaves(values: &str) -> BTreeMap<&str, &str> {
    values.lines().filter_map(|line| line.split_once(" = ")).collect()
}

/// Adds the leaves of `table` under `prefix` to `out`: tables and arrays of tables by key path
/// (`boundary.0.set`), every other value as its TOML text (arrays of numbers inline).
fn flatten(table: &toml::Table, prefix: &str, out: &mut BTreeMap<String, String>) {
    for (key, value) in table {
        let path = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
        match value {
            toml::Value::Table(t) => flatten(t, &path, out),
            toml::Value::Array(items) if !items.is_empty() && items.iter().all(toml::Value::is_table) => {
                for (i, item) in items.iter().enumerate() {
                    if let toml::Value::Table(t) = item {
                        flatten(t, &format!("{path}.{i}"), out);
                    }
                }
            }
            other => {
                out.insert(path, other.to_string());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn identity(text: &str) -> SceneIdentity {
        SceneIdentity::new("scene.toml", &toml::from_str(text).unwrap(), &[])
    }

    #[test]
    fn comments_formatting_order_and_checkpoint_keys_do_not_change_the_identity() {
        let a = identity("[time]\ndt = 0.1\nend = 1.0\n[output]\nevery = 2\ncheckpoint_every = 5\n");
        let b = identity(
            "# a comment\n[output]\ncheckpoint_minutes = 3.0\nevery   = 2 # two\n\n[time]\nend = 1.0\ndt = 0.1\n",
        );
        assert_eq!(a.hash, b.hash);
        assert!(a.changes(&b).is_empty());
    }

    #[test]
    fn changed_added_and_removed_keys_are_named_with_both_values() {
        let a = identity("[time]\ndt = 0.1\n[[boundary]]\nset = \"bottom\"\n[mesh]\ndivisions = [4, 2]\n");
        let b = identity("[time]\ndt = 0.05\nend = 2.0\n[[boundary]]\nset = \"top\"\n[mesh]\ndivisions = [4, 2]\n");
        assert_ne!(a.hash, b.hash);
        assert_eq!(
            a.changes(&b),
            ["`boundary.0.set`: \"bottom\" → \"top\"", "`time.dt`: 0.1 → 0.05", "`time.end`: (none) → 2.0"]
        );
    }
}
