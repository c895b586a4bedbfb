//! The parameter table of a registry as Markdown, for docs/scenes.md ("Built-in plugins"),
//! whose copy a test keeps equal to the table of the built-in registry, so that the list of
//! plugins and parameters in the documentation cannot go stale.

use super::Registry;

/// One row per parameter (`none` for a plugin without parameters), grouped by plugin, in the
/// registry's order: `| kind | name | parameter | unit | allowed | default |`, the kind and name
/// only on a plugin's first row. `|` in a cell is escaped.
pub fn markdown_table(registry: &Registry) -> String {
    let cell = |s: &str| s.replace('|', "\\|");
    let mut out = String::from("| kind | name | parameter | unit | allowed | default |\n|---|---|---|---|---|---|\n");
    for (kind, info) in registry.list() {
        let head = format!("| {kind} | `{}` |", info.name);
        if info.params.is_empty() {
            out.push_str(&format!("{head} none | | | |\n"));
        }
        for (i, p) in info.params.iter().enumerate() {
            let lead = if i == 0 { head.clone() } else { "| | |".to_string() };
            out.push_str(&format!(
                "{lead} `{}` ({}) | {} | {} | {} |\n",
                p.name,
                cell(p.description),
                cell(p.unit),
                cell(&p.allowed()),
                cell(&p.default_text())
            ));
        }
    }
    out
}
