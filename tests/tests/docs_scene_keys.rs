//! The key tables of docs/scenes.md are the scene schema: every table whose header's first cell
//! ends in "key" lists, in its first column, exactly the fields the serde type of that table
//! accepts (`strata::scene::schema`, read by `serde_aux::serde_introspection`), and the
//! `pfem_2d` and `pfem_3d` tables exactly the parameters of the registered remeshers. A key added to the schema
//! without a line in the docs, a documented key the schema dropped, or a new key table without
//! an entry here fails the test.

use serde_aux::serde_introspection::serde_introspect;
use std::collections::BTreeSet;
use std::path::Path;
use strata::plugin::PluginKind;
use strata::scene::*;

/// A key table of the docs: the heading (or bold caption) above it and its documented keys.
struct KeyTable {
    caption: String,
    keys: BTreeSet<String>,
}

/// The key names of a first cell: every backticked word, with the TOML table brackets and a
/// `.NAME` placeholder removed (`[[probes]]` → `probes`, `[materials.NAME]` → `materials`).
fn keys_of(cell: &str) -> Vec<String> {
    cell.split('`')
        .skip(1)
        .step_by(2)
        .map(|k| k.trim_matches(['[', ']']).trim_end_matches(".NAME").to_string())
        .collect()
}

/// Every key table of `docs`, in order. Its caption is the first cell of its header when that
/// says more than "key", else the paragraph right above it when that is a bold caption or ends
/// in a colon, else the heading of its section.
fn key_tables(docs: &str) -> Vec<KeyTable> {
    let mut tables = Vec::new();
    let (mut section, mut lead) = (String::new(), String::new());
    let mut current: Option<KeyTable> = None;
    for line in docs.lines() {
        let Some(row) = line.strip_prefix('|') else {
            tables.extend(current.take());
            if let Some(heading) = line.strip_prefix("## ").or_else(|| line.strip_prefix("### ")) {
                section = heading.to_string();
                lead.clear();
            } else if !line.trim().is_empty() {
                lead = line.to_string();
            }
            continue;
        };
        let first = row.split('|').next().unwrap_or("").trim();
        match &mut current {
            None if first.ends_with("key") => {
                let caption = if first != "key" {
                    first.to_string()
                } else if lead.starts_with("**") || lead.ends_with(':') {
                    lead.clone()
                } else {
                    section.clone()
                };
                current = Some(KeyTable { caption, keys: BTreeSet::new() });
            }
            Some(table) if !first.starts_with("---") => table.keys.extend(keys_of(first)),
            _ => {}
        }
    }
    tables.extend(current);
    tables
}

fn fields(names: &[&str]) -> BTreeSet<String> {
    names.iter().map(|s| s.to_string()).collect()
}

#[test]
fn every_key_table_of_the_scene_docs_is_the_schema() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/scenes.md");
    let docs = std::fs::read_to_string(&path).expect("docs/scenes.md");
    let registry = strata_builtin::builtin_registry();
    let (pfem, _) = registry.get(PluginKind::Remesher, "pfem_2d").expect("pfem_2d is registered");
    let pfem: Vec<&str> = pfem.params.iter().map(|p| p.name).collect();
    let (pfem3d, _) = registry.get(PluginKind::Remesher, "pfem_3d").expect("pfem_3d is registered");
    let pfem3d: Vec<&str> = pfem3d.params.iter().map(|p| p.name).collect();
    // (caption starts with, the fields of its type)
    let expected: Vec<(&str, BTreeSet<String>)> = vec![
        ("Top level", fields(serde_introspect::<Scene>())),
        ("`[mesh]`", fields(serde_introspect::<MeshSpec>())),
        ("`[mesh.sweep]` key", fields(serde_introspect::<SweepSpec>())),
        ("`[activation]`", fields(serde_introspect::<ActivationSpec>())),
        ("`[materials.NAME]`", fields(serde_introspect::<MaterialSpec>())),
        ("`[effects]`", fields(serde_introspect::<Effects>())),
        ("`[gravity]`", fields(serde_introspect::<GravitySpec>())),
        ("`[[boundary]]`", fields(serde_introspect::<BoundarySpec>())),
        ("`[[loads]]`", fields(serde_introspect::<LoadSpec>())),
        ("`[time]`", fields(serde_introspect::<TimeSpec>())),
        ("**`[time.adaptive]`**", fields(serde_introspect::<AdaptiveSpec>())),
        ("`[solver]`", fields(serde_introspect::<SolverSpec>())),
        ("`[formulation]`", fields(serde_introspect::<FormulationSpec>())),
        ("`[output]`", fields(serde_introspect::<OutputSpec>())),
        ("`[[probes]]`", fields(serde_introspect::<ProbeSpec>())),
        ("`[remeshing]`", fields(serde_introspect::<RemeshingSpec>())),
        ("**`remeshing.bodies` entries**", fields(serde_introspect::<RemeshBodySpec>())),
        ("`[tying]` or `[[tying]]`", fields(serde_introspect::<PluginSpec>())),
        ("Remesher: `pfem_2d`", fields(&pfem)),
        ("Remesher: `pfem_3d`", fields(&pfem3d)),
        ("`[[obstacles]]`", fields(serde_introspect::<ObstacleSpec>())),
        ("`[nozzle]`", fields(serde_introspect::<NozzleSpec>())),
        ("**`[nozzle.layer_bodies]`**", fields(serde_introspect::<LayerBodiesSpec>())),
        ("`[verification]`", fields(serde_introspect::<VerificationSpec>())),
    ];
    let tables = key_tables(&docs);
    let captions: Vec<&str> = tables.iter().map(|t| t.caption.as_str()).collect();
    assert_eq!(
        tables.len(),
        expected.len(),
        "docs/scenes.md has {} key tables, this test knows {}: {captions:#?}",
        tables.len(),
        expected.len()
    );
    let mut stale = Vec::new();
    for (table, (caption, schema)) in tables.iter().zip(&expected) {
        assert!(table.caption.starts_with(caption), "expected the table of {caption} here, found {:?}", table.caption);
        let undocumented: Vec<_> = schema.difference(&table.keys).collect();
        let unknown: Vec<_> = table.keys.difference(schema).collect();
        if !undocumented.is_empty() || !unknown.is_empty() {
            stale.push(format!(
                "{caption}: not documented {undocumented:?}; documented but not in the schema {unknown:?}"
            ));
        }
    }
    assert!(stale.is_empty(), "docs/scenes.md is stale:\n{}", stale.join("\n"));

    // `[[mesh.bodies]]`: "each with `prefix` and the keys above" (of `[mesh]`).
    let mesh = fields(serde_introspect::<MeshSpec>());
    let body = fields(serde_introspect::<BodySpec>());
    let foreign: Vec<_> = body.iter().filter(|k| *k != "prefix" && !mesh.contains(*k)).collect();
    assert!(foreign.is_empty(), "[[mesh.bodies]] keys that `[mesh]` does not have: {foreign:?}");
}
