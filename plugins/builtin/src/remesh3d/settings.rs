//! Parameters of the `pfem_3d` remesher: schema, defaults and validation.

use super::floor::Floor;
use strata::plugin::{ParamSpec, Params};

/// Which Delaunay tetrahedra of the particles make the new domain (`alpha_shape.rs`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DomainRule {
    /// The alpha shape and the current domain: a tetrahedron is kept when `R < α·h` or when its
    /// centroid lies in the current mesh (as `pfem_2d`'s `auto` keeps the current boundary).
    Current,
    /// The alpha shape alone, `R < α·h`, at every remesh (the PFEM papers).
    Alpha,
}

/// Words of the `domain` choice, in the order of [`DomainRule`].
const DOMAIN_WORDS: &[&str] = &["current", "alpha"];

/// Validated settings (lengths in metres, angles in degrees).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pfem3dSettings {
    /// Target node spacing `h`.
    pub spacing: f64,
    /// Alpha-shape factor: a Delaunay tetrahedron is kept when its circumradius `R < alpha·h`.
    pub alpha: f64,
    /// Which tetrahedra make the domain.
    pub domain: DomainRule,
    /// Remesh when the smallest cell quality drops below this (0 disables).
    pub min_quality: f64,
    /// Remesh every this many steps (0 disables).
    pub every: usize,
    /// Particles closer than `merge_factor·h` are merged (one of them is removed).
    pub merge_factor: f64,
    /// Edges of the current mesh longer than `insert_factor·h` are split before the
    /// tetrahedralisation (`insertion.rs`).
    pub insert_factor: f64,
    /// Every tetrahedron of a remeshed mesh has a quality of at least this.
    pub quality_floor: f64,
    /// Every tetrahedron of a remeshed mesh has dihedral angles of at least this (degrees).
    pub min_dihedral: f64,
}

impl Pfem3dSettings {
    /// The defaults of the schema for spacing `h`.
    pub fn new(spacing: f64) -> Self {
        Self {
            spacing,
            alpha: 1.3,
            domain: DomainRule::Current,
            min_quality: 0.0,
            every: 1,
            merge_factor: 0.25,
            insert_factor: 2.0,
            quality_floor: 0.1,
            min_dihedral: 5.0,
        }
    }

    /// The acceptance criterion of a tetrahedron (`floor.rs`).
    pub fn floor(&self) -> Floor {
        Floor { quality: self.quality_floor, dihedral: self.min_dihedral.to_radians() }
    }

    /// Settings from validated scene parameters (schema [`params`]).
    pub fn from_params(p: &Params) -> Result<Self, String> {
        let every = p.number("every");
        if every.fract() != 0.0 {
            return Err(format!("`every` = {every} must be a whole number of steps (0 disables)"));
        }
        let domain = match p.word("domain") {
            "current" => DomainRule::Current,
            "alpha" => DomainRule::Alpha,
            other => return Err(format!("`domain` = \"{other}\": allowed are {}", DOMAIN_WORDS.join(", "))),
        };
        let s = Self {
            spacing: p.number("spacing"),
            alpha: p.number("alpha"),
            domain,
            min_quality: p.number("min_quality"),
            every: every as usize,
            merge_factor: p.number("merge_factor"),
            insert_factor: p.number("insert_factor"),
            quality_floor: p.number("quality_floor"),
            min_dihedral: p.number("min_dihedral"),
        };
        s.validate()?;
        Ok(s)
    }

    /// Checks the ranges of the schema (for settings built in code) and that remeshing can be due.
    pub fn validate(&self) -> Result<(), String> {
        let within = |name: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(format!("`{name}` = {v} must lie in [{lo}, {hi}]"))
            }
        };
        if !(self.spacing.is_finite() && self.spacing > 0.0) {
            return Err(format!("`spacing` = {} m must be a positive length", self.spacing));
        }
        within("alpha", self.alpha, ALPHA_MIN, ALPHA_MAX)?;
        within("min_quality", self.min_quality, 0.0, 1.0)?;
        within("merge_factor", self.merge_factor, 0.0, MERGE_MAX)?;
        within("insert_factor", self.insert_factor, INSERT_MIN, INSERT_MAX)?;
        within("quality_floor", self.quality_floor, 0.0, QUALITY_FLOOR_MAX)?;
        within("min_dihedral", self.min_dihedral, 0.0, DIHEDRAL_MAX)?;
        if self.every == 0 && self.min_quality == 0.0 {
            return Err("`every` = 0 and `min_quality` = 0: the remesher would never run; set a step interval \
                        or a quality threshold"
                .into());
        }
        Ok(())
    }
}

/// `alpha` range: below `√3/2 ≈ 0.87` even the tetrahedra of a cubic lattice of spacing `h`
/// (inscribed in the cube's sphere) are dropped.
const ALPHA_MIN: f64 = 0.9;
const ALPHA_MAX: f64 = 10.0;
/// `merge_factor` bound: merging removes near-duplicates, not every other particle.
const MERGE_MAX: f64 = 0.5;
/// `insert_factor` range: the pieces of a split edge are longer than `insert_factor·h/2`, so from
/// `1 = 2·MERGE_MAX` on no inserted particle is merged with the ends of its own edge; the
/// default 2 leaves the edges of the initial lattice (`h`, `√2 h`, `√3 h = 1.73 h`) unsplit and
/// splits every edge before it reaches `2α h = 2.6 h` (default `α`), the length at which every
/// tetrahedron containing it has `R ≥ α h` and leaves the alpha shape. Above 10 nothing is split
/// in practice (such edges are far outside the alpha shape).
const INSERT_MIN: f64 = 1.0;
const INSERT_MAX: f64 = 10.0;
/// `quality_floor` bound: the Delaunay tetrahedra of a cubic lattice have `q ≥ 0.57` and those
/// of a jittered one many near 0.3; a floor above would remove sound cells by the hundred.
const QUALITY_FLOOR_MAX: f64 = 0.3;
/// `min_dihedral` bound (degrees): the lattice's tetrahedra have dihedral angles down to 35.3°.
const DIHEDRAL_MAX: f64 = 30.0;

/// The parameter schema of `pfem_3d`, defaults from [`Pfem3dSettings::new`].
pub fn params() -> Vec<ParamSpec> {
    let d = Pfem3dSettings::new(1.0);
    vec![
        ParamSpec::number("spacing", "m", "target node spacing h (edge of the ideal cell)").positive(),
        ParamSpec::number(
            "alpha",
            "1",
            "alpha-shape factor: a Delaunay tetrahedron of the particles is kept when its circumradius R < alpha·h \
             (typical 1.2 to 1.5; the cubic lattice of spacing h has R = 0.87 h)",
        )
        .within(ALPHA_MIN, ALPHA_MAX)
        .default_number(d.alpha),
        ParamSpec::choice(
            "domain",
            "which Delaunay tetrahedra make the new domain: current (those of the alpha shape and those whose \
             centroid lies in the current mesh: the material stays where it is, and the alpha shape adds where \
             surfaces meet; a piece separates only where its cells degenerate and are peeled), alpha (the alpha \
             shape alone at every remesh, the PFEM papers: a stretched or flattened surface cell leaves the domain)",
            DOMAIN_WORDS,
        )
        .default_word("current"),
        ParamSpec::number("min_quality", "1", "remesh when the smallest cell quality drops below this (0 disables)")
            .within(0.0, 1.0)
            .default_number(d.min_quality),
        ParamSpec::number("every", "steps", "remesh every this many steps (0 disables)")
            .non_negative()
            .default_number(d.every as f64),
        ParamSpec::number(
            "merge_factor",
            "1",
            "before the tetrahedralisation, of two particles closer than this times h one is removed (never a \
             particle of a named set)",
        )
        .within(0.0, MERGE_MAX)
        .default_number(d.merge_factor),
        ParamSpec::number(
            "insert_factor",
            "1",
            "before the tetrahedralisation, every edge of the current mesh longer than this times h is split into \
             equal parts of at most this times h, new particles interpolated linearly along it (spacing control; the \
             initial lattice's longest edge is 1.73 h)",
        )
        .within(INSERT_MIN, INSERT_MAX)
        .default_number(d.insert_factor),
        ParamSpec::number(
            "quality_floor",
            "1",
            "every tetrahedron after a remesh has at least this quality q = V/(l³/(6√2)), l the rms edge (1 = \
             regular): worse ones are flipped (edge and face removal), then removed at the boundary (slivers); \
             inside, a free particle of theirs is removed and the particles tetrahedralised again (at most 3 \
             rounds, each kept only if it keeps more volume), and what is still below is removed (a void of its \
             volume; every volume change is reported)",
        )
        .within(0.0, QUALITY_FLOOR_MAX)
        .default_number(d.quality_floor),
        ParamSpec::number(
            "min_dihedral",
            "deg",
            "every tetrahedron after a remesh has dihedral angles of at least this (the sliver criterion; treated \
             like quality_floor)",
        )
        .within(0.0, DIHEDRAL_MAX)
        .default_number(d.min_dihedral),
    ]
}
