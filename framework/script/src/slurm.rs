//! Studies on a Slurm cluster: [`write_slurm_study`] writes one job array for the runs that are
//! not completed (`strata study SCRIPT --slurm`), each array task runs one of them with
//! [`run_study_job`] (`strata study-job JOB.json`) into the same `<out>/runs/<label>/` that a local
//! study uses, and [`gather_study`] (`strata study SCRIPT --gather`) builds `study.csv`,
//! `study.json` and the plot from the finished runs. Resume works as for a local study: a run
//! whose folder holds a completed `run.json` of the same hash is neither submitted again nor
//! rerun, and gathering never runs anything.
//!
//! Files, under `<out>/slurm/`: `array.sh` (the sbatch script of the array, `--array=0-(n−1)`),
//! `tasks.txt` (the job file of task `i` on line `i + 1`), `logs/` (`%A_%a.out` per task), and
//! per run `<label>/scene.toml` (the resolved scene: the base scene with the run's overrides,
//! for the record; relative paths in it refer to the base scene's folder), `<label>/job.json`
//! (what the task runs: base scene, overrides, hash, output folder) and `<label>/job.sh` (an
//! sbatch script of that run alone, e.g. to resubmit one).

use crate::exec::{StopRequest, completed_before, run_dir, run_one};
use crate::plan::RunSpec;
use crate::{RunResult, RunStatus, StudyError, StudyOptions, StudyReport, Tables, finish_row, pending_row, prepare};
use std::path::{Path, PathBuf};
use std::time::Instant;
use strata::output::write_atomic;
use strata::plugin::Registry;

/// Resources and submission of the job array (each becomes an `#SBATCH` line when given). A study
/// script may set them too, `let slurm = #{ time: "00:30:00", cpus_per_task: 2, ... };`; the
/// command line wins.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SlurmOptions {
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time` (wall-clock limit per run, Slurm's formats: `MM`, `HH:MM:SS`, `D-HH`, ...).
    pub time: Option<String>,
    /// `--cpus-per-task` (default 1); also the run's thread count (`RAYON_NUM_THREADS`).
    pub cpus_per_task: Option<usize>,
    /// `--mem` (per node, e.g. `2G`).
    pub mem: Option<String>,
    /// `--account`.
    pub account: Option<String>,
    /// More `#SBATCH` options, verbatim (`--qos=short`).
    pub extra: Vec<String>,
    /// Submit the array with `sbatch` after writing it.
    pub submit: bool,
    /// The `strata` binary the tasks call (absolute; default: this program).
    pub strata: PathBuf,
}

/// What [`write_slurm_study`] wrote.
#[derive(Debug, Clone)]
pub struct SlurmReport {
    /// `<out>/slurm/array.sh`, if any run was left to do.
    pub array: Option<PathBuf>,
    /// Runs in the array.
    pub tasks: usize,
    /// Runs completed before (not submitted).
    pub skipped: usize,
    /// The job id `sbatch` returned, when submitted.
    pub job_id: Option<String>,
}

fn runtime(message: impl Into<String>) -> StudyError {
    StudyError { status: 1, message: message.into() }
}

fn write(path: &Path, text: &str) -> Result<(), StudyError> {
    write_atomic(path, text.as_bytes()).map_err(|e| runtime(format!("{}: {e}", path.display())))
}

fn absolute(path: &Path) -> Result<PathBuf, StudyError> {
    std::path::absolute(path).map_err(|e| runtime(format!("{}: {e}", path.display())))
}

/// A word for a shell script, in single quotes.
fn quoted(s: &str) -> String {
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// The `#SBATCH` lines of the resources.
fn resources(slurm: &SlurmOptions) -> String {
    let mut lines = String::new();
    let mut line = |option: &str| lines.push_str(&format!("#SBATCH {option}\n"));
    if let Some(p) = &slurm.partition {
        line(&format!("--partition={p}"));
    }
    if let Some(t) = &slurm.time {
        line(&format!("--time={t}"));
    }
    line(&format!("--cpus-per-task={}", slurm.cpus_per_task.unwrap_or(1)));
    if let Some(m) = &slurm.mem {
        line(&format!("--mem={m}"));
    }
    if let Some(a) = &slurm.account {
        line(&format!("--account={a}"));
    }
    for e in &slurm.extra {
        line(e);
    }
    lines
}

/// The commands a task runs for the job file `job` (the shell variable or a quoted path).
fn task_body(slurm: &SlurmOptions, job: &str) -> String {
    format!(
        "set -eu\nexport RAYON_NUM_THREADS=\"${{SLURM_CPUS_PER_TASK:-{}}}\"\nexec {} study-job {job}\n",
        slurm.cpus_per_task.unwrap_or(1),
        quoted(&slurm.strata.display().to_string())
    )
}

/// Writes the job array of the runs of `options.script` not completed before (every run is
/// validated first, as for a local study), the table with those runs `pending`, and submits the
/// array with `sbatch` when `slurm.submit`. Errors: status 2 invalid input, 1 files or `sbatch`.
pub fn write_slurm_study(
    options: &StudyOptions,
    slurm: &SlurmOptions,
    registry: impl Fn() -> Registry + Sync,
) -> Result<SlurmReport, StudyError> {
    let (host, mut decl) = prepare(&options.script, &registry)?;
    let file = options.script.display().to_string();
    let slurm = &match &decl.slurm {
        Some(map) => from_script(map, &file)?.overridden_by(slurm),
        None => slurm.clone(),
    };
    if let Some(0) = slurm.cpus_per_task {
        return Err(StudyError { status: 2, message: "--cpus-per-task 0: expected at least 1".into() });
    }
    decl.base = absolute(&decl.base)?;
    let out = absolute(&options.out)?;
    let slurm_dir = out.join("slurm");
    for dir in [out.join("runs"), slurm_dir.join("logs")] {
        std::fs::create_dir_all(&dir).map_err(|e| runtime(format!("{}: {e}", dir.display())))?;
    }
    let base_table: toml::Table = toml::from_str(&decl.base_text).map_err(|e| runtime(e.to_string()))?;
    let has_metrics = host.has_fn("metrics", 1);
    let mut rows: Vec<RunResult> = decl.runs.iter().map(|spec| pending_row(&out, spec)).collect();
    let mut tasks = Vec::new();
    for (i, spec) in decl.runs.iter().enumerate() {
        if let Some(wall) = completed_before(&rows[i].dir, spec) {
            rows[i].status = RunStatus::Completed;
            rows[i].resumed = true;
            rows[i].wall_seconds = wall.is_finite().then_some(wall);
            finish_row(&mut rows[i], &host, has_metrics, spec, &base_table);
            continue;
        }
        let dir = slurm_dir.join(&spec.label);
        std::fs::create_dir_all(&dir).map_err(|e| runtime(format!("{}: {e}", dir.display())))?;
        let mut scene = base_table.clone();
        for o in &spec.overrides {
            strata::scene::apply_override(&mut scene, o).map_err(|e| runtime(format!("--set {o}: {e}")))?;
        }
        let header = format!(
            "# Resolved scene of run `{}` of {}: {} with the overrides {:?}.\n# Relative paths refer to {}.\n",
            spec.label,
            options.script.display(),
            decl.base.display(),
            spec.overrides,
            decl.base.parent().unwrap_or(Path::new(".")).display()
        );
        let text = toml::to_string(&scene).map_err(|e| runtime(e.to_string()))?;
        write(&dir.join("scene.toml"), &format!("{header}{text}"))?;
        let job = serde_json::json!({
            "label": spec.label,
            "base": decl.base.display().to_string(),
            "out": out.display().to_string(),
            "overrides": spec.overrides,
            "hash": spec.hash,
        });
        let job_file = dir.join("job.json");
        write(&job_file, &serde_json::to_string_pretty(&job).map_err(|e| runtime(e.to_string()))?)?;
        let log = slurm_dir.join("logs").join(format!("{}.out", spec.label));
        let script = format!(
            "#!/bin/bash\n#SBATCH --job-name={}\n#SBATCH --output={}\n{}{}",
            spec.label,
            log.display(),
            resources(slurm),
            task_body(slurm, &quoted(&job_file.display().to_string()))
        );
        write(&dir.join("job.sh"), &script)?;
        tasks.push(job_file);
    }
    let tables = Tables { out: &out, script: &options.script, decl: &decl, jobs: tasks.len().max(1), threads: 1 };
    tables.write(&rows)?;
    let skipped = rows.len() - tasks.len();
    if tasks.is_empty() {
        return Ok(SlurmReport { array: None, tasks: 0, skipped, job_id: None });
    }
    let list: String = tasks.iter().map(|t| format!("{}\n", t.display())).collect();
    let tasks_file = slurm_dir.join("tasks.txt");
    write(&tasks_file, &list)?;
    let name = options.script.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let array = slurm_dir.join("array.sh");
    let script = format!(
        "#!/bin/bash\n# {} runs of {} (docs/studies.md, Slurm); task i runs line i + 1 of tasks.txt.\n\
         #SBATCH --job-name=strata-{name}\n#SBATCH --array=0-{}\n#SBATCH --output={}/%A_%a.out\n{}\
         job=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" {})\n{}",
        tasks.len(),
        options.script.display(),
        tasks.len() - 1,
        slurm_dir.join("logs").display(),
        resources(slurm),
        quoted(&tasks_file.display().to_string()),
        task_body(slurm, "\"$job\"")
    );
    write(&array, &script)?;
    let job_id = if slurm.submit { Some(submit(&array)?) } else { None };
    Ok(SlurmReport { array: Some(array), tasks: tasks.len(), skipped, job_id })
}

/// The keys of a study script's `slurm` map.
const SCRIPT_KEYS: &str = "partition, time, cpus_per_task, mem, account, sbatch";

/// The resources of a study script's `slurm` map: strings `partition`, `time`, `mem`,
/// `account`, an integer `cpus_per_task` ≥ 1, an array of strings `sbatch`.
fn from_script(map: &rhai::Map, file: &str) -> Result<SlurmOptions, StudyError> {
    let invalid = |m: String| StudyError { status: 2, message: format!("{file}: `slurm.{m}") };
    let mut out = SlurmOptions::default();
    for (key, value) in map {
        let text = || value.clone().into_string().map_err(|t| invalid(format!("{key}` is a {t}, expected a string")));
        match key.as_str() {
            "partition" => out.partition = Some(text()?),
            "time" => out.time = Some(text()?),
            "mem" => out.mem = Some(text()?),
            "account" => out.account = Some(text()?),
            "cpus_per_task" => {
                let n = value
                    .as_int()
                    .ok()
                    .filter(|&n| n >= 1)
                    .ok_or_else(|| invalid(format!("cpus_per_task` = {value}, expected a whole number ≥ 1")))?;
                out.cpus_per_task = Some(n as usize);
            }
            "sbatch" => {
                let items = value.read_lock::<rhai::Array>().map(|a| a.clone()).ok_or_else(|| {
                    invalid(format!("sbatch` is a {}, expected an array of strings", value.type_name()))
                })?;
                out.extra = items
                    .into_iter()
                    .map(|v| v.into_string().map_err(|t| invalid(format!("sbatch` holds a {t}, expected strings"))))
                    .collect::<Result<_, _>>()?;
            }
            other => return Err(invalid(format!("{other}`: unknown key; allowed are {SCRIPT_KEYS}"))),
        }
    }
    Ok(out)
}

impl SlurmOptions {
    /// These resources with every one that `command_line` gives replacing it (its `sbatch`
    /// options are added after these), and `command_line`'s binary and submission.
    fn overridden_by(self, command_line: &SlurmOptions) -> SlurmOptions {
        let c = command_line.clone();
        let mut extra = self.extra;
        extra.extend(c.extra);
        SlurmOptions {
            partition: c.partition.or(self.partition),
            time: c.time.or(self.time),
            cpus_per_task: c.cpus_per_task.or(self.cpus_per_task),
            mem: c.mem.or(self.mem),
            account: c.account.or(self.account),
            extra,
            submit: c.submit,
            strata: c.strata,
        }
    }
}

/// `sbatch --parsable ARRAY`: the job id.
fn submit(array: &Path) -> Result<String, StudyError> {
    let output = std::process::Command::new("sbatch").arg("--parsable").arg(array).output().map_err(|e| {
        runtime(format!("sbatch {}: cannot start sbatch: {e} (is Slurm installed here?)", array.display()))
    })?;
    if !output.status.success() {
        return Err(runtime(format!(
            "sbatch {}: {}: {}",
            array.display(),
            output.status,
            String::from_utf8_lossy(&output.stderr).trim()
        )));
    }
    let id = String::from_utf8_lossy(&output.stdout).trim().split(';').next().unwrap_or("").to_string();
    Ok(id)
}

/// How one job of a Slurm study ended.
#[derive(Debug, Clone, PartialEq)]
pub enum JobEnd {
    /// The run reached its end time.
    Completed,
    /// The run failed: why.
    Failed(String),
    /// `stop` asked (SIGTERM at the time limit, Ctrl-C): when it stopped.
    Interrupted(String),
}

/// Runs the study run described by `job` (a `job.json` of [`write_slurm_study`]) into
/// `<out>/runs/<label>/`, exactly as a local study runs it (`run.json` included), stopping after
/// an accepted step when `stop` says so. Errors: an unreadable job file (status 2).
pub fn run_study_job(
    job: &Path,
    registry: impl Fn() -> Registry + Sync,
    stop: StopRequest,
) -> Result<JobEnd, StudyError> {
    let file = job.display().to_string();
    let invalid = |m: String| StudyError { status: 2, message: format!("{file}: {m}") };
    let text = std::fs::read_to_string(job).map_err(|e| invalid(format!("cannot read: {e}")))?;
    let json: serde_json::Value = serde_json::from_str(&text).map_err(|e| invalid(e.to_string()))?;
    let field = |k: &str| json[k].as_str().map(str::to_string).ok_or_else(|| invalid(format!("no string `{k}`")));
    let overrides: Vec<String> = json["overrides"]
        .as_array()
        .ok_or_else(|| invalid("no array `overrides`".into()))?
        .iter()
        .map(|o| o.as_str().map(str::to_string).ok_or_else(|| invalid("`overrides`: expected strings".into())))
        .collect::<Result<_, _>>()?;
    let mut set = std::collections::BTreeMap::new();
    for o in &overrides {
        let (key, value) = o.split_once('=').ok_or_else(|| invalid(format!("override `{o}`: expected KEY=VALUE")))?;
        let table: toml::Table =
            toml::from_str(&format!("v = {value}")).map_err(|e| invalid(format!("override `{o}`: {e}")))?;
        set.insert(key.to_string(), table["v"].clone());
    }
    let spec = RunSpec { label: field("label")?, set, overrides, hash: field("hash")? };
    let (base, out) = (PathBuf::from(field("base")?), PathBuf::from(field("out")?));
    let outcome = run_one(&base, &out, &spec, &registry, stop);
    Ok(match outcome.error {
        None => JobEnd::Completed,
        Some(e) if outcome.interrupted => JobEnd::Interrupted(e),
        Some(e) => JobEnd::Failed(e),
    })
}

/// Builds `study.csv`, `study.json` (and the plot) of `options.script` from the runs found in
/// `options.out/runs/` without running anything: completed runs (same hash) with their metrics,
/// failed runs (same hash) with their error, the others `pending`. The report's `executed` is 0;
/// [`StudyReport::pending`] counts the unfinished runs.
pub fn gather_study(options: &StudyOptions, registry: impl Fn() -> Registry + Sync) -> Result<StudyReport, StudyError> {
    let started = Instant::now();
    let (host, decl) = prepare(&options.script, &registry)?;
    let base_table: toml::Table = toml::from_str(&decl.base_text).map_err(|e| runtime(e.to_string()))?;
    let has_metrics = host.has_fn("metrics", 1);
    let out = &options.out;
    std::fs::create_dir_all(out).map_err(|e| runtime(format!("{}: {e}", out.display())))?;
    let mut rows: Vec<RunResult> = decl.runs.iter().map(|spec| pending_row(out, spec)).collect();
    for (row, spec) in rows.iter_mut().zip(&decl.runs) {
        if let Some(wall) = completed_before(&row.dir, spec) {
            row.status = RunStatus::Completed;
            row.resumed = true;
            row.wall_seconds = wall.is_finite().then_some(wall);
            finish_row(row, &host, has_metrics, spec, &base_table);
        } else if let Some((wall, error)) = failed_run(&run_dir(out, &spec.label), spec) {
            row.status = RunStatus::Failed;
            row.wall_seconds = wall;
            row.error = Some(error);
        }
    }
    let tables = Tables { out, script: &options.script, decl: &decl, jobs: 1, threads: 1 };
    tables.write(&rows)?;
    let plot = crate::write_plots(out, &rows, &options.plot)?;
    let failed = rows.iter().filter(|r| r.status == RunStatus::Failed).count();
    let metric_errors = rows.iter().filter(|r| r.status == RunStatus::Completed && r.error.is_some()).count();
    let skipped = rows.iter().filter(|r| r.resumed).count();
    Ok(StudyReport {
        executed: 0,
        skipped,
        failed,
        metric_errors,
        jobs: 1,
        threads_per_job: 1,
        csv: out.join("study.csv"),
        json: out.join("study.json"),
        plot,
        wall_seconds: started.elapsed().as_secs_f64(),
        interrupted: false,
        runs: rows,
    })
}

/// `(wall_seconds, error)` when `dir/run.json` records a failed run of the same hash.
fn failed_run(dir: &Path, spec: &RunSpec) -> Option<(Option<f64>, String)> {
    let record: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).ok()?).ok()?;
    (record["hash"].as_str() == Some(spec.hash.as_str()) && record["status"] == "failed")
        .then(|| (record["wall_seconds"].as_f64(), record["error"].as_str().unwrap_or("failed").to_string()))
}
