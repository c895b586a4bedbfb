//! Helpers shared by the CLI's integration tests: the `strata` binary cargo builds for them,
//! exit-status checks that print the output, and a private directory per test.
#![allow(dead_code)] // each test crate uses a part of it

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Runs the `strata` binary with `args`.
pub fn strata<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strata")).args(args).output().expect("start the strata binary")
}

/// Asserts the exit status, printing stdout and stderr when it differs.
pub fn assert_status(o: &Output, expected: i32) {
    assert_eq!(
        o.status.code(),
        Some(expected),
        "stdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The standard error of `o` as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh, empty directory of this test alone (tests run in parallel): `suite` names the test
/// file, `test` the test.
pub fn temp_dir(suite: &str, test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("strata-{suite}-test-{}-{test}", std::process::id()));
    if dir.exists() {
        std::fs::remove_dir_all(&dir).expect("clear the test directory");
    }
    std::fs::create_dir_all(&dir).expect("create the test directory");
    dir
}

/// Rows of `history.csv` in `dir` (without the header; 0 if it does not exist yet).
pub fn history_rows(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("history.csv")).map_or(0, |t| t.matches('\n').count().saturating_sub(1))
}

/// Starts `command` (standard error captured), waits until `dir/history.csv` has `rows` rows
/// (at most 120 s), sends it SIGINT (Ctrl-C) and returns how it ended.
pub fn interrupt_after_rows(command: &mut Command, dir: &Path, rows: usize) -> Output {
    let child = command.stdout(Stdio::null()).stderr(Stdio::piped()).spawn().expect("start the strata binary");
    let deadline = Instant::now() + Duration::from_secs(120);
    while history_rows(dir) < rows {
        assert!(Instant::now() < deadline, "fewer than {rows} history rows after 120 s in {}", dir.display());
        std::thread::sleep(Duration::from_millis(2));
    }
    let kill = Command::new("kill").args(["-INT", &child.id().to_string()]).status().expect("run kill");
    assert!(kill.success(), "kill -INT failed");
    child.wait_with_output().expect("wait for the strata binary")
}
