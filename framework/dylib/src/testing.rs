//! Helpers for tests of plugin libraries: compile C plugin sources with the system C compiler and
//! find a Rust `cdylib` that cargo built for the running test.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

/// `<target>/<profile>/plugin-tests/<sub>/`, created: a directory for built test libraries
/// (derived from the running test executable, `<target>/<profile>/deps/<test>`).
pub fn build_dir(sub: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("the test executable's path");
    let profile = exe.parent().and_then(Path::parent).expect("the test executable is in <target>/<profile>/deps");
    let dir = profile.join("plugin-tests").join(sub);
    std::fs::create_dir_all(&dir).expect("create the plugin build directory");
    dir
}

/// File name of a shared library on this platform, e.g. `libname.so`.
pub fn library_file_name(name: &str) -> String {
    format!("{}{name}{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX)
}

/// Compiles C `sources` (with `-D` `defines`) into the shared library `output`:
/// `$CC -std=c11 -O2 -Wall -Wextra -Werror -shared -fPIC -I<strata_plugin.h dir> ... -lm`
/// (`$CC` defaults to `cc`). The library is written to a temporary name and renamed into place, so
/// a concurrent reader never sees a partial file.
pub fn compile_c(sources: &[&Path], defines: &[&str], output: &Path) -> Result<PathBuf, String> {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let tmp = output.with_extension(format!("tmp{}-{}", std::process::id(), COUNTER.fetch_add(1, Ordering::SeqCst)));
    let mut command = Command::new(&compiler);
    command.args(["-std=c11", "-O2", "-Wall", "-Wextra", "-Werror", "-shared", "-fPIC"]);
    command.arg(format!("-I{}", crate::INCLUDE_DIR));
    command.args(defines.iter().map(|d| format!("-D{d}")));
    command.args(sources).arg("-o").arg(&tmp).arg("-lm");
    let out = command.output().map_err(|e| format!("cannot run the C compiler `{compiler}`: {e}"))?;
    if !out.status.success() {
        return Err(format!("`{command:?}` failed:\n{}", String::from_utf8_lossy(&out.stderr)));
    }
    std::fs::rename(&tmp, output).map_err(|e| format!("rename {} → {}: {e}", tmp.display(), output.display()))?;
    Ok(output.to_path_buf())
}

/// The `cdylib` of crate `lib_name` (e.g. `rust_abi_elastic`) that cargo built beside the running
/// test executable: make the crate (with `crate-type = ["cdylib", "rlib"]`) a dev-dependency of the
/// test's package, and cargo builds it into `<target>/<profile>/deps/` before the tests run.
pub fn cdylib(lib_name: &str) -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let deps = exe.parent().ok_or("the test executable has no directory")?;
    let path = deps.join(library_file_name(lib_name));
    if path.is_file() {
        Ok(path)
    } else {
        Err(format!("{} was not built: add the crate as a dev-dependency of the test's package", path.display()))
    }
}
