//! `strata accuracy`: what accuracy costs in time. One scene runs at several resolutions (the cross
//! product of `--vary KEY=V1,V2,...` lists), each combination `repeats` times, one run at a time;
//! the wall time and an error of every combination go into `accuracy.csv`, `accuracy.json` and a
//! log-log plot of error against wall time (`error_vs_time.svg`). The runs use the study
//! machinery: every combination is validated as `strata check` would before any run starts, and
//! each runs in-process into `<out>/runs/<label>/`. The user guide is `docs/accuracy.md`.

use crate::exec::{Outcome, execute_all, never_stop, run_dir, threads_per_job};
use crate::host::toml_to_json;
use crate::plan::{Declaration, RunSpec, check_label, run_hash, validate};
use crate::{RunStatus, StudyError, brief, csv_field, one_line, plot, read_history};
use serde_json::Value as Json;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use strata::output::write_atomic;
use strata::plugin::Registry;
use strata::scene::load_scene;

/// What to compare and where.
#[derive(Debug, Clone, PartialEq)]
pub struct AccuracyOptions {
    /// The scene file.
    pub scene: PathBuf,
    /// One `KEY=V1,V2,...` per varied key (the `--vary` form): a dotted key path as in
    /// `strata run --set` and its values, each parsed as a TOML value (a bare word is a string),
    /// separated by the commas that are outside brackets, braces and quotes
    /// (`mesh.divisions=[8,2,4],[16,4,8]`). Values are listed coarse to fine.
    pub vary: Vec<String>,
    /// Fixed `KEY=VALUE` overrides applied to every run before the varied ones (the `--set` form).
    pub set: Vec<String>,
    /// Runs of every combination (at least 1); the median wall time is reported.
    pub repeats: usize,
    /// The `history.csv` columns (probe names) compared at the final step; `None`: the columns of
    /// the scene's `[verification]` table. Giving columns replaces the whole table, its `exact`
    /// values included.
    pub columns: Option<Vec<String>>,
    /// Closed-form final values, one per column; `None`: the scene's `[verification].exact` (when
    /// the columns are the scene's), otherwise the finest run is the reference.
    pub exact: Option<Vec<f64>>,
    /// Output directory: `accuracy.csv`, `accuracy.json`, `error_vs_time.svg`, `runs/<label>/`.
    pub out: PathBuf,
}

impl AccuracyOptions {
    /// Options for `scene` with the defaults: no varied key yet, no fixed override, 3 repeats,
    /// the scene's `[verification]` table, [`default_accuracy_out`].
    pub fn new(scene: impl Into<PathBuf>) -> Self {
        let scene = scene.into();
        let out = default_accuracy_out(&scene);
        Self { scene, vary: Vec::new(), set: Vec::new(), repeats: 3, columns: None, exact: None, out }
    }
}

/// Default output directory of an accuracy comparison: `out/<scene stem>-accuracy/`, or
/// `out/<parent dir>-accuracy/` for a scene named `scene.toml`
/// (`examples/01_elastic_wall/scene.toml` → `out/01_elastic_wall-accuracy/`).
pub fn default_accuracy_out(scene: &Path) -> PathBuf {
    let dir = strata::output::default_out_dir(scene, "scene");
    let name = dir.file_name().map_or_else(|| "scene".into(), |n| n.to_string_lossy().into_owned());
    dir.with_file_name(format!("{name}-accuracy"))
}

/// What the errors are measured against.
#[derive(Debug, Clone, PartialEq)]
pub enum Reference {
    /// Closed-form values of the columns (from `--exact` or `[verification].exact`).
    Exact(Vec<f64>),
    /// The final values of the finest run: the last combination, with this label.
    FinestRun(String),
}

/// One combination of the varied values, with its measurements.
#[derive(Debug, Clone)]
pub struct AccuracyRow {
    /// The run's label (its folder under `<out>/runs/`).
    pub label: String,
    /// The run's folder (holding the files of its last repeat).
    pub dir: PathBuf,
    /// The varied values, in the order of the `--vary` options.
    pub values: Vec<(String, Json)>,
    /// `Completed` when every repeat completed; `Failed` after the first failed repeat (the
    /// remaining repeats are skipped).
    pub status: RunStatus,
    /// Why the run failed.
    pub failure: Option<String>,
    /// Equations of the linear system (`summary.json` `sizes.equations`).
    pub equations: Option<u64>,
    /// Accepted steps.
    pub steps: Option<u64>,
    /// Newton iterations over all attempts.
    pub newton_iterations: Option<u64>,
    /// Per repeat: the run's wall time without output writing (`summary.json` `wall_seconds`
    /// minus `phase_seconds.output`), s.
    pub wall_seconds: Vec<f64>,
    /// Per repeat: the sum of the engine phases (`phase_seconds` without `output`), s.
    pub solve_seconds: Vec<f64>,
    /// Per repeat: load, build, run and output writing, s.
    pub total_seconds: Vec<f64>,
    /// Final values of the compared columns (last repeat), in column order; empty until measured.
    pub final_values: Vec<f64>,
    /// The error against the reference; `None` for the reference run itself, a failed run, or
    /// when the reference run failed.
    pub error: Option<f64>,
}

impl AccuracyRow {
    /// Median of [`Self::wall_seconds`] (mean of the middle two for an even count).
    pub fn wall_median(&self) -> Option<f64> {
        median(&self.wall_seconds)
    }

    /// The table's times: wall median, min and max, solve median, total median.
    fn times(&self) -> [Option<f64>; 5] {
        let w = &self.wall_seconds;
        [median(w), min(w), max(w), median(&self.solve_seconds), median(&self.total_seconds)]
    }
}

/// The result of a comparison.
#[derive(Debug, Clone)]
pub struct AccuracyReport {
    /// One row per combination, the first `--vary` key varying slowest.
    pub rows: Vec<AccuracyRow>,
    /// The varied keys, in `--vary` order.
    pub keys: Vec<String>,
    /// The compared columns.
    pub columns: Vec<String>,
    /// What the errors are measured against.
    pub reference: Reference,
    /// The error is absolute (every reference value is 0), not relative.
    pub absolute: bool,
    /// The closed form's description (`[verification].description`), if any.
    pub description: String,
    /// Runs of every combination.
    pub repeats: usize,
    /// Rayon threads of every run.
    pub threads: usize,
    /// `<out>/accuracy.csv`.
    pub csv: PathBuf,
    /// `<out>/accuracy.json`.
    pub json: PathBuf,
    /// `<out>/error_vs_time.svg`, unless no run had a positive error and wall time.
    pub plot: Option<PathBuf>,
}

impl AccuracyReport {
    /// Exit status for the CLI: 0 when every run completed, 1 otherwise.
    pub fn exit_status(&self) -> u8 {
        u8::from(self.rows.iter().any(|r| r.status != RunStatus::Completed))
    }

    /// The error definition in words, e.g. `relative l2 error of the final [top] against the
    /// closed form [-0.0037]`.
    pub fn error_definition(&self) -> String {
        let kind = if self.absolute { "absolute l2 error (every reference value is 0)" } else { "relative l2 error" };
        let against = match &self.reference {
            Reference::Exact(v) => {
                let v: Vec<String> = v.iter().map(|x| format!("{x:e}")).collect();
                format!("the closed form [{}]", v.join(", "))
            }
            Reference::FinestRun(label) => format!("the finest run `{label}` (the last combination)"),
        };
        format!("{kind} of the final [{}] against {against}", self.columns.join(", "))
    }

    /// The table printed at the end, in Markdown: the columns of `accuracy.csv` without `label`
    /// (and without `status` when every run completed); times in s.
    pub fn table(&self) -> String {
        let with_status = self.rows.iter().any(|r| r.status != RunStatus::Completed);
        let mut header: Vec<String> = self.keys.clone();
        if with_status {
            header.push("status".into());
        }
        header.extend(
            [
                "equations",
                "steps",
                "newton",
                "wall median",
                "wall min",
                "wall max",
                "solve median",
                "total median",
                "error",
            ]
            .map(String::from),
        );
        header.extend(self.columns.iter().cloned());
        let mut lines = vec![header];
        for r in &self.rows {
            let mut cells: Vec<String> = r.values.iter().map(|(_, v)| value_text(v)).collect();
            if with_status {
                cells.push(r.status.as_str().into());
            }
            let int = |v: Option<u64>| v.map_or_else(|| "-".into(), |v| v.to_string());
            let time = |v: Option<f64>| v.map_or_else(|| "-".into(), significant);
            cells.extend([int(r.equations), int(r.steps), int(r.newton_iterations)]);
            cells.extend(r.times().map(time));
            cells.push(match (r.error, self.is_reference(r)) {
                (_, true) => "reference".into(),
                (Some(e), _) => format!("{e:.3e}"),
                (None, _) => "-".into(),
            });
            cells.extend(r.final_values.iter().map(|v| format!("{v:.6e}")));
            lines.push(cells);
        }
        let widths: Vec<usize> = (0..lines[0].len())
            .map(|c| lines.iter().map(|l| l.get(c).map_or(0, |s| s.chars().count())).max().unwrap_or(0))
            .collect();
        let row = |l: &[String]| {
            let cells: Vec<String> = widths
                .iter()
                .enumerate()
                .map(|(c, w)| format!("{:<w$}", l.get(c).map_or("", String::as_str), w = *w))
                .collect();
            format!("| {} |", cells.join(" | "))
        };
        let mut text = row(&lines[0]);
        text.push('\n');
        let rule: Vec<String> = widths.iter().map(|w| "-".repeat(*w)).collect();
        text.push_str(&format!("|-{}-|\n", rule.join("-|-")));
        for l in &lines[1..] {
            text.push_str(&row(l));
            text.push('\n');
        }
        text
    }

    fn is_reference(&self, row: &AccuracyRow) -> bool {
        matches!(&self.reference, Reference::FinestRun(label) if *label == row.label)
    }
}

fn invalid(message: impl Into<String>) -> StudyError {
    StudyError { status: 2, message: message.into() }
}

fn runtime(message: impl Into<String>) -> StudyError {
    StudyError { status: 1, message: message.into() }
}

/// A fixed override: key path and value.
type Override = (String, toml::Value);

/// A varied key and its values, coarse to fine.
struct Variation {
    key: String,
    values: Vec<toml::Value>,
}

/// Splits a `--vary` argument `KEY=V1,V2,...` at the commas outside brackets, braces and quoted
/// strings.
fn split_vary(spec: &str) -> Result<(String, Vec<String>), String> {
    let bad =
        |why: &str| format!("--vary `{spec}`: {why} (expected KEY=V1,V2,..., e.g. mesh.divisions=[8,2,4],[16,4,8])");
    let (key, list) = spec.split_once('=').ok_or_else(|| bad("no `=`"))?;
    let key = key.trim();
    check_key(key).map_err(|m| bad(&m))?;
    let (mut values, mut current, mut depth, mut quote, mut escaped) = (Vec::new(), String::new(), 0i32, None, false);
    for c in list.chars() {
        match quote {
            Some(q) => {
                if escaped {
                    escaped = false;
                } else if c == '\\' && q == '"' {
                    escaped = true;
                } else if c == q {
                    quote = None;
                }
            }
            None => match c {
                '"' | '\'' => quote = Some(c),
                '[' | '{' => depth += 1,
                ']' | '}' => {
                    depth -= 1;
                    if depth < 0 {
                        return Err(bad("unbalanced brackets"));
                    }
                }
                ',' if depth == 0 => {
                    values.push(std::mem::take(&mut current));
                    continue;
                }
                _ => {}
            },
        }
        current.push(c);
    }
    if depth != 0 || quote.is_some() {
        return Err(bad("unbalanced brackets or quotes"));
    }
    values.push(current);
    let values: Vec<String> = values.into_iter().map(|v| v.trim().to_string()).collect();
    if values.iter().any(String::is_empty) {
        return Err(bad("empty value"));
    }
    Ok((key.to_string(), values))
}

/// A dotted key path: non-empty segments.
fn check_key(key: &str) -> Result<(), String> {
    if key.is_empty() || key.split('.').any(|s| s.trim().is_empty()) {
        Err(format!("`{key}` is not a dotted key path such as mesh.divisions or time.dt"))
    } else {
        Ok(())
    }
}

/// A value as `strata run --set` reads it: TOML, or a bare string when it does not parse.
fn parse_value(raw: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {raw}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.to_string()))
}

/// `name=value` for a label: the key's last segment (with the array name before an index) and
/// the value without brackets, quotes and spaces.
fn label_part(key: &str, value: &toml::Value) -> String {
    let segments: Vec<&str> = key.split('.').collect();
    let name = match segments.as_slice() {
        [.., array, index] if index.parse::<usize>().is_ok() => format!("{array}.{index}"),
        [.., last] => (*last).to_string(),
        [] => String::new(),
    };
    let text = match value {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    };
    let text: String = text
        .chars()
        .filter(|c| !"[]{}\"' ".contains(*c))
        .map(|c| if c.is_ascii_alphanumeric() || "._-+=,".contains(c) { c } else { '_' })
        .collect();
    format!("{name}={text}")
}

/// The runs: the cross product of the variations (the first varying slowest), each with the
/// fixed overrides first.
fn combinations(vars: &[Variation], fixed: &[Override], base_text: &str) -> Vec<RunSpec> {
    let mut combos: Vec<Vec<usize>> = vec![Vec::new()];
    for v in vars {
        combos = combos
            .into_iter()
            .flat_map(|c| {
                (0..v.values.len()).map(move |j| {
                    let mut c = c.clone();
                    c.push(j);
                    c
                })
            })
            .collect();
    }
    let mut seen = BTreeSet::new();
    combos
        .iter()
        .enumerate()
        .map(|(i, combo)| {
            let varied: Vec<(&String, &toml::Value)> =
                vars.iter().zip(combo).map(|(v, &j)| (&v.key, &v.values[j])).collect();
            let mut label = varied.iter().map(|(k, v)| label_part(k, v)).collect::<Vec<_>>().join("_");
            if seen.contains(&label) {
                label = format!("{label}_{i:03}");
            }
            if check_label(&label).is_err() || seen.contains(&label) {
                label = format!("run_{i:03}");
            }
            seen.insert(label.clone());
            let all = fixed.iter().map(|(k, v)| (k, v)).chain(varied);
            let (mut set, mut overrides) = (std::collections::BTreeMap::new(), Vec::new());
            for (k, v) in all {
                overrides.push(format!("{k}={v}"));
                set.insert(k.clone(), v.clone());
            }
            let hash = run_hash(base_text, &overrides);
            RunSpec { label, set, overrides, hash }
        })
        .collect()
}

/// The columns, the closed form (if any) and its description, from the options or the scene's
/// `[verification]` table.
fn error_spec(options: &AccuracyOptions, scene: &strata::scene::Scene) -> Result<Spec, StudyError> {
    let file = options.scene.display();
    let table = scene.verification.as_ref();
    let (columns, mut exact, description, source) = match (&options.columns, table) {
        (Some(c), _) => (c.clone(), None, String::new(), "--columns".to_string()),
        (None, Some(t)) => {
            (t.columns.clone(), t.exact.clone(), t.description.clone(), format!("{file}: [verification]"))
        }
        (None, None) => {
            return Err(invalid(format!(
                "no error to measure: {file} has no [verification] table. Either add one to the scene \
                 (columns = [\"PROBE\", ...], optionally exact = [VALUE, ...] and description = \"...\"), \
                 or pass --columns PROBE,... (and --exact VALUE,... for closed-form values; without them \
                 the finest run is the reference)"
            )));
        }
    };
    if options.exact.is_some() {
        exact.clone_from(&options.exact);
    }
    if columns.is_empty() || columns.iter().any(|c| c.trim().is_empty()) {
        return Err(invalid(format!("{source}: the columns must be non-empty probe names")));
    }
    if let Some(dup) = columns.iter().enumerate().find(|(i, c)| columns[..*i].contains(c)) {
        return Err(invalid(format!("{source}: column `{}` is listed twice", dup.1)));
    }
    if let Some(e) = &exact {
        let from = if options.exact.is_some() { "--exact" } else { "[verification].exact" };
        if e.len() != columns.len() {
            return Err(invalid(format!(
                "{from} has {} value(s) for {} column(s) ({}): give one closed-form value per column",
                e.len(),
                columns.len(),
                columns.join(", ")
            )));
        }
        if let Some(v) = e.iter().find(|v| !v.is_finite()) {
            return Err(invalid(format!("{from}: {v} is not a finite number")));
        }
    }
    Ok(Spec { columns, exact, description, source })
}

/// The error measure: columns, closed form, description and where they came from.
struct Spec {
    columns: Vec<String>,
    exact: Option<Vec<f64>>,
    description: String,
    source: String,
}

/// Reads the variations and the fixed overrides, rejecting malformed and repeated keys.
fn read_options(options: &AccuracyOptions) -> Result<(Vec<Variation>, Vec<Override>), StudyError> {
    if options.repeats == 0 {
        return Err(invalid("--repeats must be at least 1"));
    }
    if options.vary.is_empty() {
        return Err(invalid(
            "nothing to compare: give at least one --vary KEY=V1,V2,... (e.g. --vary mesh.divisions=[8,2,4],[16,4,8])",
        ));
    }
    let mut fixed = Vec::new();
    for s in &options.set {
        let (k, v) = s.split_once('=').ok_or_else(|| invalid(format!("--set `{s}`: expected KEY=VALUE")))?;
        check_key(k.trim()).map_err(|m| invalid(format!("--set `{s}`: {m}")))?;
        fixed.push((k.trim().to_string(), parse_value(v.trim())));
    }
    let mut vars: Vec<Variation> = Vec::new();
    for spec in &options.vary {
        let (key, values) = split_vary(spec).map_err(invalid)?;
        if vars.iter().any(|v| v.key == key) {
            return Err(invalid(format!("--vary {key}: the key is varied twice; give all its values in one --vary")));
        }
        if fixed.iter().any(|(k, _)| *k == key) {
            return Err(invalid(format!("--vary {key}: the key is also fixed by --set; keep one of the two")));
        }
        vars.push(Variation { key, values: values.iter().map(|v| parse_value(v)).collect() });
    }
    Ok((vars, fixed))
}

/// Runs the comparison described by `options`: validates every combination as `strata check`
/// would (nothing runs if one is invalid, or if a compared column is not a probe of the scene),
/// runs each combination `options.repeats` times, one run at a time (repeat-major: every
/// combination once, then again), each with a rayon pool of all cores, in
/// `<out>/runs/<label>/`; then computes the errors and writes `accuracy.csv`, `accuracy.json` and
/// `error_vs_time.svg` atomically. `registry` makes the plugin registry of a run (e.g.
/// `strata_builtin::builtin_registry`). Progress goes to stderr. Errors: status 2 for invalid
/// input, 1 when output cannot be written; failed runs are recorded (see
/// [`AccuracyReport::exit_status`]).
pub fn run_accuracy(
    options: &AccuracyOptions,
    registry: impl Fn() -> Registry + Sync,
) -> Result<AccuracyReport, StudyError> {
    let file = options.scene.display().to_string();
    let (vars, fixed) = read_options(options)?;
    let base_text =
        std::fs::read_to_string(&options.scene).map_err(|e| invalid(format!("{file}: cannot read: {e}")))?;
    let fixed_text: Vec<String> = fixed.iter().map(|(k, v)| format!("{k}={v}")).collect();
    let scene = load_scene(&options.scene, &fixed_text).map_err(|e| invalid(e.to_string()))?;
    let spec = error_spec(options, &scene)?;
    let specs = combinations(&vars, &fixed, &base_text);
    if spec.exact.is_none() && specs.len() < 2 {
        return Err(invalid(format!(
            "without closed-form values (--exact or [verification].exact) the error is measured against the \
             finest run, so at least two combinations are needed; --vary gives {}",
            specs.len()
        )));
    }
    let decl = Declaration { base: options.scene.clone(), base_text, runs: specs, slurm: None };
    validate(&decl, &registry).map_err(|e| invalid(format!("invalid --vary/--set values: {}", e.message)))?;
    check_columns(&decl, &spec)?;

    let out = &options.out;
    std::fs::create_dir_all(out.join("runs")).map_err(|e| runtime(format!("{}: {e}", out.display())))?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = threads_per_job(cores, 1);
    let specs = &decl.runs;
    let mut rows: Vec<AccuracyRow> = specs
        .iter()
        .map(|s| AccuracyRow {
            label: s.label.clone(),
            dir: run_dir(out, &s.label),
            values: vars.iter().map(|v| (v.key.clone(), toml_to_json(&s.set[&v.key]))).collect(),
            status: RunStatus::Pending,
            failure: None,
            equations: None,
            steps: None,
            newton_iterations: None,
            wall_seconds: Vec::new(),
            solve_seconds: Vec::new(),
            total_seconds: Vec::new(),
            final_values: Vec::new(),
            error: None,
        })
        .collect();
    let total = specs.len() * options.repeats;
    eprintln!(
        "strata accuracy: {file}: {} combination(s) × {} repeat(s), one run at a time with {threads} thread(s) → {}",
        specs.len(),
        options.repeats,
        out.display()
    );
    let mut done = 0;
    for round in 0..options.repeats {
        for (i, run) in specs.iter().enumerate() {
            if rows[i].status == RunStatus::Failed {
                continue;
            }
            done += 1;
            let row = &mut rows[i];
            // Cleared here, outside the timed run.
            if row.dir.exists() {
                std::fs::remove_dir_all(&row.dir).map_err(|e| runtime(format!("{}: {e}", row.dir.display())))?;
            }
            let mut outcome = None;
            execute_all(&decl.base, out, specs, &[i], 1, threads, &registry, never_stop, |_, o: Outcome| {
                outcome = Some(o)
            });
            let outcome = outcome.unwrap_or(Outcome {
                error: Some("the run did not report back".into()),
                interrupted: false,
                wall_seconds: f64::NAN,
            });
            let measured = match outcome.error {
                Some(e) => Err(e),
                None => measure(&row.dir, &spec.columns),
            };
            let progress = format!(
                "[{done:>w$}/{total}] {} (repeat {}/{})",
                run.label,
                round + 1,
                options.repeats,
                w = total.to_string().len()
            );
            match measured {
                Ok(m) => {
                    row.status = RunStatus::Completed;
                    row.equations = Some(m.equations);
                    row.steps = Some(m.steps);
                    row.newton_iterations = Some(m.newton_iterations);
                    row.wall_seconds.push(m.wall);
                    row.solve_seconds.push(m.solve);
                    row.total_seconds.push(outcome.wall_seconds);
                    row.final_values = m.values;
                    eprintln!(
                        "{progress}: wall {:.3} s, solve {:.3} s, total {:.3} s",
                        m.wall, m.solve, outcome.wall_seconds
                    );
                }
                Err(e) => {
                    eprintln!("{progress}: failed: {}", brief(&e));
                    row.status = RunStatus::Failed;
                    row.failure = Some(e);
                }
            }
        }
    }

    let reference = match &spec.exact {
        Some(e) => Reference::Exact(e.clone()),
        None => Reference::FinestRun(rows.last().map(|r| r.label.clone()).unwrap_or_default()),
    };
    let reference_values = match &reference {
        Reference::Exact(e) => Some(e.clone()),
        Reference::FinestRun(_) => {
            rows.last().filter(|r| r.status == RunStatus::Completed).map(|r| r.final_values.clone())
        }
    };
    let absolute = reference_values.as_ref().is_some_and(|r| r.iter().all(|v| *v == 0.0));
    if let Some(reference_values) = &reference_values {
        let n = rows.len();
        for (i, row) in rows.iter_mut().enumerate() {
            let is_reference = matches!(reference, Reference::FinestRun(_)) && i + 1 == n;
            if row.status == RunStatus::Completed && !is_reference {
                row.error = Some(l2_error(&row.final_values, reference_values));
            }
        }
    }
    let mut report = AccuracyReport {
        rows,
        keys: vars.iter().map(|v| v.key.clone()).collect(),
        columns: spec.columns.clone(),
        reference,
        absolute,
        description: spec.description.clone(),
        repeats: options.repeats,
        threads,
        csv: out.join("accuracy.csv"),
        json: out.join("accuracy.json"),
        plot: None,
    };
    if reference_values.is_none() {
        eprintln!("strata accuracy: the reference run failed, so no error could be computed");
    }
    write_tables(&report, options, &spec, &fixed_text)?;
    report.plot = write_plot(&report, out)?;
    Ok(report)
}

/// Every compared column must be a probe of every combination's scene (a `history.csv` column).
fn check_columns(decl: &Declaration, spec: &Spec) -> Result<(), StudyError> {
    for run in &decl.runs {
        let scene = load_scene(&decl.base, &run.overrides).map_err(|e| invalid(e.to_string()))?;
        let probes: Vec<&str> = scene.probes.iter().map(|p| p.name.as_str()).collect();
        if let Some(missing) = spec.columns.iter().find(|c| !probes.contains(&c.as_str())) {
            let available =
                if probes.is_empty() { "none (the scene has no [[probes]])".into() } else { probes.join(", ") };
            return Err(invalid(format!(
                "{}: column `{missing}` is not a column of history.csv (run `{}`); the columns that can be \
                 compared are the probes: {available}",
                spec.source, run.label
            )));
        }
    }
    Ok(())
}

/// What one run measured.
struct Measured {
    wall: f64,
    solve: f64,
    equations: u64,
    steps: u64,
    newton_iterations: u64,
    values: Vec<f64>,
}

/// Reads `summary.json` (timings, sizes, counters) and the last row of `history.csv` of a
/// completed run.
fn measure(dir: &Path, columns: &[String]) -> Result<Measured, String> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let summary: Json = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let field = |v: &Json, what: &str| v.as_u64().ok_or_else(|| format!("{}: no `{what}`", path.display()));
    let phases =
        summary["phase_seconds"].as_object().ok_or_else(|| format!("{}: no `phase_seconds`", path.display()))?;
    let output = phases.get("output").and_then(Json::as_f64).unwrap_or(0.0);
    let solve = phases.iter().filter(|(k, _)| *k != "output").filter_map(|(_, v)| v.as_f64()).sum();
    let wall = summary["wall_seconds"].as_f64().ok_or_else(|| format!("{}: no `wall_seconds`", path.display()))?;
    let (probes, _) = read_history(&dir.join("history.csv"))?;
    let values = columns
        .iter()
        .map(|c| {
            probes
                .get(c.as_str())
                .and_then(|v| v.as_float().ok())
                .ok_or_else(|| format!("{}: no final value of `{c}`", dir.join("history.csv").display()))
        })
        .collect::<Result<_, _>>()?;
    Ok(Measured {
        wall: wall - output,
        solve,
        equations: field(&summary["sizes"]["equations"], "sizes.equations")?,
        steps: field(&summary["counters"]["steps"], "counters.steps")?,
        newton_iterations: field(&summary["counters"]["newton_iterations"], "counters.newton_iterations")?,
        values,
    })
}

/// `|v − r| / |r|` in the Euclidean norm, or `|v − r|` when `r = 0`.
fn l2_error(values: &[f64], reference: &[f64]) -> f64 {
    let diff = values.iter().zip(reference).map(|(v, r)| (v - r).powi(2)).sum::<f64>().sqrt();
    let norm = reference.iter().map(|r| r * r).sum::<f64>().sqrt();
    if norm > 0.0 { diff / norm } else { diff }
}

fn sorted(values: &[f64]) -> Vec<f64> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v
}

fn median(values: &[f64]) -> Option<f64> {
    let v = sorted(values);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some(0.5 * (v[n / 2 - 1] + v[n / 2])),
    }
}

fn min(values: &[f64]) -> Option<f64> {
    sorted(values).first().copied()
}

fn max(values: &[f64]) -> Option<f64> {
    sorted(values).last().copied()
}

/// Three significant digits (`0.0123`, `1.23`, `123`).
fn significant(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return format!("{v}");
    }
    let decimals = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}

/// A varied value as table text: as TOML (`[8, 2, 4]`, `0.1`), strings bare.
fn value_text(v: &Json) -> String {
    match v {
        Json::String(s) => s.clone(),
        other => toml::Value::try_from(other).map_or_else(|_| other.to_string(), |t| t.to_string()),
    }
}

fn write_tables(
    report: &AccuracyReport,
    options: &AccuracyOptions,
    spec: &Spec,
    fixed: &[String],
) -> Result<(), StudyError> {
    let mut csv = String::from("label");
    for k in &report.keys {
        csv.push(',');
        csv.push_str(&csv_field(k));
    }
    csv.push_str(
        ",status,n_equations,steps,newton_iterations,wall_median,wall_min,wall_max,solve_median,total_median,error",
    );
    for c in &report.columns {
        csv.push(',');
        csv.push_str(&csv_field(c));
    }
    csv.push('\n');
    let opt = |v: Option<String>| v.unwrap_or_default();
    for r in &report.rows {
        let mut cells = vec![csv_field(&r.label)];
        cells.extend(r.values.iter().map(|(_, v)| csv_field(&value_text(v))));
        cells.push(r.status.as_str().into());
        cells.extend([r.equations, r.steps, r.newton_iterations].map(|v| opt(v.map(|v| v.to_string()))));
        cells.extend(r.times().map(|t| opt(t.map(|t| format!("{t:.6}")))));
        cells.push(opt(r.error.map(|e| format!("{e:e}"))));
        cells.extend(r.final_values.iter().map(|v| format!("{v:e}")));
        csv.push_str(&cells.join(","));
        csv.push('\n');
    }
    let rows: Vec<Json> = report
        .rows
        .iter()
        .map(|r| {
            let values: serde_json::Map<String, Json> = report
                .columns
                .iter()
                .zip(&r.final_values)
                .map(|(c, v)| (c.clone(), serde_json::Number::from_f64(*v).map_or(Json::Null, Json::Number)))
                .collect();
            serde_json::json!({
                "label": r.label,
                "dir": r.dir.display().to_string(),
                "set": r.values.iter().cloned().collect::<serde_json::Map<_, _>>(),
                "status": r.status.as_str(),
                "failure": r.failure.as_deref().map(one_line),
                "n_equations": r.equations,
                "steps": r.steps,
                "newton_iterations": r.newton_iterations,
                "wall_seconds": r.wall_seconds,
                "solve_seconds": r.solve_seconds,
                "total_seconds": r.total_seconds,
                "wall_median": r.wall_median(),
                "solve_median": median(&r.solve_seconds),
                "total_median": median(&r.total_seconds),
                "values": values,
                "error": r.error,
                "reference": report.is_reference(r),
            })
        })
        .collect();
    let reference = match &report.reference {
        Reference::Exact(v) => serde_json::json!({ "kind": "exact", "values": v }),
        Reference::FinestRun(label) => serde_json::json!({ "kind": "finest_run", "label": label }),
    };
    let json = serde_json::json!({
        "scene": options.scene.display().to_string(),
        "vary": report.keys,
        "set": fixed,
        "repeats": report.repeats,
        "threads": report.threads,
        "columns": report.columns,
        "columns_from": spec.source,
        "description": report.description,
        "reference": reference,
        "error": {
            "definition": report.error_definition(),
            "kind": if report.absolute { "absolute_l2" } else { "relative_l2" },
        },
        "timing": {
            "wall": "summary.json wall_seconds minus phase_seconds.output (the run without output writing)",
            "solve": "sum of the engine phases in summary.json phase_seconds (output excluded)",
            "total": "load, build, run and output writing of the run",
        },
        "rows": rows,
    });
    let text = serde_json::to_string_pretty(&json).map_err(|e| runtime(e.to_string()))?;
    for (path, bytes) in [(&report.csv, csv.as_bytes()), (&report.json, text.as_bytes())] {
        write_atomic(path, bytes).map_err(|e| runtime(format!("{}: {e}", path.display())))?;
    }
    Ok(())
}

/// `error_vs_time.svg`: error against median wall time, log-log, one curve per value of the last
/// `--vary` key when more than one key is varied (otherwise one curve), each point labelled with
/// the values of the other keys. Only completed runs with a positive error and wall time (not the
/// reference run) are drawn; `None` when there is none.
fn write_plot(report: &AccuracyReport, out: &Path) -> Result<Option<PathBuf>, StudyError> {
    let split = report.keys.len() > 1;
    // (legend, [(time, error, point label)]) in the order of the rows.
    type Curve = (String, Vec<(f64, f64, String)>);
    let mut series: Vec<Curve> = Vec::new();
    for r in &report.rows {
        let (Some(e), Some(t)) = (r.error, r.wall_median()) else { continue };
        if !(e > 0.0 && e.is_finite() && t > 0.0 && t.is_finite()) {
            continue;
        }
        let (name, rest) = match r.values.split_last() {
            Some(((k, v), rest)) if split => (label_name(k, v), rest),
            _ => (String::new(), r.values.as_slice()),
        };
        let label = rest.iter().map(|(_, v)| value_text(v)).collect::<Vec<_>>().join(" ");
        match series.iter_mut().find(|(n, _)| *n == name) {
            Some((_, points)) => points.push((t, e, label)),
            None => series.push((name, vec![(t, e, label)])),
        }
    }
    if series.is_empty() {
        eprintln!("strata accuracy: no run has a positive error and wall time, so no plot was written");
        return Ok(None);
    }
    let series: Vec<plot::Series> = series
        .into_iter()
        .map(|(name, mut points)| {
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            let labels = points.iter().map(|p| p.2.clone()).collect();
            plot::Series { name, points: points.into_iter().map(|p| (p.0, p.1)).collect(), labels }
        })
        .collect();
    let against = match report.reference {
        Reference::Exact(_) => "closed form",
        Reference::FinestRun(_) => "finest run",
    };
    let kind = if report.absolute { "absolute" } else { "relative" };
    let y = format!("{kind} error of {} vs {against}", report.columns.join(", "));
    let labels = plot::Labels { title: "error vs wall time", x: "median wall time without output (s)", y: &y };
    let svg = plot::render(&labels, plot::Axes::LogLog, &series).map_err(|e| runtime(format!("plot: {e}")))?;
    let path = out.join("error_vs_time.svg");
    write_atomic(&path, svg.as_bytes()).map_err(|e| runtime(format!("{}: {e}", path.display())))?;
    Ok(Some(path))
}

/// Legend text of a series: `name=value` with the key's last segment.
fn label_name(key: &str, value: &Json) -> String {
    let name = match key.rsplit_once('.') {
        Some((head, index)) if index.parse::<usize>().is_ok() => {
            format!("{}.{index}", head.rsplit('.').next().unwrap_or(head))
        }
        Some((_, last)) => last.to_string(),
        None => key.to_string(),
    };
    format!("{name}={}", value_text(value))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vary_values_split_at_top_level_commas() {
        let (k, v) = split_vary("mesh.divisions=[8, 2, 4],[16,4,8]").unwrap();
        assert_eq!(k, "mesh.divisions");
        assert_eq!(v, ["[8, 2, 4]", "[16,4,8]"]);
        let (_, v) = split_vary("time.dt = 0.1, 0.05 ,1e-2").unwrap();
        assert_eq!(v, ["0.1", "0.05", "1e-2"]);
        let (_, v) = split_vary(r#"title="a,b",'c,d',{x=1,y=[2,3]}"#).unwrap();
        assert_eq!(v, [r#""a,b""#, "'c,d'", "{x=1,y=[2,3]}"]);
        for bad in ["mesh.divisions", "=1,2", "a..b=1", "a=[1,2", "a=1]", "a=1,,2", "a=\"x"] {
            assert!(split_vary(bad).unwrap_err().starts_with("--vary"), "{bad}");
        }
    }

    #[test]
    fn values_parse_as_toml_or_bare_strings() {
        assert_eq!(parse_value("[8, 2]"), toml::Value::Array(vec![8.into(), 2.into()]));
        assert_eq!(parse_value("0.5"), toml::Value::Float(0.5));
        assert_eq!(parse_value("top"), toml::Value::String("top".into()));
    }

    #[test]
    fn labels_and_errors() {
        assert_eq!(label_part("mesh.divisions", &parse_value("[8, 2, 4]")), "divisions=8,2,4");
        assert_eq!(label_part("mesh.size.2", &parse_value("0.3")), "size.2=0.3");
        assert_eq!(label_part("formulation.gradient", &parse_value("\"cell\"")), "gradient=cell");
        assert_eq!(l2_error(&[3.0, 4.0], &[0.0, 0.0]), 5.0);
        assert!((l2_error(&[1.1, 0.0], &[1.0, 0.0]) - 0.1).abs() < 1e-12);
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(significant(0.012345), "0.0123");
        assert_eq!(significant(12.345), "12.3");
    }

    #[test]
    fn combinations_are_a_cross_product_with_the_first_key_slowest() {
        let vars = [
            Variation { key: "a".into(), values: vec![1.into(), 2.into()] },
            Variation { key: "b.c".into(), values: vec![10.into(), 20.into(), 30.into()] },
        ];
        let runs = combinations(&vars, &[("t".into(), 0.5.into())], "");
        let labels: Vec<&str> = runs.iter().map(|r| r.label.as_str()).collect();
        assert_eq!(labels, ["a=1_c=10", "a=1_c=20", "a=1_c=30", "a=2_c=10", "a=2_c=20", "a=2_c=30"]);
        assert_eq!(runs[4].overrides, ["t=0.5", "a=2", "b.c=20"]);
    }
}
