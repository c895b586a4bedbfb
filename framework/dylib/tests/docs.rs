//! The listings of `docs/plugins.md` are exact excerpts of the tested example files: every code
//! block after a `<!-- excerpt: PATH -->` marker occurs verbatim in `PATH`.

use std::path::Path;

#[test]
fn plugin_guide_listings_match_the_example_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let guide = std::fs::read_to_string(root.join("docs/plugins.md")).expect("docs/plugins.md");
    let mut checked = 0;
    let mut rest = guide.as_str();
    while let Some(start) = rest.find("<!-- excerpt: ") {
        rest = &rest[start + "<!-- excerpt: ".len()..];
        let (path, after) = rest.split_once(" -->\n```").expect("a code block follows the marker");
        let (_, body) = after.split_once('\n').expect("the fence line ends");
        let (block, after) = body.split_once("\n```").expect("the code block is closed");
        let file = std::fs::read_to_string(root.join(path)).unwrap_or_else(|e| panic!("{path}: {e}"));
        assert!(file.contains(block), "docs/plugins.md: the listing from {path} is no longer in it:\n{block}");
        checked += 1;
        rest = after;
    }
    assert!(checked >= 10, "only {checked} listings found");
}
