//! `strata study --slurm` / `strata study-job` / `strata study --gather` without a cluster: the
//! job array and the per-run files are written with the resources asked for, running each task's
//! job file as Slurm would and gathering gives the table of the same study run locally, resume
//! skips completed runs, and unfinished or failed runs are reported. (Against a real Slurm:
//! tests/slurm/run.sh.)

use std::path::{Path, PathBuf};
mod common;

use common::{assert_status, strata};
use std::process::Command;

fn study_script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/slurm/tiny.rhai")
}

fn temp_dir(test: &str) -> PathBuf {
    common::temp_dir("slurm", test)
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The runs of `study.json` without their wall times: label, set, status, error, metrics.
fn runs_without_times(p: &Path) -> Vec<serde_json::Value> {
    let json: serde_json::Value = serde_json::from_str(&read(p)).expect("study.json parses");
    json["runs"]
        .as_array()
        .expect("runs")
        .iter()
        .map(|r| serde_json::json!([r["label"], r["set"], r["status"], r["error"], r["metrics"]]))
        .collect()
}

#[test]
fn slurm_files_tasks_and_gather_equal_the_local_study() {
    let dir = temp_dir("array");
    let out = dir.join("slurm");
    let script = study_script();
    let o = strata(&[
        "study".as_ref(),
        script.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--slurm".as_ref(),
        "--time".as_ref(),
        "00:05:00".as_ref(),
        "--cpus-per-task".as_ref(),
        "2".as_ref(),
        "--mem".as_ref(),
        "1G".as_ref(),
        "--sbatch=--qos=short".as_ref(),
    ]);
    assert_status(&o, 0);
    assert!(String::from_utf8_lossy(&o.stderr).contains("wrote a job array of 2 runs"));
    let array = read(&out.join("slurm/array.sh"));
    for line in [
        "#SBATCH --array=0-1",
        "#SBATCH --time=00:05:00",
        "#SBATCH --cpus-per-task=2",
        "#SBATCH --mem=1G",
        "#SBATCH --qos=short",
        "study-job \"$job\"",
    ] {
        assert!(array.contains(line), "array.sh lacks {line:?}:\n{array}");
    }
    let tasks: Vec<String> = read(&out.join("slurm/tasks.txt")).lines().map(str::to_string).collect();
    assert_eq!(tasks.len(), 2);
    for (task, label) in tasks.iter().zip(["G30.04k", "G60.08k"]) {
        assert!(task.ends_with(&format!("slurm/{label}/job.json")), "{task}");
        let scene = read(&out.join(format!("slurm/{label}/scene.toml")));
        assert!(scene.contains("divisions = [4, 1, 2]"), "the resolved scene has the overrides:\n{scene}");
        assert!(read(&out.join(format!("slurm/{label}/job.sh"))).contains(&format!("#SBATCH --job-name={label}")));
    }
    assert!(read(&out.join("study.csv")).contains(",pending,"), "the table lists the runs as pending");

    // Gathering before anything ran: every run is unfinished.
    let gather = |expected: i32| {
        let o = strata(&["study".as_ref(), script.as_os_str(), "--out".as_ref(), out.as_os_str(), "--gather".as_ref()]);
        assert_status(&o, expected);
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    assert!(gather(1).contains("0 completed, 0 failed, 2 not finished"));

    // The tasks, as the array runs them (task 0, then task 1).
    for task in &tasks {
        assert_status(&strata(&["study-job", task]), 0);
    }
    assert!(gather(0).contains("2 completed, 0 failed, 0 not finished"));
    let local = dir.join("local");
    assert_status(
        &strata(&[
            "study".as_ref(),
            script.as_os_str(),
            "--out".as_ref(),
            local.as_os_str(),
            "--jobs".as_ref(),
            "1".as_ref(),
        ]),
        0,
    );
    assert_eq!(runs_without_times(&out.join("study.json")), runs_without_times(&local.join("study.json")));

    // Resume: nothing left to submit.
    let o = strata(&["study".as_ref(), script.as_os_str(), "--out".as_ref(), out.as_os_str(), "--slurm".as_ref()]);
    assert_status(&o, 0);
    assert!(String::from_utf8_lossy(&o.stderr).contains("all 2 runs completed before; nothing to submit"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn slurm_errors() {
    let dir = temp_dir("errors");
    let script = study_script();
    let out = dir.join("out");
    let o = strata(&["study".as_ref(), script.as_os_str(), "--out".as_ref(), out.as_os_str(), "--submit".as_ref()]);
    assert_status(&o, 2);
    assert!(String::from_utf8_lossy(&o.stderr).contains("--slurm"), "--submit needs --slurm");
    // sbatch missing from PATH: status 1, saying so
    let o = Command::new(env!("CARGO_BIN_EXE_strata"))
        .args([
            "study".as_ref(),
            script.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
            "--slurm".as_ref(),
            "--submit".as_ref(),
        ])
        .env("PATH", &dir)
        .output()
        .expect("start the strata binary");
    assert_status(&o, 1);
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("cannot start sbatch"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = strata(&["study-job", dir.join("missing.json").to_str().unwrap()]);
    assert_status(&o, 2);
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing.json: cannot read"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn slurm_resources_from_the_script_and_the_command_line() {
    let dir = temp_dir("script");
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/01_elastic_wall/scene.toml");
    let write = |name: &str, slurm: &str| {
        let path = dir.join(name);
        let text = format!(
            "let base = {:?};\nlet runs = [#{{ \"output.every\": 0 }}];\n{slurm}\n",
            base.display().to_string()
        );
        std::fs::write(&path, text).expect("write the script");
        path
    };
    let script = write("ok.rhai", "let slurm = #{ time: \"00:10:00\", cpus_per_task: 2, sbatch: [\"--qos=long\"] };");
    let out = dir.join("out");
    let o = strata(&[
        "study".as_ref(),
        script.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--slurm".as_ref(),
        "--time".as_ref(),
        "00:05:00".as_ref(),
    ]);
    assert_status(&o, 0);
    let array = read(&out.join("slurm/array.sh"));
    for line in ["#SBATCH --time=00:05:00", "#SBATCH --cpus-per-task=2", "#SBATCH --qos=long", "SLURM_CPUS_PER_TASK:-2"]
    {
        assert!(array.contains(line), "array.sh lacks {line:?}:\n{array}");
    }
    assert!(!array.contains("00:10:00"), "the command line's --time wins");
    let bad = write("bad.rhai", "let slurm = #{ walltime: \"1\" };");
    let o = strata(&["study".as_ref(), bad.as_os_str(), "--out".as_ref(), out.as_os_str(), "--slurm".as_ref()]);
    assert_status(&o, 2);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("bad.rhai: `slurm.walltime`: unknown key; allowed are partition, time"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
