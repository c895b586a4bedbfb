//! Registering a loaded library's laws into a [`Registry`], and the loader that scenes use.

use crate::library::{PluginLibrary, open};
use std::path::Path;
use std::sync::Arc;
use strata::plugin::{Factory, NamedLaw, Plugin, PluginKind, Registry};

/// The group of laws of one library (group name: `<declared name> (<file name>)`).
struct LibraryGroup<'a> {
    library: &'a PluginLibrary,
    group: String,
}

impl Plugin for LibraryGroup<'_> {
    fn name(&self) -> &str {
        &self.group
    }
    fn register(&self, registry: &mut Registry) {
        for m in &self.library.materials {
            let entry = m.clone();
            registry.register(
                m.name,
                m.description,
                m.params.clone(),
                Factory::Material(Box::new(move |params, context| {
                    let law = entry.configure(params, context)?;
                    Ok(Arc::new(NamedLaw { name: entry.name.to_string(), law: Arc::new(law) }))
                })),
            );
        }
        for a in &self.library.agings {
            let entry = a.clone();
            registry.register(
                a.name,
                a.description,
                a.params.clone(),
                Factory::Aging(Box::new(move |params| Ok(Arc::new(entry.configure(params)?)))),
            );
        }
    }
}

/// Loads the library at `path` ([`open`]) and registers its laws under the names they export. A
/// name that is already registered (by another group, e.g. a built-in) is an error: a library
/// cannot silently replace a law.
pub fn register_library(registry: &mut Registry, path: &Path) -> Result<(), String> {
    let library = open(path).map_err(|e| e.to_string())?;
    let file =
        library.path.file_name().map_or_else(|| library.path.display().to_string(), |f| f.to_string_lossy().into());
    let names = library
        .materials
        .iter()
        .map(|m| (PluginKind::Material, m.name))
        .chain(library.agings.iter().map(|a| (PluginKind::Aging, a.name)));
    for (kind, name) in names {
        if let Ok((info, _)) = registry.get(kind, name) {
            return Err(format!(
                "plugin library {}: its {kind} law `{name}` is already registered by `{}`; rename it",
                library.path.display(),
                info.group
            ));
        }
    }
    registry.add_plugin(&LibraryGroup { library: &library, group: format!("{} ({file})", library.name) });
    Ok(())
}

/// Installs [`register_library`] as the registry's library loader, so that the `libraries` of
/// scenes and material files are loaded ([`strata::scene::load_libraries`]).
pub fn install(registry: &mut Registry) -> &mut Registry {
    registry.set_library_loader(Arc::new(|path, registry| register_library(registry, path)))
}
