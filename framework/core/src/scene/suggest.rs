//! "Did you mean" for a mistyped name: the closest of the allowed names by edit distance
//! (optimal string alignment: insertions, deletions, substitutions and transpositions of adjacent
//! characters count one each), when it is close enough to be a typo.

/// The name of `allowed` closest to `given`, if at most `max(1, len/3)` edits away (`len`: the
/// length of `given`).
pub fn closest<'a>(given: &str, allowed: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (given.chars().count() / 3).max(1);
    allowed
        .into_iter()
        .map(|name| (strsim::osa_distance(given, name), name))
        .filter(|&(d, _)| d <= limit)
        .min()
        .map(|(_, name)| name)
}

/// `"; did you mean `NAME`?"` for the closest allowed name, or nothing.
pub fn did_you_mean<'a>(given: &str, allowed: impl IntoIterator<Item = &'a str>) -> String {
    closest(given, allowed).map_or_else(String::new, |name| format!("; did you mean `{name}`?"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_typos_but_not_other_names() {
        assert_eq!(closest("concret", ["concrete", "steel"]), Some("concrete"));
        assert_eq!(closest("paste", ["concrete", "steel"]), None);
        assert_eq!(closest("tpo", ["top", "bottom"]), Some("top"));
        assert_eq!(did_you_mean("setle", ["settlement", "settle"]), "; did you mean `settle`?");
    }
}
