//! Default output directories.

use std::path::{Path, PathBuf};

/// `out/<file stem>/`, or `out/<parent directory>/` when the stem is `generic` (so
/// `examples/01_elastic_wall/scene.toml` with `generic = "scene"` → `out/01_elastic_wall/`).
pub fn default_out_dir(file: &Path, generic: &str) -> PathBuf {
    let stem = file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| generic.into());
    let name = if stem == generic {
        file.canonicalize()
            .ok()
            .and_then(|p| p.parent().and_then(|d| d.file_name()).map(|n| n.to_string_lossy().into_owned()))
            .unwrap_or(stem)
    } else {
        stem
    };
    PathBuf::from("out").join(name)
}
