//! Plugins and the registry: names used in scenes → factories with a parameter schema.
//!
//! Every factory owns a schema ([`ParamSpec`]: name, unit, description, allowed range, default);
//! `strata plugins` prints it and scenes are validated against it before anything runs. A
//! [`Plugin`] registers a group of factories (the built-ins are one group, a user crate adds its
//! own).

use super::{AgingLaw, LinearSolver, MaterialModel, Remesher, TimeIntegrator, Tying};
use std::collections::BTreeMap;
use std::fmt;
use std::sync::Arc;

/// The extension point a factory builds for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PluginKind {
    /// [`super::MaterialLaw`]
    Material,
    /// [`AgingLaw`]
    Aging,
    /// [`TimeIntegrator`]
    Integrator,
    /// [`LinearSolver`]
    LinearSolver,
    /// [`Remesher`]
    Remesher,
    /// [`Tying`]
    Tying,
}

impl fmt::Display for PluginKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            Self::Material => "material",
            Self::Aging => "aging",
            Self::Integrator => "integrator",
            Self::LinearSolver => "linear_solver",
            Self::Remesher => "remesher",
            Self::Tying => "tying",
        };
        f.write_str(s)
    }
}

/// What values a parameter admits.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamRange {
    /// A real number in `[min, max]` (bounds optional); `exclusive_min` makes the lower bound strict.
    Number {
        /// Lower bound.
        min: Option<f64>,
        /// Whether the lower bound itself is excluded (e.g. moduli must be `> 0`).
        exclusive_min: bool,
        /// Upper bound (inclusive).
        max: Option<f64>,
    },
    /// One of the listed words.
    Choice(&'static [&'static str]),
    /// A file path; relative paths are resolved against the scene's directory.
    Path,
    /// Free text (e.g. the name of a mesh set), non-empty; the plugin checks its meaning.
    Text,
}

/// Default value of a parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamDefault {
    /// Required: no default.
    Required,
    /// A number.
    Number(f64),
    /// A word (for [`ParamRange::Choice`] and [`ParamRange::Text`]).
    Word(&'static str),
}

/// Schema of one parameter of a factory.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSpec {
    /// Key in the scene.
    pub name: &'static str,
    /// SI unit ("Pa", "kg/m^3", "1", ...).
    pub unit: &'static str,
    /// One-line description.
    pub description: &'static str,
    /// Allowed values.
    pub range: ParamRange,
    /// Default.
    pub default: ParamDefault,
}

impl ParamSpec {
    /// A required number with optional bounds.
    pub fn number(name: &'static str, unit: &'static str, description: &'static str) -> Self {
        Self {
            name,
            unit,
            description,
            range: ParamRange::Number { min: None, exclusive_min: false, max: None },
            default: ParamDefault::Required,
        }
    }
    /// A required file path.
    pub fn path(name: &'static str, description: &'static str) -> Self {
        Self { name, unit: "-", description, range: ParamRange::Path, default: ParamDefault::Required }
    }
    /// A required free text (e.g. a mesh set name); [`ParamSpec::default_word`] makes it optional.
    pub fn text(name: &'static str, description: &'static str) -> Self {
        Self { name, unit: "-", description, range: ParamRange::Text, default: ParamDefault::Required }
    }
    /// A word out of `choices`.
    pub fn choice(name: &'static str, description: &'static str, choices: &'static [&'static str]) -> Self {
        Self { name, unit: "-", description, range: ParamRange::Choice(choices), default: ParamDefault::Required }
    }
    /// Requires the value to be `> 0`.
    pub fn positive(mut self) -> Self {
        self.range = ParamRange::Number { min: Some(0.0), exclusive_min: true, max: self.max() };
        self
    }
    /// Requires the value to be `>= 0`.
    pub fn non_negative(mut self) -> Self {
        self.range = ParamRange::Number { min: Some(0.0), exclusive_min: false, max: self.max() };
        self
    }
    /// Requires the value to lie in `[min, max]`.
    pub fn within(mut self, min: f64, max: f64) -> Self {
        self.range = ParamRange::Number { min: Some(min), exclusive_min: false, max: Some(max) };
        self
    }
    /// Sets a numeric default.
    pub fn default_number(mut self, v: f64) -> Self {
        self.default = ParamDefault::Number(v);
        self
    }
    /// Sets a word default.
    pub fn default_word(mut self, v: &'static str) -> Self {
        self.default = ParamDefault::Word(v);
        self
    }
    fn max(&self) -> Option<f64> {
        match self.range {
            ParamRange::Number { max, .. } => max,
            ParamRange::Choice(_) | ParamRange::Path | ParamRange::Text => None,
        }
    }

    /// Human-readable allowed range, e.g. "> 0", "in [-0.3333, 0]", "one of: a, b".
    pub fn allowed(&self) -> String {
        match &self.range {
            ParamRange::Number { min, exclusive_min, max } => match (min, max) {
                (None, None) => "any real number".into(),
                (Some(lo), None) => format!("{} {lo}", if *exclusive_min { ">" } else { ">=" }),
                (None, Some(hi)) => format!("<= {hi}"),
                (Some(lo), Some(hi)) => format!("in {}{lo}, {hi}]", if *exclusive_min { "(" } else { "[" }),
            },
            ParamRange::Choice(c) => format!("one of: {}", c.join(", ")),
            ParamRange::Path => "a file path (relative to the scene)".into(),
            ParamRange::Text => "any non-empty text".into(),
        }
    }

    /// The default, printed.
    pub fn default_text(&self) -> String {
        match self.default {
            ParamDefault::Required => "required".into(),
            ParamDefault::Number(v) => format!("{v}"),
            ParamDefault::Word(w) => w.into(),
        }
    }
}

/// Validated parameter values of one factory.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Params {
    numbers: BTreeMap<String, f64>,
    words: BTreeMap<String, String>,
}

impl Params {
    /// A numeric parameter (validated against the schema, so present).
    pub fn number(&self, name: &str) -> f64 {
        self.numbers.get(name).copied().unwrap_or_else(|| panic!("parameter `{name}` is not in the schema"))
    }
    /// A numeric parameter, `None` when the schema has no such parameter (for checks that apply
    /// to any law having, e.g., a `density`).
    pub fn get_number(&self, name: &str) -> Option<f64> {
        self.numbers.get(name).copied()
    }
    /// A word parameter (validated against the schema, so present).
    pub fn word(&self, name: &str) -> &str {
        self.words.get(name).map(String::as_str).unwrap_or_else(|| panic!("parameter `{name}` is not in the schema"))
    }
    /// Sets a number (for programmatic construction, e.g. tests).
    pub fn with(mut self, name: &str, v: f64) -> Self {
        self.numbers.insert(name.into(), v);
        self
    }
    /// Sets a word or path (for programmatic construction, e.g. tests).
    pub fn with_word(mut self, name: &str, v: &str) -> Self {
        self.words.insert(name.into(), v.into());
        self
    }
    /// Resolves the relative path parameters of `info`'s schema against `dir`.
    pub fn resolve_paths(&mut self, info: &PluginInfo, dir: &std::path::Path) {
        for spec in info.params.iter().filter(|p| p.range == ParamRange::Path) {
            if let Some(w) = self.words.get_mut(spec.name) {
                let p = std::path::Path::new(w.as_str());
                if p.is_relative() {
                    *w = dir.join(p).display().to_string();
                }
            }
        }
    }
}

/// A factory function: validated parameters → a configured plugin object.
pub type FactoryFn<T> = Box<dyn Fn(&Params) -> Result<T, String> + Send + Sync>;

/// What a material factory receives besides its parameters: the scene's choices that change
/// the law's behaviour.
#[derive(Clone, Default)]
pub struct MaterialContext {
    /// The aging law of this material (`[materials.NAME.aging]`), when `effects.aging` is on.
    pub aging: Option<Arc<dyn AgingLaw>>,
    /// Whether `effects.viscoplasticity` is on (a viscoplastic law stays elastic otherwise).
    pub viscoplasticity: bool,
}

/// A material factory: parameters and context → a configured law.
pub type MaterialFactoryFn =
    Box<dyn Fn(&Params, &MaterialContext) -> Result<Arc<dyn MaterialModel>, String> + Send + Sync>;

/// Factory functions, one variant per extension point.
pub enum Factory {
    /// Builds a configured material law.
    Material(MaterialFactoryFn),
    /// Builds an aging law.
    Aging(FactoryFn<Arc<dyn AgingLaw>>),
    /// Builds a time integrator.
    Integrator(FactoryFn<Box<dyn TimeIntegrator>>),
    /// Builds a linear solver.
    LinearSolver(FactoryFn<Box<dyn LinearSolver>>),
    /// Builds a remesher.
    Remesher(FactoryFn<Box<dyn Remesher>>),
    /// Builds a tying algorithm.
    Tying(FactoryFn<Box<dyn Tying>>),
}

impl Factory {
    /// The extension point of this factory.
    pub fn kind(&self) -> PluginKind {
        match self {
            Self::Material(_) => PluginKind::Material,
            Self::Aging(_) => PluginKind::Aging,
            Self::Integrator(_) => PluginKind::Integrator,
            Self::LinearSolver(_) => PluginKind::LinearSolver,
            Self::Remesher(_) => PluginKind::Remesher,
            Self::Tying(_) => PluginKind::Tying,
        }
    }
}

/// Description of one registered factory.
#[derive(Debug, Clone)]
pub struct PluginInfo {
    /// Name used in scenes.
    pub name: &'static str,
    /// Plugin group that registered it.
    pub group: String,
    /// One-paragraph description (what it implements, with the equation reference).
    pub description: &'static str,
    /// Parameter schema.
    pub params: Vec<ParamSpec>,
}

impl PluginInfo {
    /// Validates a scene table against the schema. `key_path` (e.g.
    /// `materials.concrete.parameters`) prefixes every error message.
    pub fn validate(&self, table: Option<&toml::Table>, key_path: &str) -> Result<Params, String> {
        let empty = toml::Table::new();
        let table = table.unwrap_or(&empty);
        for key in table.keys() {
            if !self.params.iter().any(|p| p.name == key) {
                let allowed: Vec<&str> = self.params.iter().map(|p| p.name).collect();
                return Err(format!(
                    "`{key_path}.{key}`: unknown parameter of `{}`; allowed: {}",
                    self.name,
                    if allowed.is_empty() { "none".to_string() } else { allowed.join(", ") }
                ));
            }
        }
        let mut params = Params::default();
        for spec in &self.params {
            let path = format!("{key_path}.{}", spec.name);
            match (&spec.range, table.get(spec.name)) {
                (ParamRange::Number { min, exclusive_min, max }, value) => {
                    let v = match (value, &spec.default) {
                        (Some(toml::Value::Float(v)), _) => *v,
                        (Some(toml::Value::Integer(v)), _) => *v as f64,
                        (Some(other), _) => {
                            return Err(format!("`{path}`: expected a number ({}), got {other}", spec.unit));
                        }
                        (None, ParamDefault::Number(d)) => *d,
                        (None, _) => {
                            return Err(format!(
                                "`{path}` is required: {} ({}, {})",
                                spec.description,
                                spec.unit,
                                spec.allowed()
                            ));
                        }
                    };
                    let below = min.is_some_and(|lo| if *exclusive_min { v <= lo } else { v < lo });
                    let above = max.is_some_and(|hi| v > hi);
                    if !v.is_finite() || below || above {
                        return Err(format!(
                            "`{path}` = {v} is out of range: must be {} ({})",
                            spec.allowed(),
                            spec.unit
                        ));
                    }
                    params.numbers.insert(spec.name.into(), v);
                }
                (ParamRange::Choice(choices), value) => {
                    let w = match (value, &spec.default) {
                        (Some(toml::Value::String(s)), _) => s.clone(),
                        (Some(other), _) => return Err(format!("`{path}`: expected a word, got {other}")),
                        (None, ParamDefault::Word(d)) => d.to_string(),
                        (None, _) => return Err(format!("`{path}` is required ({})", spec.allowed())),
                    };
                    if !choices.contains(&w.as_str()) {
                        return Err(format!("`{path}` = \"{w}\" is not allowed: must be {}", spec.allowed()));
                    }
                    params.words.insert(spec.name.into(), w);
                }
                (ParamRange::Path, value) => {
                    let w = match value {
                        Some(toml::Value::String(s)) if !s.is_empty() => s.clone(),
                        Some(other) => return Err(format!("`{path}`: expected a file path, got {other}")),
                        None => return Err(format!("`{path}` is required: {}", spec.description)),
                    };
                    params.words.insert(spec.name.into(), w);
                }
                (ParamRange::Text, value) => {
                    let w = match (value, &spec.default) {
                        (Some(toml::Value::String(s)), _) if !s.is_empty() => s.clone(),
                        (Some(other), _) => return Err(format!("`{path}`: expected a non-empty string, got {other}")),
                        (None, ParamDefault::Word(d)) => d.to_string(),
                        (None, _) => return Err(format!("`{path}` is required: {}", spec.description)),
                    };
                    params.words.insert(spec.name.into(), w);
                }
            }
        }
        Ok(params)
    }

    /// Parameters with their defaults only (for programmatic use).
    pub fn defaults(&self) -> Result<Params, String> {
        self.validate(None, self.name)
    }
}

/// A group of factories registered together.
pub trait Plugin {
    /// Group name, e.g. "strata-builtin".
    fn name(&self) -> &str;
    /// Registers the group's factories.
    fn register(&self, registry: &mut Registry);
}

/// Loads the plugin library at a path into a registry (registering its laws). The core knows no
/// library format: `strata-dylib` installs its C-ABI loader with [`Registry::set_library_loader`].
pub type LibraryLoader = Arc<dyn Fn(&std::path::Path, &mut Registry) -> Result<(), String> + Send + Sync>;

/// Maps `(kind, name)` to a factory and its schema.
#[derive(Default)]
pub struct Registry {
    entries: BTreeMap<(PluginKind, &'static str), (PluginInfo, Factory)>,
    current_group: String,
    library_loader: Option<LibraryLoader>,
    libraries: Vec<std::path::PathBuf>,
    process_scripts: Option<Arc<dyn crate::process::ProcessScripts>>,
}

impl Registry {
    /// An empty registry.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds every factory of a plugin group.
    pub fn add_plugin(&mut self, plugin: &dyn Plugin) -> &mut Self {
        self.current_group = plugin.name().to_string();
        plugin.register(self);
        self
    }

    /// Registers one factory. A second registration of the same kind and name replaces the first
    /// (so a user group can override a built-in).
    pub fn register(
        &mut self,
        name: &'static str,
        description: &'static str,
        params: Vec<ParamSpec>,
        factory: Factory,
    ) {
        let info = PluginInfo { name, group: self.current_group.clone(), description, params };
        self.entries.insert((factory.kind(), name), (info, factory));
    }

    /// Installs the loader of plugin libraries used by [`Registry::load_library`] (scenes' and
    /// material files' `libraries` key).
    pub fn set_library_loader(&mut self, loader: LibraryLoader) -> &mut Self {
        self.library_loader = Some(loader);
        self
    }

    /// Installs the host of process scripts (nozzle paths and inlet rates named by scenes), e.g.
    /// strata-script's rhai host; without one a scene naming a script is an error.
    pub fn set_process_scripts(&mut self, scripts: Arc<dyn crate::process::ProcessScripts>) -> &mut Self {
        self.process_scripts = Some(scripts);
        self
    }

    /// The installed host of process scripts.
    pub fn process_scripts(&self) -> Option<&dyn crate::process::ProcessScripts> {
        self.process_scripts.as_deref()
    }

    /// Loads the plugin library at `path` with the installed loader, registering its laws; a
    /// library already loaded into this registry (same canonical path) is not loaded again.
    pub fn load_library(&mut self, path: &std::path::Path) -> Result<(), String> {
        if self.has_library(path) {
            return Ok(());
        }
        let loader = self.library_loader.clone().ok_or_else(|| {
            format!(
                "cannot load plugin library {}: this program has no library loader (a program using the \
                 strata crate installs one with strata_dylib::install; the strata binary has it)",
                path.display()
            )
        })?;
        loader(path, self)?;
        self.libraries.push(canonical(path));
        Ok(())
    }

    /// Whether the library at `path` has been loaded into this registry.
    pub fn has_library(&self, path: &std::path::Path) -> bool {
        self.libraries.contains(&canonical(path))
    }

    /// The libraries loaded into this registry (canonical paths), in loading order.
    pub fn libraries(&self) -> &[std::path::PathBuf] {
        &self.libraries
    }

    /// All registered factories, sorted by kind and name.
    pub fn list(&self) -> impl Iterator<Item = (PluginKind, &PluginInfo)> {
        self.entries.iter().map(|((k, _), (info, _))| (*k, info))
    }

    /// The factory of `kind` named `name`, or an error listing what is available.
    pub fn get(&self, kind: PluginKind, name: &str) -> Result<(&PluginInfo, &Factory), String> {
        self.entries.iter().find(|((k, n), _)| *k == kind && *n == name).map(|(_, (i, f))| (i, f)).ok_or_else(|| {
            let names: Vec<&str> = self.entries.keys().filter(|(k, _)| *k == kind).map(|(_, n)| *n).collect();
            format!(
                "no {kind} plugin named `{name}`; available: {}",
                if names.is_empty() { "none registered".to_string() } else { names.join(", ") }
            )
        })
    }

    /// Builds a material from a validated parameter table and its context.
    pub fn material(
        &self,
        name: &str,
        params: &Params,
        context: &MaterialContext,
    ) -> Result<Arc<dyn MaterialModel>, String> {
        match self.get(PluginKind::Material, name)?.1 {
            Factory::Material(f) => f(params, context),
            _ => unreachable!("entries are keyed by kind"),
        }
    }

    /// Builds an aging law.
    pub fn aging(&self, name: &str, params: &Params) -> Result<Arc<dyn AgingLaw>, String> {
        match self.get(PluginKind::Aging, name)?.1 {
            Factory::Aging(f) => f(params),
            _ => unreachable!("entries are keyed by kind"),
        }
    }

    /// Builds a time integrator.
    pub fn integrator(&self, name: &str, params: &Params) -> Result<Box<dyn TimeIntegrator>, String> {
        match self.get(PluginKind::Integrator, name)?.1 {
            Factory::Integrator(f) => f(params),
            _ => unreachable!("entries are keyed by kind"),
        }
    }

    /// Builds a linear solver.
    pub fn linear_solver(&self, name: &str, params: &Params) -> Result<Box<dyn LinearSolver>, String> {
        match self.get(PluginKind::LinearSolver, name)?.1 {
            Factory::LinearSolver(f) => f(params),
            _ => unreachable!("entries are keyed by kind"),
        }
    }

    /// Builds a remesher.
    pub fn remesher(&self, name: &str, params: &Params) -> Result<Box<dyn Remesher>, String> {
        match self.get(PluginKind::Remesher, name)?.1 {
            Factory::Remesher(f) => f(params),
            _ => unreachable!("entries are keyed by kind"),
        }
    }

    /// Builds a tying algorithm.
    pub fn tying(&self, name: &str, params: &Params) -> Result<Box<dyn Tying>, String> {
        match self.get(PluginKind::Tying, name)?.1 {
            Factory::Tying(f) => f(params),
            _ => unreachable!("entries are keyed by kind"),
        }
    }
}

/// The canonical form of `path` when it exists, else `path` itself.
fn canonical(path: &std::path::Path) -> std::path::PathBuf {
    path.canonicalize().unwrap_or_else(|_| path.to_path_buf())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info() -> PluginInfo {
        PluginInfo {
            name: "law",
            group: "test".into(),
            description: "",
            params: vec![
                ParamSpec::number("shear_modulus", "Pa", "G").positive(),
                ParamSpec::number("alpha", "1", "a").within(-1.0 / 3.0, 0.0).default_number(-0.1),
            ],
        }
    }

    #[test]
    fn validation_names_key_and_range() {
        let t: toml::Table = toml::from_str("shear_modulus = -3.0").unwrap();
        let e = info().validate(Some(&t), "materials.m.parameters").unwrap_err();
        assert!(e.contains("materials.m.parameters.shear_modulus") && e.contains("> 0"), "{e}");
        let t: toml::Table = toml::from_str("shear_modulos = 3.0").unwrap();
        let e = info().validate(Some(&t), "p").unwrap_err();
        assert!(e.contains("`p.shear_modulos`") && e.contains("allowed: shear_modulus, alpha"), "{e}");
        let e = info().validate(None, "p").unwrap_err();
        assert!(e.contains("`p.shear_modulus` is required"), "{e}");
        let t: toml::Table = toml::from_str("shear_modulus = 3").unwrap();
        let p = info().validate(Some(&t), "p").unwrap();
        assert_eq!(p.number("shear_modulus"), 3.0);
        assert_eq!(p.number("alpha"), -0.1);
    }

    #[test]
    fn text_parameters_take_any_non_empty_string() {
        let info = PluginInfo {
            name: "tie",
            group: "test".into(),
            description: "",
            params: vec![ParamSpec::text("target", "target set"), ParamSpec::text("mode", "m").default_word("auto")],
        };
        let t: toml::Table = toml::from_str("target = \"upper.bottom\"").unwrap();
        let p = info.validate(Some(&t), "tying.parameters").unwrap();
        assert_eq!((p.word("target"), p.word("mode")), ("upper.bottom", "auto"));
        let e = info.validate(None, "tying.parameters").unwrap_err();
        assert!(e.contains("`tying.parameters.target` is required: target set"), "{e}");
        for bad in ["target = \"\"", "target = 3"] {
            let t: toml::Table = toml::from_str(bad).unwrap();
            let e = info.validate(Some(&t), "p").unwrap_err();
            assert!(e.contains("`p.target`: expected a non-empty string"), "{e}");
        }
        assert_eq!(info.params[0].allowed(), "any non-empty text");
    }
}
