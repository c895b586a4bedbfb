//! `strata plugins [NAME]`: the registry and the parameter schemas.

use crate::Failure;
use std::path::PathBuf;
use strata::plugin::Registry;

/// Lists every registered plugin (after loading `libraries`), or prints the parameter table of
/// `name`.
pub fn plugins(name: Option<&str>, libraries: &[PathBuf], mut registry: Registry) -> Result<(), Failure> {
    for library in libraries {
        registry.load_library(library).map_err(|message| Failure { status: crate::exit::INVALID_INPUT, message })?;
    }
    let Some(name) = name else {
        println!("{:<14} {:<22} {:<16} description", "kind", "name", "group");
        for (kind, info) in registry.list() {
            let first = info.description.split(". ").next().unwrap_or("");
            println!("{:<14} {:<22} {:<16} {first}", kind.to_string(), info.name, info.group);
        }
        return Ok(());
    };
    let matches: Vec<_> = registry.list().filter(|(_, i)| i.name == name).collect();
    if matches.is_empty() {
        let names: Vec<&str> = registry.list().map(|(_, i)| i.name).collect();
        return Err(Failure {
            status: crate::exit::INVALID_INPUT,
            message: format!("no plugin named `{name}`; available: {}", names.join(", ")),
        });
    }
    for (kind, info) in matches {
        println!("{} ({kind}, group {})", info.name, info.group);
        println!("{}\n", info.description);
        if info.params.is_empty() {
            println!("no parameters");
            continue;
        }
        let width = |f: &dyn Fn(&strata::plugin::ParamSpec) -> String, title: &str| {
            info.params.iter().map(|p| f(p).chars().count()).chain([title.len()]).max().unwrap_or(0)
        };
        let (wn, wu, wa, wd) = (
            width(&|p| p.name.to_string(), "parameter"),
            width(&|p| p.unit.to_string(), "unit"),
            width(&|p| p.allowed(), "allowed"),
            width(&|p| p.default_text(), "default"),
        );
        println!("{:<wn$} {:<wu$} {:<wa$} {:<wd$} description", "parameter", "unit", "allowed", "default");
        for p in &info.params {
            println!(
                "{:<wn$} {:<wu$} {:<wa$} {:<wd$} {}",
                p.name,
                p.unit,
                p.allowed(),
                p.default_text(),
                p.description
            );
        }
    }
    Ok(())
}
