//! The `MATERIAL.toml` of the point driver: one material law with its parameters.
//!
//! ```toml
//! law = "log_strain_elastic"        # registry name of the material law
//! libraries = ["libmy_laws.so"]     # optional: plugin libraries (C ABI), relative to this file
//! viscoplasticity = true            # optional (default true): effects.viscoplasticity of a scene
//!
//! [parameters]                      # validated against the law's schema
//! bulk_modulus = 65.08e3
//! shear_modulus = 30.04e3
//! density = 2070.0
//!
//! [aging]                           # optional aging law
//! plugin = "NAME"
//! [aging.parameters]
//! ```
//!
//! Unknown keys are rejected; errors name the file and the line/column or the key path. Path
//! parameters are resolved against the material file's directory.

use crate::plugin::{MaterialModel, Registry};
use crate::scene::{PluginSpec, SceneError, scene_dir};
use serde::Deserialize;
use std::path::Path;
use std::sync::Arc;

/// A parsed `MATERIAL.toml`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialFile {
    /// Registry name of the material law.
    pub law: String,
    /// Plugin libraries (C ABI of `strata-dylib`), relative to the material file; loaded before
    /// the law is looked up ([`load_material_libraries`]).
    #[serde(default)]
    pub libraries: Vec<String>,
    /// Parameters, validated against the law's schema.
    #[serde(default)]
    pub parameters: toml::Table,
    /// The aging law (`plugin` and `parameters`), if any.
    pub aging: Option<PluginSpec>,
    /// Whether a viscoplastic law flows (a scene's `effects.viscoplasticity`); default true.
    #[serde(default = "yes")]
    pub viscoplasticity: bool,
}

fn yes() -> bool {
    true
}

/// Parses the text of a material file (`file` names it in the errors).
pub fn parse_material_file(text: &str, file: &str) -> Result<MaterialFile, SceneError> {
    let de = toml::Deserializer::parse(text).map_err(|e| SceneError::new(file, e.to_string()))?;
    serde_path_to_error::deserialize(de).map_err(|e| crate::scene::describe(file, &e))
}

/// Loads the plugin libraries of `spec` (read from `file`, relative to `dir`) into `registry`.
pub fn load_material_libraries(
    spec: &MaterialFile,
    file: &str,
    dir: &Path,
    registry: &mut Registry,
) -> Result<(), SceneError> {
    crate::scene::load_libraries(&spec.libraries, file, dir, registry)
}

/// Builds the configured law of `spec` (read from `file`; relative path parameters resolved
/// against `dir`), exactly as a scene builds one of its materials. Its `libraries` must have been
/// loaded into `registry` ([`load_material_libraries`]).
pub fn build_material(
    spec: &MaterialFile,
    file: &str,
    dir: &Path,
    registry: &Registry,
) -> Result<Arc<dyn MaterialModel>, SceneError> {
    crate::scene::check_libraries_loaded(&spec.libraries, dir, registry).map_err(|m| SceneError::new(file, m))?;
    crate::scene::build_material(
        registry,
        &spec.law,
        &spec.parameters,
        spec.aging.as_ref(),
        spec.viscoplasticity,
        dir,
        "",
    )
    .map_err(|m| SceneError::new(file, m))
}

/// Reads, validates and builds the material file at `path` (its `libraries` must already be
/// loaded into `registry`; [`load_material_with_libraries`] loads them).
pub fn load_material(path: &Path, registry: &Registry) -> Result<(MaterialFile, Arc<dyn MaterialModel>), SceneError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| SceneError::new(&file, format!("cannot read: {e}")))?;
    let spec = parse_material_file(&text, &file)?;
    let model = build_material(&spec, &file, &scene_dir(path), registry)?;
    Ok((spec, model))
}

/// Reads the material file at `path`, loads its `libraries` into `registry`, then validates and
/// builds the law.
pub fn load_material_with_libraries(
    path: &Path,
    registry: &mut Registry,
) -> Result<(MaterialFile, Arc<dyn MaterialModel>), SceneError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| SceneError::new(&file, format!("cannot read: {e}")))?;
    let spec = parse_material_file(&text, &file)?;
    load_material_libraries(&spec, &file, &scene_dir(path), registry)?;
    let model = build_material(&spec, &file, &scene_dir(path), registry)?;
    Ok((spec, model))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plugin::{Factory, NamedLaw, ParamSpec};

    fn registry() -> Registry {
        let mut r = Registry::new();
        r.register(
            "test_law",
            "test",
            vec![ParamSpec::number("mu", "Pa", "shear modulus").positive()],
            Factory::Material(Box::new(|p, c| {
                if !c.viscoplasticity {
                    return Err("needs viscoplasticity".into());
                }
                Ok(Arc::new(NamedLaw {
                    name: "test_law".into(),
                    law: Arc::new(crate::point::driver::tests::TestLaw { mu: p.number("mu"), fail_after: f64::MAX }),
                }))
            })),
        );
        r.register(
            "path_law",
            "test",
            vec![ParamSpec::path("table", "a data file")],
            Factory::Material(Box::new(|p, _| Err(format!("resolved to {}", p.word("table"))))),
        );
        r
    }

    fn build(text: &str) -> Result<Arc<dyn MaterialModel>, SceneError> {
        let spec = parse_material_file(text, "M.toml")?;
        build_material(&spec, "M.toml", Path::new("/data/dir"), &registry())
    }

    #[test]
    fn builds_a_valid_material() {
        let m = build("law = \"test_law\"\n[parameters]\nmu = 2.0\n").unwrap();
        assert_eq!(m.law_name(), "test_law");
        // viscoplasticity defaults to true; false reaches the factory.
        let e = build("law = \"test_law\"\nviscoplasticity = false\n[parameters]\nmu = 2\n").err().unwrap();
        assert!(e.message.contains("needs viscoplasticity"), "{e}");
    }

    #[test]
    fn errors_name_the_file_and_the_key() {
        let e = build("law = \"test_law\"\nmodel = 1\n").err().unwrap();
        assert_eq!(e.file, "M.toml");
        assert!(e.message.contains("model"), "{e}");
        let e = build("law = \"test_law\"\n[parameters]\nmu = 2\nnu = 0.3\n").err().unwrap();
        assert!(e.message.contains("`parameters.nu`") && e.message.contains("allowed: mu"), "{e}");
        let e = build("law = \"test_law\"\n[parameters]\nmu = -2\n").err().unwrap();
        assert!(e.message.contains("`parameters.mu`") && e.message.contains("> 0"), "{e}");
        let e = build("law = \"nope\"\n").err().unwrap();
        assert!(e.message.contains("`law`") && e.message.contains("test_law"), "{e}");
        let e = build("law = \"test_law\"\n[parameters]\nmu = 2\n[aging]\nplugin = \"x\"\n").err().unwrap();
        assert!(e.message.contains("`aging.plugin`"), "{e}");
        let e = build("law = \"test_law\"\n[aging]\nplugin = \"x\"\nparams = 1\n").err().unwrap();
        assert!(e.message.contains("aging") && e.message.contains("params"), "{e}");
        let e = build("law = \"test_law\"\n[parameters\n").err().unwrap();
        assert!(e.message.contains("line 2"), "{e}");
    }

    #[test]
    fn libraries_need_a_loader_and_must_be_loaded() {
        let e = build("law = \"test_law\"\nlibraries = [\"libx.so\"]\n[parameters]\nmu = 2\n").err().unwrap();
        assert!(e.message.contains("`libraries[0]` = \"libx.so\" is not loaded"), "{e}");
        let spec = parse_material_file("law = \"test_law\"\nlibraries = [\"libx.so\"]\n", "M.toml").unwrap();
        let mut r = registry();
        let e = load_material_libraries(&spec, "M.toml", Path::new("/data/dir"), &mut r).unwrap_err();
        assert!(e.message.contains("`libraries[0]`") && e.message.contains("no library loader"), "{e}");
        // A loader registers the library's laws; the same library is loaded once.
        let calls = Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let counter = calls.clone();
        r.set_library_loader(Arc::new(move |path, _registry| {
            counter.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
            assert!(path.ends_with("libx.so"));
            Ok(())
        }));
        load_material_libraries(&spec, "M.toml", Path::new("/data/dir"), &mut r).unwrap();
        load_material_libraries(&spec, "M.toml", Path::new("/data/dir"), &mut r).unwrap();
        assert_eq!(calls.load(std::sync::atomic::Ordering::SeqCst), 1);
        let spec =
            parse_material_file("law = \"test_law\"\nlibraries = [\"libx.so\"]\n[parameters]\nmu = 2\n", "M.toml")
                .unwrap();
        assert!(build_material(&spec, "M.toml", Path::new("/data/dir"), &r).is_ok());
    }

    #[test]
    fn resolves_path_parameters_against_the_file_directory() {
        let e = build("law = \"path_law\"\n[parameters]\ntable = \"t.csv\"\n").err().unwrap();
        let expected = Path::new("/data/dir").join("t.csv").display().to_string();
        assert!(e.message.contains(&expected), "{e}");
    }
}
