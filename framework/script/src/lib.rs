//! # strata-script
//!
//! The rhai host of strata: parameter studies ([`run_study`], `strata study SCRIPT.rhai`).
//!
//! A study script (sandboxed: operation, call-depth, string and collection limits, a wall-clock
//! limit per evaluation, no `eval`, no modules) sets two top-level variables, `base` (the scene,
//! relative to the script) and `runs` (a list of `#{label: "...", set: #{"key.path": value}}` or
//! of bare override maps), built with the registered helpers `grid`, `zip`, `cross`,
//! `one_at_a_time` and `linspace`; it may define `fn metrics(summary)` returning the result
//! columns of a run. Every run is validated as `strata check` would before any run starts, then
//! the runs execute in this process, `jobs` at a time, each in `<out>/runs/<label>/`; the table
//! `<out>/study.csv` + `<out>/study.json` is rewritten atomically after every run, and a second
//! invocation skips the runs that completed with the same scene text and overrides. The user
//! guide is `docs/studies.md`.

mod accuracy;
mod exec;
mod host;
mod plan;
mod plot;
mod process;
mod slurm;

pub use accuracy::{AccuracyOptions, AccuracyReport, AccuracyRow, Reference, default_accuracy_out, run_accuracy};
pub use exec::{StopRequest, never_stop};
pub use host::{MAX_CALL_LEVELS, MAX_COLLECTION_SIZE, MAX_OPERATIONS, MAX_STRING_SIZE, WALL_CLOCK_LIMIT};
pub use process::{RhaiProcessScripts, load_process_script, load_process_source};
pub use slurm::{JobEnd, SlurmOptions, SlurmReport, gather_study, run_study_job, write_slurm_study};

use exec::{Outcome, completed_before, execute_all, run_dir, threads_per_job};
use host::{Host, dynamic_to_json, json_to_dynamic, toml_to_dynamic};
use plan::{Declaration, RunSpec, declare, validate};
use rhai::{Dynamic, Map};
use serde_json::Value as Json;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::time::Instant;
use strata::output::write_atomic;
use strata::plugin::Registry;

/// What to run and where.
#[derive(Debug, Clone)]
pub struct StudyOptions {
    /// The study script (`.rhai`).
    pub script: PathBuf,
    /// Runs at a time; 0 means one per core.
    pub jobs: usize,
    /// Output directory: `study.csv`, `study.json`, plots and `runs/<label>/`.
    pub out: PathBuf,
    /// `(metric, param)` pairs: plot each metric against its parameter into
    /// `<out>/<metric>_vs_<param>.svg`.
    pub plot: Vec<(String, String)>,
    /// Asked after every accepted step of every run: `true` stops the runs after their current
    /// step (`interrupted` in their `run.json` and `summary.json`), starts no further run, and
    /// writes the tables of what finished ([`StudyReport::interrupted`]).
    pub stop: StopRequest,
}

impl StudyOptions {
    /// Options for `script` with the defaults: one job per core, [`default_out`], no plot, no
    /// stop request.
    pub fn new(script: impl Into<PathBuf>) -> Self {
        let script = script.into();
        let out = default_out(&script);
        Self { script, jobs: 0, out, plot: Vec::new(), stop: never_stop }
    }
}

/// Default output directory of a study: `out/<script stem>/`, or `out/<parent dir>/` for a
/// script named `study.rhai` (`examples/04_wall_study/study.rhai` → `out/04_wall_study/`).
pub fn default_out(script: &Path) -> PathBuf {
    strata::output::default_out_dir(script, "study")
}

/// Parses a `--plot METRIC:PARAM` argument.
pub fn parse_plot(spec: &str) -> Result<(String, String), String> {
    match spec.split_once(':') {
        Some((m, p)) if !m.trim().is_empty() && !p.trim().is_empty() => Ok((m.trim().into(), p.trim().into())),
        _ => Err(format!("--plot `{spec}`: expected METRIC:PARAM, e.g. settlement_mm:height")),
    }
}

/// Why a study could not run: `status` 2 for invalid input (script errors with
/// `file:line:column`, an invalid run naming its label and key path, a bad `--plot`), 1 for a
/// failure while running (output could not be written).
#[derive(Debug, Clone, PartialEq)]
pub struct StudyError {
    /// Process exit status: 2 invalid input, 1 runtime.
    pub status: u8,
    /// What went wrong.
    pub message: String,
}

impl std::fmt::Display for StudyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for StudyError {}

/// State of a run in the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunStatus {
    /// Not finished yet (only in tables written while the study runs).
    Pending,
    /// Ran to the end time.
    Completed,
    /// Stopped with an error (scene, step failure, output, panic).
    Failed,
    /// Stopped on request (Ctrl-C) after an accepted step; run again from the start by the next
    /// invocation.
    Interrupted,
}

impl RunStatus {
    /// `pending`, `completed`, `failed` or `interrupted`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Pending => "pending",
            Self::Completed => "completed",
            Self::Failed => "failed",
            Self::Interrupted => "interrupted",
        }
    }
}

/// One row of the result table.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The run's label (its folder under `<out>/runs/`).
    pub label: String,
    /// The run's folder.
    pub dir: PathBuf,
    /// Overrides, by dotted key path.
    pub set: BTreeMap<String, Json>,
    /// The overrides in `--set` form.
    pub overrides: Vec<String>,
    /// Status.
    pub status: RunStatus,
    /// Skipped because an earlier invocation completed it.
    pub resumed: bool,
    /// Wall time of the run (load, build, run), s.
    pub wall_seconds: Option<f64>,
    /// The run's error, or that of `metrics()` for this run.
    pub error: Option<String>,
    /// The columns returned by `metrics()`.
    pub metrics: BTreeMap<String, Json>,
}

/// What a study did.
#[derive(Debug, Clone)]
pub struct StudyReport {
    /// Every run, in declaration order.
    pub runs: Vec<RunResult>,
    /// Runs executed by this invocation.
    pub executed: usize,
    /// Runs skipped because they had completed before.
    pub skipped: usize,
    /// Failed runs.
    pub failed: usize,
    /// Completed runs whose `metrics()` call failed.
    pub metric_errors: usize,
    /// Concurrent runs used.
    pub jobs: usize,
    /// Rayon threads per run.
    pub threads_per_job: usize,
    /// `<out>/study.csv`.
    pub csv: PathBuf,
    /// `<out>/study.json`.
    pub json: PathBuf,
    /// The plots asked for, in the order of [`StudyOptions::plot`].
    pub plot: Vec<PathBuf>,
    /// Wall time of the whole study, s.
    pub wall_seconds: f64,
    /// The study stopped on a [`StudyOptions::stop`] request: the runs not completed are
    /// `interrupted` or `pending` in the tables.
    pub interrupted: bool,
}

impl StudyReport {
    /// Exit status for the CLI: 0 when every run completed and every `metrics()` call
    /// succeeded, 1 otherwise (a failed, or after [`gather_study`] an unfinished, run).
    pub fn exit_status(&self) -> u8 {
        u8::from(self.failed > 0 || self.metric_errors > 0 || self.pending() > 0)
    }

    /// Runs not finished: after [`gather_study`], whose runs may still be queued, or after an
    /// interrupt (interrupted and never started runs).
    pub fn pending(&self) -> usize {
        self.runs.iter().filter(|r| matches!(r.status, RunStatus::Pending | RunStatus::Interrupted)).count()
    }
}

fn runtime(message: impl Into<String>) -> StudyError {
    StudyError { status: 1, message: message.into() }
}

/// Runs the study of `options.script`: compiles and evaluates the script, validates every run
/// against the base scene (nothing runs if one is invalid), skips the runs completed before,
/// executes the others in-process `options.jobs` at a time (each inside its own rayon pool of
/// `max(1, cores / jobs)` threads), computes the metrics, and writes `study.csv`, `study.json`
/// (after every run) and the plot. `registry` makes the plugin registry of a run (e.g.
/// `strata_builtin::builtin_registry`). Progress goes to stderr. A failed run is recorded in the
/// table and does not stop the others; see [`StudyReport::exit_status`].
pub fn run_study(options: &StudyOptions, registry: impl Fn() -> Registry + Sync) -> Result<StudyReport, StudyError> {
    let started = Instant::now();
    let file = options.script.display().to_string();
    let (host, decl) = prepare(&options.script, &registry)?;
    let has_metrics = host.has_fn("metrics", 1);
    let base_table: toml::Table = toml::from_str(&decl.base_text).map_err(|e| runtime(e.to_string()))?;

    let out = &options.out;
    std::fs::create_dir_all(out.join("runs")).map_err(|e| runtime(format!("{}: {e}", out.display())))?;
    let mut rows: Vec<RunResult> = decl.runs.iter().map(|spec| pending_row(out, spec)).collect();
    let mut todo = Vec::new();
    for (i, spec) in decl.runs.iter().enumerate() {
        match completed_before(&rows[i].dir, spec) {
            Some(wall) => {
                rows[i].status = RunStatus::Completed;
                rows[i].resumed = true;
                rows[i].wall_seconds = wall.is_finite().then_some(wall);
                finish_row(&mut rows[i], &host, has_metrics, spec, &base_table);
            }
            None => todo.push(i),
        }
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let requested = if options.jobs == 0 { cores } else { options.jobs };
    let jobs = requested.min(todo.len()).max(1);
    let threads = threads_per_job(cores, jobs);
    let tables = Tables { out, script: &options.script, decl: &decl, jobs, threads };
    tables.write(&rows)?;
    eprintln!(
        "strata study: {file}: {} runs ({} completed before, {} to run), {jobs} job(s) × {threads} thread(s) → {}",
        rows.len(),
        rows.len() - todo.len(),
        todo.len(),
        out.display()
    );

    let mut write_error = None;
    let mut finished = 0;
    let total = todo.len();
    let stop = options.stop;
    execute_all(&decl.base, out, &decl.runs, &todo, jobs, threads, &registry, stop, |i, outcome: Outcome| {
        finished += 1;
        let row = &mut rows[i];
        row.wall_seconds = Some(outcome.wall_seconds);
        row.status = match (&outcome.error, outcome.interrupted) {
            (None, _) => RunStatus::Completed,
            (Some(_), true) => RunStatus::Interrupted,
            (Some(_), false) => RunStatus::Failed,
        };
        row.error = outcome.error;
        finish_row(row, &host, has_metrics, &decl.runs[i], &base_table);
        let brief = row.error.as_deref().map(brief).unwrap_or_default();
        eprintln!(
            "[{finished:>w$}/{total}] {} {} in {:.2} s{}{brief}",
            row.label,
            row.status.as_str(),
            outcome.wall_seconds,
            if brief.is_empty() { "" } else { ": " },
            w = total.to_string().len()
        );
        if let Err(e) = tables.write(&rows) {
            write_error.get_or_insert(e);
        }
    });
    if let Some(e) = write_error {
        return Err(e);
    }
    let plot = write_plots(out, &rows, &options.plot)?;
    let failed = rows.iter().filter(|r| r.status == RunStatus::Failed).count();
    let metric_errors = rows.iter().filter(|r| r.status == RunStatus::Completed && r.error.is_some()).count();
    let skipped = rows.iter().filter(|r| r.resumed).count();
    Ok(StudyReport {
        executed: total,
        skipped,
        failed,
        metric_errors,
        jobs,
        threads_per_job: threads,
        csv: out.join("study.csv"),
        json: out.join("study.json"),
        plot,
        wall_seconds: started.elapsed().as_secs_f64(),
        interrupted: stop(),
        runs: rows,
    })
}

/// A run of a study, as declared and validated.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedRun {
    /// Label (folder name under `<out>/runs/`).
    pub label: String,
    /// Overrides by dotted key path.
    pub set: BTreeMap<String, Json>,
    /// The overrides in `--set` form (`KEY=VALUE`, TOML syntax), sorted by key.
    pub overrides: Vec<String>,
    /// Resume hash of the base scene text and the overrides (16 hex digits).
    pub hash: String,
}

/// A study as declared by its script, every run validated.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyPlan {
    /// The base scene (resolved against the script's directory).
    pub base: PathBuf,
    /// The runs, in declaration order.
    pub runs: Vec<PlannedRun>,
    /// Whether the script defines `fn metrics(summary)`.
    pub has_metrics: bool,
}

/// Evaluates `script` and validates every run against the base scene, as [`run_study`] does
/// before it starts anything, without running (a dry run). Errors have status 2.
pub fn plan_study(script: &Path, registry: impl Fn() -> Registry + Sync) -> Result<StudyPlan, StudyError> {
    let (host, decl) = prepare(script, &registry)?;
    let runs = decl
        .runs
        .iter()
        .map(|s| PlannedRun {
            label: s.label.clone(),
            set: s.set.iter().map(|(k, v)| (k.clone(), host::toml_to_json(v))).collect(),
            overrides: s.overrides.clone(),
            hash: s.hash.clone(),
        })
        .collect();
    Ok(StudyPlan { base: decl.base, runs, has_metrics: host.has_fn("metrics", 1) })
}

/// Reads, compiles and evaluates the script, then validates every run.
fn prepare(script: &Path, registry: &(dyn Fn() -> Registry + Sync)) -> Result<(Host, Declaration), StudyError> {
    let file = script.display().to_string();
    let source = std::fs::read_to_string(script)
        .map_err(|e| StudyError { status: 2, message: format!("{file}: cannot read: {e}") })?;
    let host = Host::compile(&source, &file).map_err(|m| StudyError { status: 2, message: m })?;
    let decl = declare(&host, script)?;
    validate(&decl, registry)?;
    Ok((host, decl))
}

fn pending_row(out: &Path, spec: &RunSpec) -> RunResult {
    RunResult {
        label: spec.label.clone(),
        dir: run_dir(out, &spec.label),
        set: spec.set.iter().map(|(k, v)| (k.clone(), host::toml_to_json(v))).collect(),
        overrides: spec.overrides.clone(),
        status: RunStatus::Pending,
        resumed: false,
        wall_seconds: None,
        error: None,
        metrics: BTreeMap::new(),
    }
}

/// Calls `metrics(summary)` for a completed run.
fn finish_row(row: &mut RunResult, host: &Host, has_metrics: bool, spec: &RunSpec, base: &toml::Table) {
    if row.status != RunStatus::Completed || !has_metrics {
        return;
    }
    let input = match metrics_input(row, spec, base) {
        Ok(input) => input,
        Err(e) => {
            row.error = Some(format!("metrics(): {e}"));
            return;
        }
    };
    let names = property_names(&input);
    match host.call1("metrics", input) {
        Ok(value) => match value.read_lock::<Map>() {
            Some(m) => row.metrics = m.iter().map(|(k, v)| (k.to_string(), dynamic_to_json(v))).collect(),
            None if value.is_unit() => {}
            None => row.error = Some(format!("metrics() returned a {}, expected a map", value.type_name())),
        },
        Err(e) => row.error = Some(format!("metrics(): {e}{}", suggest_property(&e, &names))),
    }
}

/// The keys of the `metrics` argument and of its `probes` map (`probes.NAME`), for messages.
fn property_names(input: &Dynamic) -> Vec<String> {
    let Some(map) = input.read_lock::<Map>() else { return Vec::new() };
    let mut names: Vec<String> = map.keys().map(|k| k.to_string()).collect();
    if let Some(probes) = map.get("probes").and_then(|p| p.read_lock::<Map>()) {
        names.extend(probes.keys().map(|k| format!("probes.{k}")));
    }
    names
}

/// For an error "Property not found: NAME": the probes of the run and the closest name of `names`.
fn suggest_property(error: &str, names: &[String]) -> String {
    let Some(rest) = error.split("Property not found: ").nth(1) else { return String::new() };
    let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
    let probes: Vec<&str> = names.iter().filter_map(|n| n.strip_prefix("probes.")).collect();
    let closest = strata::scene::suggest::closest(&name, names.iter().map(|n| n.rsplit('.').next().unwrap_or(n)))
        .and_then(|short| names.iter().find(|n| n.rsplit('.').next() == Some(short)));
    format!(
        " (the run's probes: {}{})",
        if probes.is_empty() { "none".to_string() } else { probes.join(", ") },
        closest.map_or_else(String::new, |c| format!("; did you mean `{c}`?"))
    )
}

/// The `summary` argument of `metrics`: every field of `summary.json`, plus `probes` (last value
/// of each probe column of `history.csv`), `history` (every column as an array), `label`, `dir`,
/// `set` (the overrides) and `scene` (the base scene with the overrides applied).
fn metrics_input(row: &RunResult, spec: &RunSpec, base: &toml::Table) -> Result<Dynamic, String> {
    let path = row.dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let json: Json = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut summary = json_to_dynamic(&json).try_cast::<Map>().unwrap_or_default();
    let (probes, history) = read_history(&row.dir.join("history.csv"))?;
    summary.insert("probes".into(), Dynamic::from_map(probes));
    summary.insert("history".into(), Dynamic::from_map(history));
    summary.insert("label".into(), row.label.clone().into());
    summary.insert("dir".into(), row.dir.display().to_string().into());
    let set: Map = spec.set.iter().map(|(k, v)| (k.as_str().into(), toml_to_dynamic(v))).collect();
    summary.insert("set".into(), Dynamic::from_map(set));
    let mut scene = base.clone();
    for o in &spec.overrides {
        strata::scene::apply_override(&mut scene, o).map_err(|e| format!("--set {o}: {e}"))?;
    }
    summary.insert("scene".into(), toml_to_dynamic(&toml::Value::Table(scene)));
    Ok(Dynamic::from_map(summary))
}

/// Columns of `history.csv` after `step,time,dt,newton_iterations,residual,cuts`.
const HISTORY_FIXED: usize = 6;

/// `(last value of every probe, every column as an array)` of a `history.csv`.
pub(crate) fn read_history(path: &Path) -> Result<(Map, Map), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let mut columns: Vec<Vec<Dynamic>> = vec![Vec::new(); header.len()];
    for line in lines.filter(|l| !l.trim().is_empty()) {
        for (c, cell) in line.split(',').enumerate().take(header.len()) {
            let v = cell.trim().parse::<f64>().unwrap_or(f64::NAN);
            columns[c].push(Dynamic::from_float(v));
        }
    }
    let mut probes = Map::new();
    for (c, name) in header.iter().enumerate().skip(HISTORY_FIXED) {
        if let Some(last) = columns[c].last() {
            probes.insert((*name).into(), last.clone());
        }
    }
    let history = header.iter().zip(columns).map(|(n, c)| ((*n).into(), Dynamic::from_array(c))).collect();
    Ok((probes, history))
}

/// Writer of `study.csv` and `study.json`.
struct Tables<'a> {
    out: &'a Path,
    script: &'a Path,
    decl: &'a Declaration,
    jobs: usize,
    threads: usize,
}

/// First and last line of a message.
pub(crate) fn brief(message: &str) -> String {
    let lines: Vec<&str> = message.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    let first = lines.first().copied().unwrap_or("");
    match lines.get(1..).and_then(<[&str]>::last) {
        Some(last) => format!("{first} … {last}"),
        None => first.to_string(),
    }
}

/// A multi-line message on one line (`study.csv` keeps one line per run).
pub(crate) fn one_line(message: &str) -> String {
    message.lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join(" | ")
}

pub(crate) fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

fn json_cell(v: &Json) -> String {
    match v {
        Json::Null => String::new(),
        Json::String(s) => s.clone(),
        other => other.to_string(),
    }
}

impl Tables<'_> {
    fn write(&self, rows: &[RunResult]) -> Result<(), StudyError> {
        let keys: BTreeSet<&String> = rows.iter().flat_map(|r| r.set.keys()).collect();
        let metrics: BTreeSet<&String> = rows.iter().flat_map(|r| r.metrics.keys()).collect();
        let mut csv = String::from("label");
        for k in &keys {
            csv.push(',');
            csv.push_str(&csv_field(k));
        }
        csv.push_str(",status,wall_seconds,error");
        for m in &metrics {
            csv.push(',');
            csv.push_str(&csv_field(m));
        }
        csv.push('\n');
        for (r, spec) in rows.iter().zip(&self.decl.runs) {
            csv.push_str(&csv_field(&r.label));
            for k in &keys {
                csv.push(',');
                if let Some(v) = spec.set.get(*k) {
                    let text = match v {
                        toml::Value::String(s) => s.clone(),
                        other => other.to_string(),
                    };
                    csv.push_str(&csv_field(&text));
                }
            }
            csv.push(',');
            csv.push_str(r.status.as_str());
            csv.push(',');
            if let Some(w) = r.wall_seconds {
                csv.push_str(&format!("{w:.3}"));
            }
            csv.push(',');
            csv.push_str(&csv_field(&one_line(r.error.as_deref().unwrap_or(""))));
            for m in &metrics {
                csv.push(',');
                csv.push_str(&csv_field(&one_line(&r.metrics.get(*m).map(json_cell).unwrap_or_default())));
            }
            csv.push('\n');
        }
        let runs: Vec<Json> = rows
            .iter()
            .zip(&self.decl.runs)
            .map(|(r, spec)| {
                serde_json::json!({
                    "label": r.label,
                    "dir": r.dir.display().to_string(),
                    "set": r.set,
                    "overrides": r.overrides,
                    "hash": spec.hash,
                    "status": r.status.as_str(),
                    "resumed": r.resumed,
                    "wall_seconds": r.wall_seconds,
                    "error": r.error,
                    "metrics": r.metrics,
                })
            })
            .collect();
        let json = serde_json::json!({
            "script": self.script.display().to_string(),
            "base": self.decl.base.display().to_string(),
            "jobs": self.jobs,
            "threads_per_job": self.threads,
            "runs": runs,
        });
        let text = serde_json::to_string_pretty(&json).map_err(|e| runtime(e.to_string()))?;
        for (name, bytes) in [("study.csv", csv.as_bytes()), ("study.json", text.as_bytes())] {
            let path = self.out.join(name);
            write_atomic(&path, bytes).map_err(|e| runtime(format!("{}: {e}", path.display())))?;
        }
        Ok(())
    }
}

fn as_number(v: &Json) -> Option<f64> {
    v.as_f64()
}

/// Value of column `name` for a run: a metric, an override, or `key.N`, the `N`-th entry of an
/// array-valued override (`mesh.size.2`).
fn column(row: &RunResult, name: &str) -> Option<f64> {
    if let Some(v) = row.metrics.get(name) {
        return as_number(v);
    }
    if let Some(v) = row.set.get(name) {
        return as_number(v);
    }
    let (key, index) = name.rsplit_once('.')?;
    let index: usize = index.parse().ok()?;
    row.set.get(key)?.get(index).and_then(as_number)
}

/// Every plot of `plots` (`(metric, param)` pairs), in order.
pub(crate) fn write_plots(
    out: &Path,
    rows: &[RunResult],
    plots: &[(String, String)],
) -> Result<Vec<PathBuf>, StudyError> {
    plots.iter().map(|(metric, param)| write_plot(out, rows, metric, param)).collect()
}

fn write_plot(out: &Path, rows: &[RunResult], metric: &str, param: &str) -> Result<PathBuf, StudyError> {
    let invalid = |m: String| StudyError { status: 2, message: format!("--plot {metric}:{param}: {m}") };
    let points: Vec<(&RunResult, f64, f64)> = rows
        .iter()
        .filter(|r| r.status == RunStatus::Completed)
        .filter_map(|r| Some((r, column(r, param)?, column(r, metric)?)))
        .filter(|(_, x, y)| x.is_finite() && y.is_finite())
        .collect();
    if points.is_empty() {
        let metrics: BTreeSet<&String> = rows.iter().flat_map(|r| r.metrics.keys()).collect();
        let keys: BTreeSet<&String> = rows.iter().flat_map(|r| r.set.keys()).collect();
        return Err(invalid(format!(
            "no completed run has numeric `{metric}` and `{param}` (metrics: {}; overrides: {})",
            join(&metrics),
            join(&keys)
        )));
    }
    // Series: one per combination of the overrides that vary and are not fixed by the x value.
    let param_key = param.rsplit_once('.').filter(|(_, i)| i.parse::<usize>().is_ok()).map_or(param, |(k, _)| k);
    let keys: BTreeSet<&String> = points.iter().flat_map(|(r, _, _)| r.set.keys()).collect();
    let value_of = |r: &RunResult, k: &str| r.set.get(k).map(json_cell).unwrap_or_default();
    let series_keys: Vec<&String> = keys
        .into_iter()
        .filter(|k| k.as_str() != param && k.as_str() != param_key)
        .filter(|k| {
            let mut by_x: BTreeMap<u64, String> = BTreeMap::new();
            points.iter().any(|(r, x, _)| {
                let v = value_of(r, k);
                by_x.entry(x.to_bits()).or_insert_with(|| v.clone()) != &v
            })
        })
        .collect();
    // In the order the runs declare them.
    let mut series: Vec<plot::Series> = Vec::new();
    for (r, x, y) in &points {
        let name = series_keys
            .iter()
            .map(|k| format!("{}={}", k.rsplit('.').next().unwrap_or(k), value_of(r, k)))
            .collect::<Vec<_>>()
            .join(", ");
        match series.iter_mut().find(|s| s.name == name) {
            Some(s) => s.points.push((*x, *y)),
            None => series.push(plot::Series { name, points: vec![(*x, *y)], labels: Vec::new() }),
        }
    }
    for s in &mut series {
        s.points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    let labels = plot::Labels { title: &format!("{metric} vs {param}"), x: param, y: metric };
    let svg = plot::render(&labels, plot::Axes::Linear, &series).map_err(|e| runtime(format!("plot: {e}")))?;
    let safe = |s: &str| {
        s.chars().map(|c| if c.is_ascii_alphanumeric() || "._-".contains(c) { c } else { '_' }).collect::<String>()
    };
    let path = out.join(format!("{}_vs_{}.svg", safe(metric), safe(param)));
    write_atomic(&path, svg.as_bytes()).map_err(|e| runtime(format!("{}: {e}", path.display())))?;
    Ok(path)
}

fn join(set: &BTreeSet<&String>) -> String {
    if set.is_empty() { "none".into() } else { set.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ") }
}
