//! `--set KEY=VALUE` overrides by dotted key path.

/// Sets the value at a dotted key path (`time.dt=0.5`, `materials.concrete.parameters.shear_modulus=3e4`,
/// `boundary.0.set=top`: numeric segments index arrays). The value is parsed as TOML (number,
/// boolean, array, quoted string) and taken as a bare string otherwise. Intermediate tables are
/// created; indexing past the end of an array is an error.
pub fn apply_override(root: &mut toml::Table, assignment: &str) -> Result<(), String> {
    let (path, raw) = assignment.split_once('=').ok_or("expected KEY=VALUE")?;
    let (path, raw) = (path.trim(), raw.trim());
    if path.is_empty() {
        return Err("empty key".into());
    }
    let value = toml::from_str::<toml::Table>(&format!("v = {raw}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.to_string()));
    let segments: Vec<&str> = path.split('.').collect();
    let mut current = root;
    let mut walked = String::new();
    for (i, seg) in segments.iter().enumerate() {
        let last = i + 1 == segments.len();
        if !walked.is_empty() {
            walked.push('.');
        }
        walked.push_str(seg);
        if last {
            current.insert((*seg).to_string(), value);
            return Ok(());
        }
        let next = segments[i + 1];
        let entry = current.entry((*seg).to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        current = match entry {
            toml::Value::Table(t) => t,
            toml::Value::Array(items) => {
                let index: usize =
                    next.parse().map_err(|_| format!("`{walked}` is an array: the next key must be an index"))?;
                let len = items.len();
                let item = items.get_mut(index).ok_or(format!("`{walked}` has {len} entries, no index {index}"))?;
                if i + 2 == segments.len() {
                    *item = value;
                    return Ok(());
                }
                let toml::Value::Table(t) = item else {
                    return Err(format!("`{walked}.{index}` is not a table"));
                };
                // Skip the index segment.
                return apply_override(t, &format!("{}={raw}", segments[i + 2..].join(".")));
            }
            other => return Err(format!("`{walked}` is a {} value, not a table", other.type_str())),
        };
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sets_nested_values_and_array_entries() {
        let mut t: toml::Table = toml::from_str("[time]\ndt = 1.0\n[[boundary]]\nset = \"a\"\n").unwrap();
        apply_override(&mut t, "time.dt=0.25").unwrap();
        apply_override(&mut t, "materials.m.parameters.shear_modulus=3e4").unwrap();
        apply_override(&mut t, "boundary.0.set=top").unwrap();
        assert_eq!(t["time"]["dt"].as_float(), Some(0.25));
        assert_eq!(t["materials"]["m"]["parameters"]["shear_modulus"].as_float(), Some(3e4));
        assert_eq!(t["boundary"][0]["set"].as_str(), Some("top"));
        assert!(apply_override(&mut t, "boundary.3.set=x").unwrap_err().contains("no index 3"));
        assert!(apply_override(&mut t, "time.dt.x=1").unwrap_err().contains("not a table"));
    }
}
